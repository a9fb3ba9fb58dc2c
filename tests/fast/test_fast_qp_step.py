"""The compiled constrained (QP) step equals the readable one on the Panda (kinematic, MuJoCo)."""

import numpy as np
import pytest

from afstik import make_controller, simulate
from afstik.constraints import AccelerationLimit, ConstrainedStep, PositionLimit, VelocityLimit
from afstik.sim.limits import JointLimits

pytest.importorskip("pinocchio")
pytest.importorskip("daqp")


@pytest.fixture(scope="module")
def panda():
    from afstik.kinematics.urdf import load_robot
    from afstik.paths.spatial import path_for_robot

    robot = load_robot("panda")
    return robot, path_for_robot(robot, robot.q_ref, "figure-eight")


def _pair(robot, path, inverse, plant=None, limits=None, method="cik", **kw):
    """The same run on the readable and the compiled loop: ``(readable, fast)``."""
    out = []
    for backend in ("python", "fast"):
        ctrl = make_controller(method, robot, inverse=inverse() if callable(inverse) else inverse)
        res = simulate(ctrl, path, robot.q_ref, plant=plant() if plant else None, limits=limits,
                       backend=backend, **kw)  # fmt: skip
        assert res.meta["backend"] == backend
        out.append(res)
    return out


def _same(a, b, keys=("q", "qd", "e", "e_dot", "kp", "damping")):
    for key in keys:
        assert np.abs(getattr(a, key) - getattr(b, key)).max() < 1e-9, key
    ca, cb = a.constraints, b.constraints
    for key in ("steps", "held_steps", "active_steps", "active_rows", "solver_failures"):
        assert ca[key] == cb[key], key
    assert ca["first_failures"] == cb["first_failures"]
    assert a.status == b.status and a.reason == b.reason


def _near_upper(robot, room=0.08):
    """The Panda's joint limits with joint 1's upper limit ``room`` (rad) above the start."""
    upper = robot.upper.copy()
    upper[0] = robot.q_ref[0] + room
    return JointLimits(robot.lower, upper, robot.velocity_limit)


def test_position_limit_active_on_the_kinematic_panda_equals_readable(panda):
    robot, path = panda
    limits = _near_upper(robot)
    qd0 = np.zeros(7)
    qd0[0] = 1.0  # towards the limit (braking at 10 rad/s^2 needs 0.05 rad): the rows act
    slow, fast = _pair(robot, path, "qp", limits=limits, duration=0.6, qd0=qd0)
    _same(slow, fast)
    assert fast.constraints["active_steps"]["position"] > 0
    assert fast.joint_limits["clamps"] == 0
    # viability on the fast path: the joint stops inside its range
    assert fast.q[:, 0].max() <= limits.upper[0] + 1e-12


def test_torque_and_position_limits_on_the_mujoco_panda_with_payload_equal_readable(panda):
    pytest.importorskip("mujoco")
    from afstik.plants.mujoco import MujocoPlant

    robot, path = panda
    slow, fast = _pair(robot, path, "qp", plant=lambda: MujocoPlant(robot, payload=3.0),
                       limits=_near_upper(robot, 0.06), duration=0.4,
                       qd0=np.r_[0.8, np.zeros(6)])  # fmt: skip
    _same(slow, fast)
    assert np.abs(slow.tau - fast.tau).max() < 1e-9
    assert fast.constraints["active_steps"]["torque"] > 0
    assert fast.constraints["active_steps"]["position"] > 0
    assert fast.torque["torque_clips"] == 0


def test_no_active_limit_the_fast_qp_step_is_the_fast_dls_step(panda):
    robot, path = panda
    far = [
        AccelerationLimit(1e7, n_joints=7),
        VelocityLimit(1e4, n_joints=7),
        PositionLimit(np.full(7, -1e3), np.full(7, 1e3)),
    ]
    runs = []
    for inv in ("dls", ConstrainedStep(far)):
        ctrl = make_controller("rrbsi-afstik", robot, inverse=inv)
        runs.append(simulate(ctrl, path, robot.q_ref, duration=0.4, backend="fast"))
    assert runs[1].constraints["held_steps"] == 0
    assert runs[1].constraints["steps"] == runs[1].n_samples
    for key in ("q", "e", "kp"):
        assert np.abs(getattr(runs[0], key) - getattr(runs[1], key)).max() < 1e-9


def test_solver_failures_fall_back_alike(panda):
    """Braking assumed at 50 rad/s^2 next to a 2 rad/s^2 bound: the rows become infeasible."""
    robot, path = panda
    upper = robot.upper.copy()
    upper[0] = robot.q_ref[0] + 0.02

    def step():
        return ConstrainedStep([
            PositionLimit(robot.lower, upper, braking=50.0), AccelerationLimit(2.0, n_joints=7)
        ])  # fmt: skip

    slow, fast = _pair(robot, path, step, duration=0.2, qd0=np.r_[1.0, np.zeros(6)])
    _same(slow, fast)
    assert fast.constraints["solver_failures"] > 0


def test_make_controller_keeps_the_readable_qp_step():
    from afstik.kinematics.urdf import load_robot

    ctrl = make_controller("cik", load_robot("panda"), inverse="qp", backend="auto")
    assert isinstance(ctrl.inverse, ConstrainedStep)
    with pytest.raises(Exception, match="constrained step"):
        make_controller("cik", load_robot("panda"), inverse="qp", backend="fast")
