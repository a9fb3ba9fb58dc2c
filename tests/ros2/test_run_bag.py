"""``afstik run --trajectory bag --bag FILE --topic T`` and ``afstik run --bag OUT``."""

import numpy as np
import pytest
from bags import panda_poses, pose_messages, write_bag
from rosbags.highlevel import AnyReader

from afstik.cli import main
from afstik.paths.orientation import quaternion_rotations
from afstik.report.folder import read_run
from afstik.ros2 import TOPICS
from afstik.ros2 import messages as m

TIMES = np.array([0.0, 0.05, 0.1, 0.15, 0.2])
PANDA = ["run", "--robot", "panda", "--task", "pose", "--backend", "python", "--dt", "0.001"]


@pytest.fixture(scope="module")
def poses():
    from afstik.kinematics import load_robot

    robot = load_robot("panda", task="pose")
    return robot, *panda_poses(robot, TIMES)


def test_pose_bag_drives_a_panda_run(poses, tmp_path, capsys):
    robot, P, Q = poses
    bag = write_bag(
        tmp_path / "bag", "/target_pose", m.POSE_STAMPED, pose_messages("pose", TIMES, P, Q)
    )
    out = tmp_path / "run"
    argv = PANDA + ["--trajectory", "bag", "--bag", str(bag), "--topic", "/target_pose"]
    assert main(argv + ["--out", str(out)]) == 0, capsys.readouterr().err
    run = read_run(out)
    assert run.t[-1] == pytest.approx(0.2)  # the default duration: the last stamp
    k = np.rint(TIMES / 0.001).astype(int)
    # timeseries.csv keeps 10 significant digits
    np.testing.assert_allclose(run.block(["xd_x", "xd_y", "xd_z"])[k], P, atol=1e-9, rtol=0)
    r = run.block(["xd_rx", "xd_ry", "xd_rz"])[k]
    R = np.array([robot.rotation(v) for v in r])
    np.testing.assert_allclose(R, quaternion_rotations(Q), atol=1e-9, rtol=0)


def test_run_writes_its_bag(tmp_path, capsys):
    out, bag = tmp_path / "run", tmp_path / "bag"
    argv = ["run", "--robot", "planar2", "--duration", "0.2", "--backend", "python"]
    assert main(argv + ["--out", str(out), "--bag", str(bag)]) == 0
    assert f"bag in {bag}" in capsys.readouterr().out
    with AnyReader([bag]) as r:
        assert {c.topic: c.msgtype for c in r.connections} == TOPICS
        assert r.message_count == 7 * len(read_run(out).t)


def _one_line_exit_2(argv, capsys, *words):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("afstik: error: ") and err.count("\n") == 1, err
    for w in words:
        assert w in err, err


def test_bad_bags_one_line_exit_2(poses, tmp_path, capsys):
    _, P, Q = poses
    good = pose_messages("pose", TIMES, P, Q)
    String = m.typestore().types["std_msgs/msg/String"]
    nan = P.copy()
    nan[1, 0] = np.nan
    cases = {
        "missing": (write_bag(tmp_path / "a", "/other", m.POSE_STAMPED, good), "/other"),
        "type": (
            write_bag(tmp_path / "b", "/t", "std_msgs/msg/String", [(1, String(data="x"))]),
            "type",
        ),
        "unsorted": (
            write_bag(
                tmp_path / "c",
                "/t",
                m.POSE_STAMPED,
                [
                    (i, x)
                    for i, (_, x) in enumerate(pose_messages("pose", TIMES[[0, 2, 1, 3, 4]], P, Q))
                ],
            ),
            "strictly increase",
        ),
        "repeated": (
            write_bag(
                tmp_path / "d",
                "/t",
                m.POSE_STAMPED,
                [
                    (i, x)
                    for i, (_, x) in enumerate(pose_messages("pose", TIMES[[0, 1, 1, 3, 4]], P, Q))
                ],
            ),
            "strictly increase",
        ),
        "nan": (
            write_bag(tmp_path / "e", "/t", m.POSE_STAMPED, pose_messages("pose", TIMES, nan, Q)),
            "finite",
        ),
    }
    for name, (bag, word) in cases.items():
        argv = PANDA + ["--trajectory", "bag", "--bag", str(bag), "--topic", "/t"]
        _one_line_exit_2(argv + ["--out", str(tmp_path / f"run_{name}")], capsys, word)
        assert not (tmp_path / f"run_{name}").exists()
    argv = PANDA + [
        "--trajectory",
        "bag",
        "--bag",
        str(tmp_path / "a"),
        "--out",
        str(tmp_path / "r"),
    ]
    _one_line_exit_2(argv, capsys, "--topic")
    (tmp_path / "taken").mkdir()
    argv = [
        "run",
        "--robot",
        "planar2",
        "--bag",
        str(tmp_path / "taken"),
        "--out",
        str(tmp_path / "r"),
    ]
    _one_line_exit_2(argv, capsys, "--bag", "does not exist yet")
