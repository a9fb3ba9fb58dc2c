"""Continuous (unbounded revolute) joints: angles in afstik's state, (cos, sin) in Pinocchio."""

from __future__ import annotations

import json

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")
pytest.importorskip("scipy")

import afstik  # noqa: E402
from afstik.cli import main  # noqa: E402
from afstik.controllers import make_controller  # noqa: E402
from afstik.kinematics.urdf import example_robot_data_root, load_robot  # noqa: E402
from afstik.paths.spatial import path_for_robot  # noqa: E402
from afstik.sim.limits import JointLimits  # noqa: E402

# (name, type, parent, child, origin xyz, axis): yaw, shoulder, elbow, wrist roll
JOINTS = (
    ("yaw", "continuous", "base", "l1", "0 0 0.1", "0 0 1"),
    ("shoulder", "revolute", "l1", "l2", "0 0 0.1", "0 1 0"),
    ("elbow", "revolute", "l2", "l3", "0.3 0 0", "0 1 0"),
    ("roll", "continuous", "l3", "l4", "0.25 0 0", "1 0 0"),
)
INERTIAL = (
    '<inertial><mass value="1"/><origin xyz="0.05 0 0"/>'
    '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'
)


def arm_urdf() -> str:
    """A 4-joint arm with two continuous joints; its tip sits off the roll axis."""
    parts = ['<?xml version="1.0"?>', '<robot name="carm">', '  <link name="base"/>']
    for name, kind, parent, child, xyz, axis in JOINTS:
        limit = '<limit lower="-2" upper="2" effort="50" velocity="3"/>'
        if kind == "continuous":
            limit = '<limit effort="50" velocity="3"/>'
        parts += [
            f'  <joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{xyz}"/><axis xyz="{axis}"/>{limit}</joint>',
            f'  <link name="{child}">{INERTIAL}</link>',
        ]
    parts += [
        '  <joint name="tip_joint" type="fixed"><parent link="l4"/><child link="tip"/>'
        '<origin xyz="0.05 0.04 0"/></joint>',
        '  <link name="tip"/>',
        "</robot>",
    ]
    return "\n".join(parts) + "\n"


@pytest.fixture(scope="module")
def arm_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("carm") / "carm.urdf"
    path.write_text(arm_urdf())
    return path


def _kinova():
    path = example_robot_data_root() / "kinova_description/robots/kinova.urdf"
    return str(path)


@pytest.fixture(scope="module", params=["carm", "kinova"])
def robot(request, arm_path):
    """Each arm with the full pose task."""
    src = str(arm_path) if request.param == "carm" else _kinova()
    return load_robot(src, task="pose")


def test_angles_map_to_cos_sin_and_back(arm_path):
    robot = load_robot(str(arm_path))
    assert robot.model.nq == 6 and robot.n_joints == 4
    assert robot.continuous.tolist() == [True, False, False, True]
    q = np.array([4.0, 0.3, -0.5, -3.5])  # beyond pi on both continuous joints
    qp = robot.configuration(q)
    assert np.allclose(qp, [np.cos(4.0), np.sin(4.0), 0.3, -0.5, np.cos(-3.5), np.sin(-3.5)])
    back = robot.coordinates(qp)
    assert np.allclose(np.cos(back), np.cos(q)) and np.allclose(np.sin(back), np.sin(q))
    assert np.allclose(back[1:3], q[1:3])
    # no position limit on a continuous joint; the URDF limits on the others
    assert robot.lower.tolist() == [-np.inf, -2.0, -2.0, -np.inf]
    assert robot.upper.tolist() == [np.inf, 2.0, 2.0, np.inf]


def test_continuous_joints_are_never_position_clamped(arm_path):
    robot = load_robot(str(arm_path))
    lim = JointLimits.from_robot(robot)
    q, qd = lim.clamp(np.array([50.0, 2.5, 0.0, -50.0]), np.zeros(4), k=3)
    assert q.tolist() == [50.0, 2.0, 0.0, -50.0]
    assert [(e[1], e[2]) for e in lim.events] == [(1, "upper")]
    rep = lim.report(np.zeros(1), q[None], np.zeros((1, 4)))
    assert rep["max_position_violation"] == 0.0 and np.isfinite(rep["min_margin"])


def test_jacobians_match_finite_differences(robot):
    """J (linear and angular rows, LOCAL_WORLD_ALIGNED) and Jdot against central differences."""
    rng = np.random.default_rng(1)
    n, h = robot.n_joints, 1e-6
    q = robot.q_ref + rng.uniform(-0.3, 0.3, n)
    q[robot.continuous] += 3.0  # past pi: the angle, not the (cos, sin) pair, is the state
    qd = rng.uniform(-1.0, 1.0, n)
    _, J, Jd = robot.evaluate(q, qd)
    for j in range(n):
        dq = np.zeros(n)
        dq[j] = h
        (p1, R1), (p0, R0) = robot.placement(q + dq), robot.placement(q - dq)
        v = (p1 - p0) / (2 * h)
        w = pin.log3(R1 @ R0.T) / (2 * h)
        np.testing.assert_allclose(J[:3, j], v, atol=1e-7)
        np.testing.assert_allclose(J[3:, j], w, atol=1e-7)
    Jdot = (robot.jacobian(q + h * qd) - robot.jacobian(q - h * qd)) / (2 * h)
    np.testing.assert_allclose(Jd, Jdot, atol=1e-6)


def test_compiled_step_equals_the_readable_one(robot):
    if robot.n_joints < 6:  # the compiled step needs m <= n
        robot = load_robot(str(robot.urdf_path), task="position")
    q0 = robot.q_ref.copy()
    q0[robot.continuous] = 3.0
    traj = path_for_robot(robot, q0, "circle", size=0.03)
    runs = [
        afstik.simulate(
            make_controller("rrbsi-afstik", robot),
            traj,
            q0,
            duration=0.4,
            backend=b,
            limits=JointLimits.from_robot(robot),
        )  # fmt: skip
        for b in ("fast", "python")
    ]
    fast, slow = runs
    assert fast.meta["backend"] == "fast" and slow.meta["backend"] == "python"
    assert fast.status == slow.status == "ok"
    for f in ("q", "qd", "x", "e", "e_dot", "kp", "kd"):
        np.testing.assert_allclose(getattr(fast, f), getattr(slow, f), rtol=0, atol=1e-9)


def test_mujoco_makes_continuous_joints_unlimited_hinges(arm_path):
    pytest.importorskip("mujoco")
    from afstik.plants.mujoco import MujocoPlant

    robot = load_robot(str(arm_path))
    m = MujocoPlant(robot).model
    limited = {m.joint(j).name: bool(m.jnt_limited[j]) for j in range(m.njnt)}
    assert limited == {"yaw": False, "shoulder": True, "elbow": True, "roll": False}
    assert set(m.jnt_type.tolist()) == {3}  # mjJNT_HINGE


def test_cli_runs_an_arm_with_continuous_joints(tmp_path, capsys):
    out = tmp_path / "kinova"
    code = main(["run", "--robot", _kinova(), "--duration", "1", "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["joint_limits"]["clamps"] == 0


def test_dynamics_and_drawings_take_the_angles(arm_path):
    """RNEA, the report's arm drawing and the ROS 2 frames convert q like the kinematics."""
    from afstik.plants.inverse_dynamics import PinocchioRNEA
    from afstik.report.arm import urdf_points

    robot = load_robot(str(arm_path))
    q, qd, qdd = np.array([4.0, 0.3, -0.5, -3.5]), np.full(4, 0.2), np.full(4, -0.1)
    tau = PinocchioRNEA(robot)(q, qd, qdd)
    data = robot.model.createData()
    np.testing.assert_allclose(
        tau, pin.rnea(robot.model, data, robot.configuration(q), qd, qdd), atol=1e-12
    )
    np.testing.assert_allclose(urdf_points(robot, q)[0, -1], robot.placement(q)[0], atol=1e-12)
