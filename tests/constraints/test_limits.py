"""The limits' rows: each one against the quantity it bounds, computed directly."""

import doctest
import importlib

import numpy as np
import pytest

from afstik.constraints import (
    AccelerationLimit,
    NominalDynamics,
    PositionLimit,
    TorqueLimit,
    VelocityLimit,
    run_limits,
)
from afstik.errors import InputError
from afstik.sim.actuators import ActuatorLimits
from afstik.sim.limits import JointLimits

MODULES = [
    "afstik.constraints",
    "afstik.constraints.limit",
    "afstik.constraints.acceleration",
    "afstik.constraints.velocity",
    "afstik.constraints.position",
    "afstik.constraints.torque",
    "afstik.constraints.step",
    "afstik.constraints.binding",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    failures, attempted = doctest.testmod(
        importlib.import_module(name), optionflags=doctest.NORMALIZE_WHITESPACE
    )
    assert failures == 0 and attempted > 0


def test_velocity_rows_bound_the_next_sample_velocity():
    lim = VelocityLimit([1.0, 2.0])
    qd, dt = np.array([0.5, -1.9]), 1e-2
    rows = lim.rows(np.zeros(2), qd, dt)
    for x in (rows.lower, rows.upper):
        assert np.allclose(np.abs(qd + dt * x), [1.0, 2.0])


def test_position_rows_stop_inside_from_full_speed_both_ways():
    # a joint driven hard towards each limit in turn never crosses it (exact hold)
    lim = PositionLimit([-0.5], [0.5], braking=8.0)
    for sign in (1.0, -1.0):
        q, qd, dt = np.zeros(1), np.array([2.5 * sign]), 1e-3  # brakes in 0.39 rad
        worst = 0.0
        for _ in range(2000):
            r = lim.rows(q, qd, dt)
            qdd = np.clip(sign * 1e3, r.lower, r.upper)
            q, qd = q + dt * qd + 0.5 * dt**2 * qdd, qd + dt * qdd
            worst = max(worst, sign * q[0])
        assert worst <= 0.5 + 1e-12
        assert abs(qd[0]) < 1e-3


def test_position_rows_with_euler_integration_stop_inside():
    lim = PositionLimit([-0.5], [0.5], braking=8.0, integrator="euler")
    q, qd, dt = np.zeros(1), np.array([2.5]), 1e-3
    for _ in range(2000):
        qdd = min(1e3, lim.rows(q, qd, dt).upper[0])
        qd = qd + dt * qdd
        q = q + dt * qd  # semi-implicit Euler, as MuJoCo
        assert q[0] <= 0.5 + 1e-12


def test_position_rows_without_viability_would_overshoot():
    # the next-sample bound alone lets the joint arrive at speed: the braking term is what stops it
    lim = PositionLimit([-0.5], [0.5], braking=8.0)
    q, qd, dt = np.array([0.4]), np.array([3.0]), 1e-3
    bound = lim.rows(q, qd, dt).upper[0]
    next_sample_only = (0.5 - q[0] - dt * qd[0]) / (0.5 * dt**2)
    assert bound < -8.0 * 0.9 and next_sample_only > 0  # must already brake hard


def test_torque_rows_match_rnea():
    from afstik.kinematics.urdf import load_robot
    from afstik.plants.inverse_dynamics import PinocchioRNEA

    robot = load_robot("panda")
    rnea = PinocchioRNEA(robot)
    rng = np.random.default_rng(1)
    q, qd, x = robot.q_ref + 0.2 * rng.standard_normal(7), *rng.standard_normal((2, 7))
    tau_max = np.array(robot.model.effortLimit)
    for dyn in (NominalDynamics(rnea), NominalDynamics(_Generic(rnea))):
        r = TorqueLimit(tau_max, dyn).rows(q, qd, 1e-3)
        tau = rnea(q, qd, x)
        assert np.allclose(r.G @ x - r.upper, tau - tau_max, atol=1e-9)
        assert np.allclose(r.G @ x - r.lower, tau + tau_max, atol=1e-9)


class _Generic:
    """An inverse dynamics Pinocchio's shortcut does not recognise (the n + 1 calls path)."""

    def __init__(self, inner):
        self.inner, self.n_joints, self.name = inner, inner.n_joints, "generic"

    def __call__(self, q, qd, qdd):
        return self.inner(q, qd, qdd)


def test_bad_bounds_are_refused_with_the_field_named():
    with pytest.raises(InputError, match="qdd_max"):
        AccelerationLimit([1.0, -2.0])
    with pytest.raises(InputError, match="qd_max"):
        VelocityLimit(0.0, n_joints=2)
    with pytest.raises(InputError, match="upper"):
        PositionLimit([0.0], [-1.0])
    with pytest.raises(InputError, match="integrator"):
        PositionLimit([0.0], [1.0], integrator="rk4")


def test_run_limits_reads_the_run():
    jl = JointLimits([-1, -1], [1, 1], [3.0, np.inf])
    act = ActuatorLimits.from_values(qd_max=2.0, n_joints=2)
    lims = run_limits(2, joint_limits=jl, actuators=act)
    assert [lim.kind for lim in lims] == ["position", "velocity"]
    assert lims[1].qd_max.tolist() == [2.0, 2.0]
    assert lims[0].braking.tolist() == [10.0, 10.0]  # the stated default, no qdd_max
    assert run_limits(2, joint_limits=JointLimits([-1, -1], [1, 1], handling="off")) == []
