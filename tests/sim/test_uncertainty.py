"""Plant versus model: link errors, tool, joint offsets, Jacobian error, noise."""

import numpy as np
import pytest

from afstik import make_controller, planar2, planar3, simulate
from afstik.errors import InputError, UnreachablePathError
from afstik.paths.planar import Circle, FigureEight
from afstik.sim.uncertainty import PerturbedJacobian, Uncertainty


def test_plant_lengths_tool_and_offsets():
    u = Uncertainty(link_errors=(0.1, -0.05), tool_extension=0.2, joint_offsets=(0.1, -0.1))
    p = u.plant(planar2())
    assert p.a.tolist() == pytest.approx([1.1, 1.15])
    q = np.array([0.2, 0.4])
    th1, th2 = 0.2 + 0.1, 0.2 + 0.1 + 0.4 - 0.1
    expect = [1.1 * np.cos(th1) + 1.15 * np.cos(th2), 1.1 * np.sin(th1) + 1.15 * np.sin(th2)]
    assert p.fk(q) == pytest.approx(expect)
    assert u.changes_plant and not u.is_exact
    assert not Uncertainty(noise_std=0.1).changes_plant


def test_exact_uncertainty_is_identity():
    arm = planar3()
    u = Uncertainty()
    assert u.is_exact
    assert u.model(arm) is arm
    assert u.noise(10, 3) is None
    assert np.allclose(u.plant(arm).fk([0.1, 0.2, 0.3]), arm.fk([0.1, 0.2, 0.3]))


def test_jacobian_error_is_seeded_and_scales_j():
    arm = planar2()
    m1 = Uncertainty(jacobian_error=0.2, seed=4).model(arm)
    m2 = Uncertainty(jacobian_error=0.2, seed=4).model(arm)
    m3 = Uncertainty(jacobian_error=0.2, seed=5).model(arm)
    assert isinstance(m1, PerturbedJacobian)
    q, qd = np.array([0.3, 1.0]), np.array([0.1, -0.2])
    assert np.array_equal(m1.jacobian(q), m2.jacobian(q))
    assert not np.array_equal(m1.jacobian(q), m3.jacobian(q))
    assert np.allclose(m1.jacobian(q), m1.scale * arm.jacobian(q))
    assert np.allclose(m1.fk(q), arm.fk(q))  # only J is wrong, not the position model
    _, J, Jd = m1.evaluate(q, qd)
    assert np.allclose(Jd, m1.scale * arm.jacobian_dot(q, qd))


def test_noise_is_seeded_with_the_requested_std():
    n1 = Uncertainty(noise_std=0.01, seed=1).noise(20000, 2)
    n2 = Uncertainty(noise_std=0.01, seed=1).noise(20000, 2)
    assert np.array_equal(n1, n2)
    assert n1.std() == pytest.approx(0.01, rel=0.03)


@pytest.mark.parametrize(
    "kw",
    [
        {"tool_extension": float("nan")},
        {"jacobian_error": -0.1},
        {"noise_std": float("inf")},
        {"seed": 1.5},
        {"seed": True},
    ],
)
def test_bad_uncertainty_values(kw):
    with pytest.raises(InputError):
        Uncertainty(**kw)


def test_bad_plant_values():
    with pytest.raises(InputError, match="link_errors"):
        Uncertainty(link_errors=(0.1,)).plant(planar2())
    with pytest.raises(InputError, match="true link lengths"):
        Uncertainty(link_errors=(-1.0, 0.0)).plant(planar2())
    with pytest.raises(InputError, match="joint_offsets"):
        Uncertainty(joint_offsets=(0.1, 0.2, 0.3)).plant(planar2())


def test_measurement_comes_from_the_true_robot():
    arm = planar2()
    u = Uncertainty(tool_extension=0.1)
    plant = u.plant(arm)
    ctrl = make_controller("cik", arm)
    res = simulate(ctrl, Circle(), [0.3, 1.2], duration=0.05, plant=plant)
    assert np.allclose(res.x[0], plant.fk(res.q[0]))
    assert not np.allclose(res.x[0], arm.fk(res.q[0]))


def test_figure_eight_refused_on_true_robot_with_unequal_links():
    """a1 != a2: the figure-eight's base point (0, 0) is outside the true workspace."""
    arm = planar2()
    plant = Uncertainty(tool_extension=0.1).plant(arm)
    ctrl = make_controller("rrbsi-afstik", arm)
    with pytest.raises(UnreachablePathError) as info:
        simulate(ctrl, FigureEight(), [0.0, 0.9 * np.pi], duration=1.0, plant=plant)
    assert info.value.t == 0.0
    assert np.allclose(info.value.point, [0.0, 0.0])
    assert "0.1 m" in str(info.value)
    # the nominal model alone accepts it
    simulate(ctrl, FigureEight(), [0.0, 0.9 * np.pi], duration=0.01)


def test_uncertainty_changes_the_tracking_error():
    arm = planar2()
    traj = Circle()
    q0 = [0.3, 1.2]
    base = simulate(make_controller("cik", arm), traj, q0, duration=2.0)
    u = Uncertainty(tool_extension=0.1)
    pert = simulate(make_controller("cik", arm), traj, q0, duration=2.0, plant=u.plant(arm))
    assert base.status == pert.status == "ok"
    assert not np.allclose(base.e, pert.e)
