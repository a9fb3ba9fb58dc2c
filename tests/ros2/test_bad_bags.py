"""Bags that cannot be a target path are refused with one line naming what is wrong."""

import numpy as np
import pytest
from bags import pose_messages, write_bag  # noqa: I001 - the test folder's helper module

from afstik.errors import InputError
from afstik.ros2 import messages as m
from afstik.ros2 import read_topic

TIMES = np.array([0.0, 0.1, 0.2, 0.3])
P = np.c_[0.3 + 0.01 * TIMES, np.zeros(4), 0.5 * np.ones(4)]
Q = np.tile([1.0, 0.0, 0.0, 0.0], (4, 1))


def _bag(tmp_path, times=TIMES, positions=P, quats=Q):
    return write_bag(
        tmp_path / "bag",
        "/target_pose",
        m.POSE_STAMPED,
        pose_messages("pose", times, positions, quats),
    )


def _refused(bag, topic, *words):
    with pytest.raises(InputError) as exc:
        read_topic(bag, topic)
    text = str(exc.value)
    assert "\n" not in text
    for w in words:
        assert w in text, text
    return text


def test_missing_topic_lists_the_bags_topics(tmp_path):
    _refused(
        _bag(tmp_path), "/goal", "--topic", "/goal", "/target_pose (geometry_msgs/msg/PoseStamped)"
    )


def test_wrong_type(tmp_path):
    ts = m.typestore()
    String = ts.types["std_msgs/msg/String"]
    bag = write_bag(tmp_path / "bag", "/chatter", "std_msgs/msg/String", [(1, String(data="hi"))])
    _refused(bag, "/chatter", "std_msgs/msg/String", "PoseStamped", "JointState")


@pytest.mark.parametrize(
    ("times", "k"),
    [([0.0, 0.2, 0.1, 0.3], 3), ([0.0, 0.1, 0.1, 0.3], 3)],
    ids=["unsorted", "repeated"],
)
def test_stamps_must_strictly_increase(tmp_path, times, k):
    # written in log-time order 0, 1, 2, 3 (ns) whatever the header stamps say
    msgs = [(i, msg) for i, (_, msg) in enumerate(pose_messages("pose", times, P, Q))]
    bag = write_bag(tmp_path / "bag", "/target_pose", m.POSE_STAMPED, msgs)
    _refused(bag, "/target_pose", f"stamp (message {k})", "strictly increase")


def test_nan_position(tmp_path):
    bad = P.copy()
    bad[2, 1] = np.nan
    _refused(_bag(tmp_path, positions=bad), "/target_pose", "message 3", "finite")


def test_one_message_is_not_a_path(tmp_path):
    _refused(_bag(tmp_path, TIMES[:1], P[:1], Q[:1]), "/target_pose", "at least 2")


def test_not_a_bag(tmp_path):
    (tmp_path / "x.txt").write_text("no bag")
    _refused(tmp_path / "x.txt", "/t", "--bag", "rosbag2")
    _refused(tmp_path / "missing", "/t", "--bag")


def test_a_damaged_record_is_one_line(tmp_path):
    """Bytes overwritten inside the messages: rosbags' reader error becomes one line."""
    times = np.linspace(0.0, 2.0, 200)
    pos = np.c_[0.3 + 0.01 * times, np.zeros(200), 0.5 * np.ones(200)]
    bag = _bag(tmp_path, times, pos, np.tile([1.0, 0.0, 0.0, 0.0], (200, 1)))
    (mcap,) = bag.glob("*.mcap") if bag.is_dir() else (bag,)
    data = bytearray(mcap.read_bytes())
    at = len(data) // 3
    data[at : at + 64] = b"\xff" * 64
    mcap.write_bytes(bytes(data))
    _refused(bag, "/target_pose", "--bag")
