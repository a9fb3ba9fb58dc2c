"""URDF robots through Pinocchio: kinematics, pose tasks, redundancy, limits, CLI.

Skipped when Pinocchio (the ``afstik[robots]`` extra) is not installed.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")
pytest.importorskip("scipy")

from afstik.cli import main  # noqa: E402
from afstik.controllers import make_controller  # noqa: E402
from afstik.controllers.nullspace import JointCentring  # noqa: E402
from afstik.errors import AfstikError, InputError  # noqa: E402
from afstik.kinematics import PlanarArm, numerical_jacobian, numerical_jacobian_dot  # noqa: E402
from afstik.kinematics.urdf import (  # noqa: E402
    RobotModelError,
    URDFRobot,
    load_robot,
    parse_task,
)
from afstik.paths.spatial import ConstantOrientation, make_path3d, path_for_robot  # noqa: E402
from afstik.sim.limits import JointLimits  # noqa: E402
from afstik.sim.simulator import simulate  # noqa: E402


@pytest.fixture(scope="module")
def panda():
    return load_robot("panda", task="position")


def _random_state(robot, seed=0, spread=0.3):
    rng = np.random.default_rng(seed)
    q = np.clip(
        robot.q_ref + spread * rng.standard_normal(robot.n_joints), robot.lower, robot.upper
    )
    return q, rng.standard_normal(robot.n_joints)


def _fd_spatial_jacobian(robot, q, h=1e-6):
    """Columns: [dp/dq_j ; w_j] with w_j = log(R(q + h e_j) R(q - h e_j)^T) / (2 h)."""
    cols = []
    for j in range(robot.n_joints):
        dq = np.zeros(robot.n_joints)
        dq[j] = h
        p1, R1 = robot.placement(q + dq)
        p0, R0 = robot.placement(q - dq)
        cols.append(np.concatenate([(p1 - p0) / (2 * h), pin.log3(R1 @ R0.T) / (2 * h)]))
    return np.stack(cols, axis=1)


# -- kinematics -------------------------------------------------------------
@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_jacobian_and_jdot_match_finite_differences(name):
    robot = load_robot(name, task="pose")
    for seed in range(3):
        q, qd = _random_state(robot, seed)
        x, J, Jdot = robot.evaluate(q, qd)
        np.testing.assert_allclose(x, robot.fk(q), atol=1e-12)
        np.testing.assert_allclose(J, robot.jacobian(q), atol=1e-12)
        np.testing.assert_allclose(J, _fd_spatial_jacobian(robot, q), atol=1e-7)
        np.testing.assert_allclose(Jdot, robot.jacobian_dot(q, qd), atol=1e-12)
        np.testing.assert_allclose(Jdot, numerical_jacobian_dot(robot.jacobian, q, qd), atol=1e-6)


def test_position_rows_are_the_derivative_of_fk(panda):
    q, _ = _random_state(panda, 4)
    np.testing.assert_allclose(panda.jacobian(q), numerical_jacobian(panda.fk, q), atol=1e-7)


def test_pose_error_is_the_log_map_and_independent_of_the_reference():
    robot = load_robot("ur5", task="pose")
    q1, _ = _random_state(robot, 1)
    q2, _ = _random_state(robot, 2)
    (p1, R1), (p2, R2) = robot.placement(q1), robot.placement(q2)
    e = robot.task_error(robot.fk(q1), robot.fk(q2))
    np.testing.assert_allclose(e[:3], p1 - p2, atol=1e-12)
    np.testing.assert_allclose(e[3:], pin.log3(R1 @ R2.T), atol=1e-10)
    np.testing.assert_allclose(robot.rotation(robot.fk(q1)[3:]), R1, atol=1e-12)


def test_task_subsets_pick_rows():
    assert parse_task("position") == ("x", "y", "z")
    assert parse_task("pose") == ("x", "y", "z", "rx", "ry", "rz")
    assert parse_task("rz,x,z") == ("x", "z", "rz")
    for bad in ("x,x", "x,w", ""):
        with pytest.raises(InputError):
            parse_task(bad)
    full = load_robot("ur5", task="pose")
    sub = load_robot("ur5", task="x,z,rz")
    q, qd = _random_state(full, 3)
    x6, J6, Jd6 = full.evaluate(q, qd)
    x3, J3, Jd3 = sub.evaluate(q, qd)
    rows = [0, 2, 5]
    np.testing.assert_allclose(x3, x6[rows], atol=1e-12)
    np.testing.assert_allclose(J3, J6[rows], atol=1e-12)
    np.testing.assert_allclose(Jd3, Jd6[rows], atol=1e-12)


def test_reference_postures():
    panda = load_robot("panda")
    np.testing.assert_allclose(
        panda.q_ref, [0, -np.pi / 4, 0, -3 * np.pi / 4, 0, np.pi / 2, np.pi / 4], atol=1e-4
    )
    assert panda.n_joints == 7 and "panda_finger_joint1" not in panda.joint_names
    ur5 = load_robot("ur5")
    assert ur5.n_joints == 6
    assert np.linalg.svd(load_robot("ur5", task="pose").jacobian(ur5.q_ref))[1].min() > 0.05


# -- planar arm written as a URDF -------------------------------------------
def planar_urdf(lengths) -> str:
    """URDF text of a planar arm: revolute joints about z, links along x (m)."""
    parts = ['<?xml version="1.0"?>', '<robot name="planar_urdf">', '  <link name="base"/>']
    parent, offset = "base", 0.0
    for i, a in enumerate(lengths, start=1):
        parts += [
            f'  <joint name="j{i}" type="revolute">',
            f'    <parent link="{parent}"/><child link="l{i}"/>',
            f'    <origin xyz="{offset} 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>',
            '    <limit lower="-10" upper="10" effort="1" velocity="100"/>',
            "  </joint>",
            f'  <link name="l{i}"/>',
        ]
        parent, offset = f"l{i}", a
    parts += [
        '  <joint name="tip_joint" type="fixed">',
        f'    <parent link="{parent}"/><child link="tip"/><origin xyz="{offset} 0 0"/>',
        "  </joint>",
        '  <link name="tip"/>',
        "</robot>",
    ]
    return "\n".join(parts) + "\n"


@pytest.fixture()
def planar_pair(tmp_path):
    lengths = [0.7, 0.5, 0.3]
    path = tmp_path / "planar3.urdf"
    path.write_text(planar_urdf(lengths))
    urdf = load_robot(str(path), frame="tip", task="x,y,rz")
    return urdf, PlanarArm(lengths, task="pose")


def test_planar_urdf_matches_planar_backend(planar_pair):
    urdf, arm = planar_pair
    assert urdf.n_joints == 3 and np.allclose(urdf.R_ref, np.eye(3))
    rng = np.random.default_rng(5)
    for _ in range(5):
        q = rng.uniform(-1.0, 1.0, 3)
        qd = rng.standard_normal(3)
        for a, b in zip(urdf.evaluate(q, qd), arm.evaluate(q, qd), strict=True):
            np.testing.assert_allclose(a, b, atol=1e-12)


def test_planar_urdf_closed_loop_matches_planar_backend(planar_pair):
    from afstik.paths.planar import Circle, WithOrientation

    urdf, arm = planar_pair
    traj = WithOrientation(Circle(cx=0.6, cy=0.4, radius=0.1, omega=1.0), phi=0.5)
    q0 = np.array([0.2, 0.8, -0.4])
    runs = [
        simulate(make_controller("rrbsi-afstik", m), traj, q0, duration=1.0) for m in (urdf, arm)
    ]
    np.testing.assert_allclose(runs[0].q, runs[1].q, atol=1e-9)
    np.testing.assert_allclose(runs[0].e, runs[1].e, atol=1e-9)


# -- closed-loop runs ---------------------------------------------------------
def test_panda_tracks_a_3d_figure_eight_within_1mm(panda):
    q0 = panda.q_ref
    traj = make_path3d("figure-eight", panda.fk(q0))
    ctrl = make_controller("rrbsi-afstik", panda)
    res = simulate(ctrl, traj, q0, duration=traj.period, limits=JointLimits.from_robot(panda))
    assert res.status == "ok"
    late = res.t >= 2.0
    err = np.linalg.norm(res.e[late], axis=1)
    assert err.max() < 1e-3
    # one whole figure-eight: 0.4 m side to side, 0.16 m up and down
    assert np.ptp(res.x_d[:, 1]) > 0.3 and np.ptp(res.x_d[:, 2]) > 0.1
    assert res.joint_limits["clamps"] == 0


def test_ur5_full_pose_run_converges():
    ur5 = load_robot("ur5", task="pose")
    q0 = ur5.q_ref
    x0 = ur5.fk(q0)
    # start 2 cm and 0.05 rad away from the path
    path = make_path3d("circle", x0[:3] + [0.015, -0.01, 0.008], period=8.0)
    traj = ConstantOrientation(path, tuple(x0[3:] + [0.03, -0.03, 0.02]))
    res = simulate(make_controller("rrbsi-afstik", ur5), traj, q0, duration=6.0)
    assert res.status == "ok"
    e0, e_end = np.abs(res.e[0]), np.abs(res.e[-1])
    assert e0.max() > 0.01
    assert e_end.max() < 1e-3
    late = res.t >= 5.0
    assert np.abs(res.e[late]).max() < 2e-3
    # the recorded x is the robot's own coordinates
    np.testing.assert_allclose(res.x[-1], ur5.fk(res.q[-1]), atol=1e-12)


def test_subset_task_run_converges():
    ur5 = load_robot("ur5", task="x,y,z,rz")
    traj = path_for_robot(ur5, ur5.q_ref, "line", size=0.1, period=6.0)
    assert traj.dim == 4
    res = simulate(make_controller("cik", ur5), traj, ur5.q_ref, duration=3.0)
    assert res.status == "ok" and np.abs(res.e[-1]).max() < 1e-4


def test_redundant_dls_and_null_space_centring(panda):
    q0 = panda.q_ref
    traj = make_path3d("circle", panda.fk(q0), period=6.0)
    plain = simulate(make_controller("cik", panda), traj, q0, duration=3.0)
    ctrl = make_controller("cik", panda)
    ctrl.secondary = JointCentring(panda.lower, panda.upper)
    centred = simulate(ctrl, traj, q0, duration=3.0)
    mid = 0.5 * (panda.lower + panda.upper)
    d_plain = np.linalg.norm(plain.q[-1] - mid)
    d_centred = np.linalg.norm(centred.q[-1] - mid)
    assert d_centred < d_plain - 0.1
    # the secondary task does not disturb the main one
    assert np.abs(centred.e[centred.t >= 1.0]).max() < 1e-4


def _line_to_the_limits(panda, handling, secondary=None):
    """Stretch the Panda 0.5 m forward: joint 6 passes its upper limit."""
    q0 = panda.q_ref
    traj = make_path3d("line", panda.fk(q0), rpy=(0, 0, -np.pi / 2), size=0.5, period=5.0)
    ctrl = make_controller("cik", panda)
    if secondary:
        from afstik.controllers.nullspace import make_secondary

        ctrl.secondary = make_secondary(secondary, panda)
    lim = JointLimits.from_robot(panda, handling)
    return simulate(ctrl, traj, q0, duration=5.0, limits=lim)


def test_joint_limits_enforced_avoided_or_ignored(panda):
    off = _line_to_the_limits(panda, "off")
    assert off.joint_limits["handling"] == "off"
    assert off.joint_limits["max_position_violation"] > 0.05 and off.joint_limits["clamps"] == 0

    enforced = _line_to_the_limits(panda, "enforce")
    lim = enforced.joint_limits
    assert lim["handling"] == "enforce" and lim["clamps"] > 0
    assert lim["max_position_violation"] == 0.0
    assert enforced.clamps.shape == (lim["clamps"], 5)
    assert np.all(enforced.q <= panda.upper + 1e-12) and np.all(enforced.q >= panda.lower - 1e-12)
    assert lim["first_clamps"][0]["joint"] in panda.joint_names

    avoided = _line_to_the_limits(panda, "avoid", secondary="limits")
    lim = avoided.joint_limits
    assert lim["handling"] == "avoid" and lim["clamps"] == 0
    assert lim["max_position_violation"] == 0.0 and lim["min_margin"] > 0
    assert np.abs(avoided.e).max() < 1e-4  # the task is still tracked


def test_velocity_limits_are_clamped(panda):
    lim = JointLimits(panda.lower, panda.upper, np.full(7, 0.05), handling="enforce")
    traj = make_path3d("figure-eight", panda.fk(panda.q_ref))
    res = simulate(make_controller("cik", panda), traj, panda.q_ref, duration=1.0, limits=lim)
    assert res.joint_limits["clamps_by_kind"]["velocity"] > 0
    assert np.abs(res.qd).max() <= 0.05 + 1e-12


# -- errors -------------------------------------------------------------------
def test_unknown_frame_lists_the_frames():
    with pytest.raises(InputError) as info:
        load_robot("panda", frame="no_such_frame")
    msg = str(info.value)
    assert "no_such_frame" in msg and "panda_hand_tcp" in msg and "panda_link7" in msg


def test_broken_urdf_reports_the_parser_reason(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text(
        planar_urdf([1.0]).replace('<limit lower="-10" upper="10" effort="1" velocity="100"/>', "")
    )
    with pytest.raises(RobotModelError) as info:
        load_robot(str(bad))
    assert "does not specify limits" in str(info.value)
    assert isinstance(info.value, AfstikError)


def test_floating_joints_are_refused_in_one_line(tmp_path):
    text = planar_urdf([1.0]).replace('type="revolute"', 'type="floating"')
    (tmp_path / "f.urdf").write_text(text)
    with pytest.raises(RobotModelError, match="revolute, continuous and prismatic") as info:
        load_robot(str(tmp_path / "f.urdf"))
    assert "\n" not in str(info.value) and "j1" in str(info.value)


# -- CLI ------------------------------------------------------------------------
def test_cli_panda_run_writes_the_planar_outputs(tmp_path, capsys):
    out = tmp_path / "panda"
    code = main(["run", "--robot", "panda", "--duration", "0.5", "--out", str(out)])
    assert code == 0
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert {"xd_x", "x_y", "e_z", "kp_x", "kd_z", "q7", "qd7"} <= set(header)
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["axes"] == ["x", "y", "z"] and doc["robot"] == "panda"
    assert doc["joint_limits"]["handling"] == "enforce"
    assert doc["settings"]["frame"] == "panda_hand_tcp"
    assert "max position error" in capsys.readouterr().out


def test_cli_ur5_pose_axes(tmp_path):
    out = tmp_path / "ur5"
    args = ["run", "--robot", "ur5", "--task", "pose", "--trajectory", "circle"]
    assert main(args + ["--duration", "0.3", "--method", "cik", "--out", str(out)]) == 0
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["axes"] == ["x", "y", "z", "rx", "ry", "rz"]


def test_cli_waypoints(tmp_path):
    csv = tmp_path / "wp.csv"
    ur5 = load_robot("ur5")
    p = ur5.fk(ur5.q_ref)
    rows = [(0.0, *p), (1.0, *(p + [0.05, 0.0, 0.0])), (2.0, *(p + [0.05, 0.05, 0.0]))]
    csv.write_text("t,x,y,z\n" + "".join(",".join(f"{v:.9g}" for v in r) + "\n" for r in rows))
    args = ["run", "--robot", "ur5", "--trajectory", "waypoints", "--waypoints", str(csv)]
    assert main(args + ["--method", "cik", "--out", str(tmp_path / "o")]) == 0
    doc = json.loads((tmp_path / "o" / "metrics.json").read_text())
    assert doc["duration"] == pytest.approx(2.0)
    assert max(doc["max_abs_error"].values()) < 1e-4


@pytest.mark.parametrize(
    "extra, needle",
    [
        (["--robot", "panda", "--frame", "nope"], "panda_hand_tcp"),
        (["--robot", "BROKEN"], "does not specify limits"),
        (["--robot", "missing.urdf"], "existing URDF file"),
        (["--robot", "panda", "--task", "twist"], "subset of x, y, z"),
        (["--robot", "panda", "--limits", "soft"], "enforce, avoid, off"),
        (["--robot", "panda", "--limits", "avoid", "--nullspace", "centring"], "avoid"),
        (["--robot", "panda", "--q0", "0,0,0,0,0,0,0"], "URDF limits"),
        (["--robot", "planar2", "--frame", "tip"], "only with URDF robots"),
    ],
)
def test_cli_errors_are_one_line(tmp_path, capfd, extra, needle):
    bad = tmp_path / "broken.urdf"
    bad.write_text(
        planar_urdf([1.0]).replace('<limit lower="-10" upper="10" effort="1" velocity="100"/>', "")
    )
    extra = [
        str(bad) if v == "BROKEN" else str(tmp_path / v) if v == "missing.urdf" else v
        for v in extra
    ]
    code = main(["run", *extra, "--duration", "0.1", "--out", str(tmp_path / "o")])
    err = capfd.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1, err
    assert err.startswith("afstik: error:") and needle in err


def test_urdf_robot_accepts_any_pinocchio_model():
    model = pin.buildSampleModelManipulator()
    robot = URDFRobot(model, model.frames[-1].name)
    assert robot.n_joints == model.nv


def test_paths_outside_the_reach_sphere_are_refused(panda):
    from afstik.errors import UnreachablePathError

    far = make_path3d("circle", [1.5, 0.0, 0.5])
    with pytest.raises(UnreachablePathError, match="panda_hand_tcp frame must stay within"):
        simulate(make_controller("cik", panda), far, panda.q_ref, duration=0.1)


def test_orientation_error_rate_approximation():
    """e_dot_R = w_d - w: exact along e_R, first-order accurate across it (see urdf.py)."""
    ur5 = load_robot("ur5", task="pose")
    q, qd = _random_state(ur5, 7, spread=0.2)
    r_d = ur5.fk(q)[3:] + np.array([0.02, -0.03, 0.01])  # constant target: w_d = 0
    x_d = np.concatenate([ur5.fk(q)[:3], r_d])
    h = 1e-6

    def e_r(s):
        return ur5.task_error(x_d, ur5.fk(q + s * qd))[3:]

    de = (e_r(h) - e_r(-h)) / (2 * h)  # exact rate of the log-map error
    approx = -(ur5.jacobian(q) @ qd)[3:]  # w_d - w
    e = e_r(0.0)
    assert abs(e @ de - e @ approx) < 1e-7 * np.linalg.norm(approx)
    assert np.linalg.norm(de - approx) < 0.05 * np.linalg.norm(approx)


def test_avoid_needs_the_avoidance_task(panda):
    traj = make_path3d("circle", panda.fk(panda.q_ref))
    with pytest.raises(InputError, match="JointLimitAvoidance"):
        simulate(
            make_controller("cik", panda),
            traj,
            panda.q_ref,
            duration=0.1,
            limits=JointLimits.from_robot(panda, "avoid"),
        )


def test_axes_no_joint_can_move_are_refused(tmp_path):
    path = tmp_path / "planar.urdf"
    path.write_text(planar_urdf([0.5, 0.5]))
    with pytest.raises(InputError, match=r"no joint moves z of frame tip \(try --task x,y\)"):
        load_robot(str(path), frame="tip", task="position")
    with pytest.raises(InputError, match="no joint moves z, rx, ry"):
        load_robot(str(path), frame="tip", task="pose")
    assert load_robot(str(path), frame="tip", task="x,y,rz").n_axes == 3


def test_unknown_tool_on_the_plant():
    from afstik.kinematics.urdf import with_tool_offset

    panda = load_robot("panda", task="pose")
    plant = with_tool_offset(panda, [0.0, 0.0, 0.03])
    q = panda.q_ref
    x_m, x_p = panda.fk(q), plant.fk(q)
    np.testing.assert_allclose(np.linalg.norm(x_p[:3] - x_m[:3]), 0.03, atol=1e-12)
    np.testing.assert_allclose(x_p[3:], x_m[3:], atol=1e-12)  # same orientation coordinates
    path = path_for_robot(plant, q, "figure-eight")
    res = simulate(make_controller("rrbsi-afstik", panda), path, q, duration=4.0, plant=plant)
    np.testing.assert_allclose(res.x[-1], plant.fk(res.q[-1]), atol=1e-12)  # measured on the plant
    assert np.linalg.norm(res.e[res.t >= 2.0][:, :3], axis=1).max() < 1e-3


@pytest.mark.parametrize("backend", ["python", "fast"])
def test_a_robot_with_one_joint(tmp_path, backend):
    # eigenpy hands a 6 x 1 Jacobian over as shape (6,): it must stay a column
    from afstik.paths.planar import Circle
    from afstik.paths.spatial import SelectAxes

    (tmp_path / "one.urdf").write_text(planar_urdf([0.5]))
    robot = load_robot(str(tmp_path / "one.urdf"), frame="tip", task="y")
    q, qd = np.array([0.3]), np.array([0.7])
    x, J, Jd = robot.evaluate(q, qd)
    assert J.shape == Jd.shape == (1, 1)
    np.testing.assert_allclose(J, numerical_jacobian(robot.fk, q), atol=1e-8)
    np.testing.assert_allclose(Jd, numerical_jacobian_dot(robot.jacobian, q, qd), atol=1e-6)
    traj = SelectAxes(Circle(cx=0.0, cy=0.0, radius=0.1, omega=1.0), columns=(1,))
    res = simulate(make_controller("rrbsi-afstik", robot), traj, np.array([0.05]),
                   duration=3.0, backend=backend)  # fmt: skip
    assert res.status == "ok" and res.meta["backend"] == backend
    # the paper's Kd = Kp = 450 leaves a slow pole near -1 1/s: e shrinks ~e^-t
    assert abs(res.e[-1, 0]) < 0.1 * abs(res.e[0, 0])
    ref = simulate(make_controller("rrbsi-afstik", robot), traj, np.array([0.05]),
                   duration=3.0, backend="python")  # fmt: skip
    np.testing.assert_allclose(res.e, ref.e, atol=1e-9)
