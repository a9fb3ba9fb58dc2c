"""Desired paths read from recorded topics: the waypoint-file spline, position and orientation."""

import numpy as np
import pytest
from bags import (  # noqa: I001 - the test folder's helper module
    joint_messages,
    panda_poses,
    path_message,
    pose_messages,
    write_bag,
)

import afstik
from afstik.errors import InputError
from afstik.paths.orientation import quaternion_rotations
from afstik.paths.spatial import POSE_HEADER, path_for_robot
from afstik.ros2 import JointReplay, bag_path, read_topic
from afstik.ros2 import messages as m

TIMES = np.array([0.0, 0.05, 0.1, 0.15, 0.2])


@pytest.fixture(scope="module")
def panda_pose():
    from afstik.kinematics import load_robot

    return load_robot("panda", task="pose")


@pytest.fixture(scope="module")
def pose_bag(tmp_path_factory, panda_pose):
    P, Q = panda_poses(panda_pose, TIMES)
    out = tmp_path_factory.mktemp("pose") / "bag"
    return write_bag(out, "/target_pose", m.POSE_STAMPED, pose_messages("pose", TIMES, P, Q)), P, Q


def test_read_topic_rebases_stamps_and_keeps_poses(pose_bag):
    bag, P, Q = pose_bag
    rec = read_topic(bag, "/target_pose")
    assert rec.msgtype == m.POSE_STAMPED and rec.frame == "panda_link0"
    np.testing.assert_allclose(rec.times, TIMES, atol=1e-9, rtol=0)
    assert rec.start_ns == m.stamp_ns(1_700_000_000.0)
    np.testing.assert_array_equal(rec.positions, P)
    np.testing.assert_array_equal(rec.quaternions, Q)


def test_pose_topic_is_the_waypoint_csv_spline(pose_bag, panda_pose, tmp_path):
    """The bag's path equals the one of the same poses in a waypoint CSV file."""
    bag, P, Q = pose_bag
    rec = read_topic(bag, "/target_pose")
    csv = tmp_path / "w.csv"
    rows = np.c_[rec.times, P, Q]
    csv.write_text(
        ",".join(POSE_HEADER) + "\n" + "\n".join(",".join(repr(float(v)) for v in r) for r in rows)
    )
    ref = path_for_robot(panda_pose, panda_pose.q_ref, "waypoints", waypoints=str(csv))
    got = bag_path(panda_pose, bag, "/target_pose")
    t = np.linspace(-0.05, 0.25, 61)
    for a, b in zip(got.evaluate(t), ref.evaluate(t), strict=True):
        np.testing.assert_array_equal(a, b)


def test_pose_bag_drives_a_panda_run_through_its_poses(pose_bag, panda_pose):
    bag, P, Q = pose_bag
    path = bag_path(panda_pose, bag, "/target_pose")
    ctrl = afstik.make_controller("rrbsi-afstik", panda_pose)
    res = afstik.simulate(ctrl, path, panda_pose.q_ref, duration=0.2, dt=0.001, backend="python")
    k = np.rint(TIMES / 0.001).astype(int)
    np.testing.assert_allclose(res.x_d[k, :3], P, atol=1e-12, rtol=0)
    R = np.array([panda_pose.rotation(r) for r in res.x_d[k, 3:]])
    np.testing.assert_allclose(R, quaternion_rotations(Q), atol=1e-12, rtol=0)


@pytest.mark.parametrize("kind", ["transform", "path"])
def test_transform_and_path_topics_give_the_same_path(kind, pose_bag, panda_pose, tmp_path):
    bag, P, Q = pose_bag
    if kind == "transform":
        msgs, ty = pose_messages("transform", TIMES, P, Q), m.TRANSFORM_STAMPED
    else:
        msgs, ty = path_message(TIMES, P, Q), m.PATH
    other = write_bag(tmp_path / "bag", "/goal", ty, msgs)
    t = np.linspace(0.0, 0.2, 21)
    a = bag_path(panda_pose, other, "/goal").evaluate(t)
    b = bag_path(panda_pose, bag, "/target_pose").evaluate(t)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)


def test_sign_flipped_quaternions_are_made_continuous(panda_pose, tmp_path):
    P, Q = panda_poses(panda_pose, TIMES)
    flipped = Q.copy()
    flipped[2] *= -1
    bag = write_bag(
        tmp_path / "bag", "/p", m.POSE_STAMPED, pose_messages("pose", TIMES, P, flipped)
    )
    np.testing.assert_array_equal(read_topic(bag, "/p").quaternions, Q)


def test_position_task_takes_positions_only(pose_bag):
    from afstik.kinematics import load_robot

    bag, P, _ = pose_bag
    path = bag_path(load_robot("panda"), bag, "/target_pose")
    assert path.dim == 3
    np.testing.assert_allclose(path.evaluate(TIMES)[0], P, atol=1e-15, rtol=0)


def test_joint_states_replay_through_forward_kinematics(panda_pose, tmp_path):
    q = panda_pose.q_ref + 0.1 * np.sin(np.outer(TIMES / 0.2, np.arange(1, 8)))
    names = list(panda_pose.joint_names)[::-1]  # another order: matched by name
    bag = write_bag(
        tmp_path / "bag", "/joint_states", m.JOINT_STATE, joint_messages(TIMES, names, q[:, ::-1])
    )
    path = bag_path(panda_pose, bag, "/joint_states")
    assert isinstance(path, JointReplay) and path.dim == 6
    x, v, a = path.evaluate(TIMES)
    np.testing.assert_allclose(x, [panda_pose.fk(qk) for qk in q], atol=1e-12, rtol=0)
    np.testing.assert_allclose(v[[0, -1]], 0.0, atol=1e-12)  # clamped: at rest at both ends
    # velocity and acceleration are the time derivatives of x (central differences)
    h, tm = 1e-5, np.array([0.07, 0.13])
    x_p, x_m = path.evaluate(tm + h)[0], path.evaluate(tm - h)[0]
    vm = path.evaluate(tm)[1]
    np.testing.assert_allclose(vm[:, :3], (x_p - x_m)[:, :3] / (2 * h), atol=1e-6)
    v_p, v_m = path.evaluate(tm + h)[1], path.evaluate(tm - h)[1]
    np.testing.assert_allclose(path.evaluate(tm)[2], (v_p - v_m) / (2 * h), atol=1e-4)


def test_planar_arm_replays_joint_states(tmp_path):
    arm = afstik.planar2()
    q = np.c_[np.linspace(0.1, 0.5, 5), np.linspace(2.7, 2.9, 5)]
    bag = write_bag(
        tmp_path / "bag", "/js", m.JOINT_STATE, joint_messages(TIMES, ["joint1", "joint2"], q)
    )
    x = bag_path(arm, bag, "/js").evaluate(TIMES)[0]
    np.testing.assert_allclose(x, [arm.fk(qk) for qk in q], atol=1e-12, rtol=0)
    with pytest.raises(InputError, match="JointState topic for a planar arm"):
        other = write_bag(
            tmp_path / "b2",
            "/p",
            m.POSE_STAMPED,
            pose_messages("pose", TIMES, np.zeros((5, 3)), np.tile([1.0, 0, 0, 0], (5, 1))),
        )
        bag_path(arm, other, "/p")
