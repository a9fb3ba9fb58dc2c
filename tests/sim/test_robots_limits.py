"""Joint-limit clamping and null-space projection (no robot model needed)."""

from __future__ import annotations

import numpy as np
import pytest

from afstik.controllers.inverse import DampedLeastSquares
from afstik.controllers.nullspace import JointCentring, JointLimitAvoidance
from afstik.errors import InputError
from afstik.sim.limits import JointLimits


def test_clamp_records_every_event():
    lim = JointLimits([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0], [2.0, 2.0, 0.5], names=["a", "b", "c"])
    q, qd = lim.clamp(np.array([-1.5, 0.0, 1.2]), np.array([-3.0, 0.1, 0.7]), k=7)
    np.testing.assert_allclose(q, [-1.0, 0.0, 1.0])
    np.testing.assert_allclose(qd, [0.0, 0.1, 0.0])
    assert [e[:3] for e in lim.events] == [(7, 0, "lower"), (7, 2, "upper")]
    q, qd = lim.clamp(np.array([0.0, 0.0, 0.0]), np.array([0.0, -2.5, 0.6]), k=8)
    np.testing.assert_allclose(qd, [0.0, -2.0, 0.5])
    assert len(lim.events) == 4 and lim.events[-1][2] == "velocity"
    rep = lim.report(np.arange(9.0), np.zeros((9, 3)), np.zeros((9, 3)))
    assert rep["clamps"] == 4 and rep["clamps_by_kind"] == {"lower": 1, "upper": 1, "velocity": 2}
    assert rep["clamps_by_joint"] == {"a": 1, "b": 1, "c": 2}
    assert lim.events_array().shape == (4, 5)


def test_state_inside_the_limits_is_untouched():
    lim = JointLimits([-1.0], [1.0], [1.0])
    q, qd = np.array([0.5]), np.array([0.5])
    q2, qd2 = lim.clamp(q, qd, 0)
    assert q2 is q and qd2 is qd and not lim.events


def test_bad_limits():
    with pytest.raises(InputError):
        JointLimits([1.0], [-1.0])
    with pytest.raises(InputError):
        JointLimits([0.0], [1.0], handling="soft")


def test_null_space_motion_leaves_the_task_alone():
    rng = np.random.default_rng(0)
    J = rng.standard_normal((3, 7))
    q, qd = rng.uniform(-0.95, 0.95, 7), rng.standard_normal(7)
    for task in (
        JointCentring(-np.ones(7), np.ones(7)),
        JointLimitAvoidance(-np.ones(7), np.ones(7), margin=0.5),
    ):
        dq = task.projected(J, q, qd)
        np.testing.assert_allclose(J @ dq, 0.0, atol=1e-12 * (1 + np.abs(dq).max()))
        # a square J has no null space
        assert not task.projected(rng.standard_normal((7, 7)), q, qd).any()


def test_limit_avoidance_pushes_only_near_a_limit():
    task = JointLimitAvoidance([-1.0, -1.0], [1.0, 1.0], margin=0.1, kp=1.0, kd=1e-9)
    a = task.acceleration(np.array([0.0, 0.95]), np.zeros(2))
    assert a[0] == 0.0 and a[1] < 0.0
    a2 = task.acceleration(np.array([0.0, 0.99]), np.zeros(2))
    assert a2[1] < a[1]  # stronger closer to the limit
    assert task.acceleration(np.array([-0.97, 0.0]), np.zeros(2))[0] > 0.0


def test_dls_solves_wide_systems_exactly_away_from_singularities():
    rng = np.random.default_rng(1)
    J = rng.standard_normal((3, 7))
    b = rng.standard_normal(3)
    qdd = DampedLeastSquares().solve(J, b)
    np.testing.assert_allclose(J @ qdd, b, atol=1e-12)
    np.testing.assert_allclose(qdd, np.linalg.pinv(J) @ b, atol=1e-12)  # minimum norm
