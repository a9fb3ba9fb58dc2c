import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from afstik.errors import InputError
from afstik.kinematics import (
    PlanarArm,
    numerical_jacobian,
    numerical_jacobian_dot,
    planar2,
    planar3,
)

angles = st.floats(-2 * np.pi, 2 * np.pi)
rates = st.floats(-3.0, 3.0)
lengths = st.floats(0.2, 2.0)


@given(st.lists(angles, min_size=2, max_size=5), st.data())
def test_jacobian_matches_finite_differences(q, data):
    n = len(q)
    a = data.draw(st.lists(lengths, min_size=n, max_size=n))
    off = data.draw(st.lists(st.floats(-0.2, 0.2), min_size=n, max_size=n))
    for task in ("position", "pose"):
        arm = PlanarArm(a, task=task, joint_offsets=off)
        J = arm.jacobian(np.array(q))
        assert np.allclose(J, numerical_jacobian(arm.fk, np.array(q)), atol=1e-7)


@given(st.lists(angles, min_size=2, max_size=5), st.data())
def test_jacobian_dot_matches_finite_differences(q, data):
    n = len(q)
    a = data.draw(st.lists(lengths, min_size=n, max_size=n))
    qd = np.array(data.draw(st.lists(rates, min_size=n, max_size=n)))
    for task in ("position", "pose"):
        arm = PlanarArm(a, task=task)
        Jd = arm.jacobian_dot(np.array(q), qd)
        assert np.allclose(Jd, numerical_jacobian_dot(arm.jacobian, np.array(q), qd), atol=1e-6)


@given(angles, angles, rates, rates)
def test_planar2_matches_paper_equations(q1, q2, w1, w2):
    """Eqs. (14)-(16) written out term by term."""
    a1 = a2 = 1.0
    c1, s1, c12, s12 = np.cos(q1), np.sin(q1), np.cos(q1 + q2), np.sin(q1 + q2)
    arm = planar2()
    q, qd = np.array([q1, q2]), np.array([w1, w2])
    assert np.allclose(arm.fk(q), [a1 * c1 + a2 * c12, a1 * s1 + a2 * s12])
    J = [[-a1 * s1 - a2 * s12, -a2 * s12], [a1 * c1 + a2 * c12, a2 * c12]]
    assert np.allclose(arm.jacobian(q), J)
    Jd = [
        [-a1 * c1 * w1 - a2 * c12 * (w1 + w2), -a2 * c12 * (w1 + w2)],
        [-a1 * s1 * w1 - a2 * s12 * (w1 + w2), -a2 * s12 * (w1 + w2)],
    ]
    assert np.allclose(arm.jacobian_dot(q, qd), Jd)


def test_planar3_matches_paper_equations():
    """Eqs. (20)-(22) at a generic point."""
    q = np.array([0.3, -0.7, 1.1])
    qd = np.array([0.5, -0.2, 0.9])
    c1, c12, c123 = np.cos(q[0]), np.cos(q[:2].sum()), np.cos(q.sum())
    s1, s12, s123 = np.sin(q[0]), np.sin(q[:2].sum()), np.sin(q.sum())
    w1, w12, w123 = qd[0], qd[:2].sum(), qd.sum()
    arm = planar3()
    assert np.allclose(arm.fk(q), [c1 + c12 + c123, s1 + s12 + s123, q.sum()])
    J = [
        [-s1 - s12 - s123, -s12 - s123, -s123],
        [c1 + c12 + c123, c12 + c123, c123],
        [1, 1, 1],
    ]
    assert np.allclose(arm.jacobian(q), J)
    Jd = [
        [-c1 * w1 - c12 * w12 - c123 * w123, -c12 * w12 - c123 * w123, -c123 * w123],
        [-s1 * w1 - s12 * w12 - s123 * w123, -s12 * w12 - s123 * w123, -s123 * w123],
        [0, 0, 0],
    ]
    assert np.allclose(arm.jacobian_dot(q, qd), Jd)


def test_evaluate_agrees_with_separate_calls():
    arm = planar3()
    q, qd = np.array([0.1, 0.2, 0.3]), np.array([1.0, -1.0, 0.5])
    x, J, Jd = arm.evaluate(q, qd)
    assert np.array_equal(x, arm.fk(q))
    assert np.array_equal(J, arm.jacobian(q))
    assert np.array_equal(Jd, arm.jacobian_dot(q, qd))


def test_paper_initial_postures():
    assert np.allclose(
        planar2().fk([0.0, 0.9 * np.pi]), [1 + np.cos(0.9 * np.pi), np.sin(0.9 * np.pi)]
    )
    assert np.allclose(planar3().fk([np.pi, -np.pi / 2, -np.pi / 2]), [0.0, 1.0, 0.0], atol=1e-12)


def test_singular_at_folded_arm():
    J = planar2().jacobian([0.4, np.pi])
    assert np.linalg.svd(J, compute_uv=False)[-1] < 1e-12


def test_reachability_annulus():
    arm = PlanarArm([1.0, 0.5])
    ok, reason = arm.reachable(np.array([[1.2, 0.0], [0.2, 0.0], [1.6, 0.0]]))
    assert ok.tolist() == [True, False, False]
    assert "0.5 m and 1.5 m" in reason


@pytest.mark.parametrize("bad", [[], [1.0, -1.0], [1.0, np.nan], [[1.0]]])
def test_bad_link_lengths(bad):
    with pytest.raises(InputError, match="link_lengths"):
        PlanarArm(bad)


def test_bad_task():
    with pytest.raises(InputError, match="task"):
        PlanarArm([1, 1], task="orientation")
