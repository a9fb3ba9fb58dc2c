"""The constrained step: equal to DLS when nothing binds, viable, torque-bounded, counted."""

import numpy as np
import pytest

from afstik import make_controller, simulate
from afstik.constraints import (
    AccelerationLimit,
    ConstrainedStep,
    Limit,
    PositionLimit,
    Rows,
    VelocityLimit,
)
from afstik.controllers.inverse import DampedLeastSquares, ExactInverse, make_inverse
from afstik.controllers.nullspace import make_secondary
from afstik.kinematics import planar2
from afstik.paths.planar import FigureEight
from afstik.sim.actuators import ActuatorLimits
from afstik.sim.limits import JointLimits


def _far(n):
    """Limits that never bind on the runs below."""
    return [
        AccelerationLimit(1e7, n_joints=n),
        VelocityLimit(1e4, n_joints=n),
        PositionLimit(np.full(n, -1e3), np.full(n, 1e3)),
    ]


@pytest.mark.parametrize("method", ["cik", "rrbsi-afstik", "csosm-aik"])
def test_no_active_limit_equals_the_dls_step_planar(method):
    runs = {}
    for inv in (DampedLeastSquares(), ConstrainedStep(_far(2))):
        ctrl = make_controller(method, planar2(), inverse=inv)
        runs[inv.name] = simulate(ctrl, FigureEight(), [0.0, 2.8], duration=1.0, backend="python")
    dls, qp = runs["dls"], runs["qp"]
    assert qp.constraints["held_steps"] == 0 and qp.constraints["steps"] == dls.n_samples
    assert np.abs(qp.q - dls.q).max() < 1e-9
    assert np.abs(qp.kp - dls.kp).max() < 1e-9  # the supervisor saw the same task error


def test_no_active_limit_equals_the_exact_step():
    runs = []
    for inv in (ExactInverse(), ConstrainedStep(_far(2), unconstrained=ExactInverse())):
        ctrl = make_controller("rrbsi-afstik", planar2(), inverse=inv)
        runs.append(simulate(ctrl, FigureEight(), [0.0, 2.8], duration=1.0, backend="python"))
    assert np.abs(runs[0].q - runs[1].q).max() < 1e-9


def test_no_active_limit_equals_dls_with_a_null_space_task_on_the_panda():
    from afstik.kinematics.urdf import load_robot
    from afstik.paths.spatial import path_for_robot

    robot = load_robot("panda")
    path = path_for_robot(robot, robot.q_ref, "figure-eight")
    runs = []
    for inv in ("dls", ConstrainedStep(_far(7))):
        ctrl = make_controller("rrbsi-afstik", robot, inverse=inv)
        ctrl.secondary = make_secondary("centring", robot)
        runs.append(simulate(ctrl, path, robot.q_ref, duration=0.4, backend="python"))
    assert runs[1].constraints["held_steps"] == 0
    assert np.abs(runs[0].q - runs[1].q).max() < 1e-9
    assert np.abs(runs[0].e - runs[1].e).max() < 1e-9


class _Hold:
    """A fixed task point for a hand-written loop."""


def _drive_into_limit(inverse, steps=1500):
    """planar2 started at 3 rad/s on joint 1 towards its limit 0.25 rad away, pulled beyond it."""
    arm = planar2()
    ctrl = make_controller("cik", arm, inverse=inverse, kp=400.0, kd=40.0)
    q, qd, dt = np.array([0.3, 1.2]), np.array([3.0, 0.0]), 1e-3
    x_d = arm.fk(np.array([1.0, 1.2]))  # reached only past the limit
    qs = []
    for _ in range(steps):
        qdd = ctrl.step(q, qd, x_d, np.zeros(2), np.zeros(2), dt)
        q, qd = q + dt * qd + 0.5 * dt**2 * qdd, qd + dt * qdd
        qs.append(q.copy())
    return np.array(qs), qd


def test_viability_the_arm_started_at_speed_stops_inside_its_limit():
    upper = 0.55
    limits = [PositionLimit([-3.0, -3.0], [upper, 3.0], braking=20.0), AccelerationLimit(20.0, 2)]
    qs, qd = _drive_into_limit(ConstrainedStep(limits))
    assert qs[:, 0].max() <= upper + 1e-12
    assert abs(qd[0]) < 1e-3  # stopped there
    free, _ = _drive_into_limit("dls")  # without the limit it goes through
    assert free[:, 0].max() > upper + 0.1


def test_simulate_gives_the_step_the_run_limits_and_no_clamp_fires():
    lim = JointLimits([-0.2, -3.0], [3.0, 3.0], [5.0, 5.0], handling="enforce")
    ctrl = make_controller("rrbsi-afstik", planar2(), inverse="qp")
    res = simulate(ctrl, FigureEight(), [0.0, 2.8], duration=2.0, limits=lim, qd0=[-1.0, 0.0])
    assert res.meta["backend"] == "fast"  # afstik.fast.planar_qp
    assert [d["kind"] for d in res.constraints["limits"]] == ["position", "velocity"]
    assert res.constraints["active_steps"]["position"] > 0
    assert res.joint_limits["clamps"] == 0 and res.joint_limits["max_position_violation"] == 0.0
    # the same run clipped afterwards is clamped
    clipped = simulate(
        make_controller("rrbsi-afstik", planar2()), FigureEight(), [0.0, 2.8], duration=2.0,
        limits=lim, qd0=[-1.0, 0.0],
    )  # fmt: skip
    assert clipped.joint_limits["clamps"] > 0


def test_actuator_limits_are_honoured_not_clipped():
    act = ActuatorLimits.from_values(qd_max=1.5, qdd_max=15.0, n_joints=2)
    res = simulate(
        make_controller("cik", planar2(), inverse="qp"), FigureEight(), [0.0, 2.8],
        duration=1.0, actuators=act,
    )  # fmt: skip
    sat = res.actuators
    assert sum(sat["qdd_saturations"].values()) == 0 and sum(sat["qd_saturations"].values()) == 0
    assert res.constraints["active_steps"]["acceleration"] > 0


class _AtLeast(Limit):
    """qdd_0 >= value: infeasible next to a smaller acceleration bound."""

    kind = "test"

    def __init__(self, value, n):
        self.value, self.n_joints = value, n

    def rows(self, q, qd, dt):
        G = np.zeros((1, self.n_joints))
        G[0, 0] = 1.0
        return Rows(G, np.array([self.value]), np.array([np.inf]))


def test_a_solver_failure_falls_back_to_the_unconstrained_step_and_is_counted():
    step = ConstrainedStep([AccelerationLimit(1.0, 2), _AtLeast(5.0, 2)])
    J, b = np.eye(2), np.array([3.0, -2.0])
    qdd = step.step(J, b, np.zeros(2), np.zeros(2), 1e-3)
    assert np.allclose(qdd, DampedLeastSquares().solve(J, b))
    rep = step.report()
    assert rep["solver_failures"] == 1 and rep["first_failures"][0]["step"] == 0


def test_weights_favour_the_heavier_axis_under_a_bound():
    J, b = np.eye(2), np.array([3.0, 3.0])
    G = np.array([[1.0, 1.0]])

    class _Sum(Limit):
        kind, n_joints = "sum", 2

        def rows(self, q, qd, dt):
            return Rows(G, np.array([-np.inf]), np.array([2.0]))

    x = ConstrainedStep([_Sum()], weights=[1.0, 9.0]).step(J, b, np.zeros(2), np.zeros(2), 1e-3)
    # minimise (x1 - 3)^2 + 9 (x2 - 3)^2 with x1 + x2 = 2: x1 = 3 - 3.6, x2 = 3 - 0.4
    assert np.allclose(x, [-0.6, 2.6], atol=1e-5)


def test_make_inverse_qp_and_its_description():
    inv = make_inverse("qp", eps=0.1, lambda_max=0.2)
    assert isinstance(inv, ConstrainedStep) and inv.from_run
    assert inv.unconstrained.eps == 0.1 and "the run's limits" in repr(inv)
