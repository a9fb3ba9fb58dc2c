"""Bags the ROS 2 tests write with rosbags: poses, transforms, paths and joint states."""

from pathlib import Path

import numpy as np

from afstik.ros2 import messages as m

#: A stamp base far from 0 (s since the epoch): a recorded bag starts there, not at 0.
T0 = 1_700_000_000.0


def write_bag(path, topic: str, msgtype: str, messages: list, storage: str = "mcap") -> Path:
    """A rosbag2 folder with ``messages`` (list of (ns, msg)) on ``topic``."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    ts = m.typestore()
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(path, version=9, storage_plugin=plugin) as w:
        c = w.add_connection(topic, msgtype, typestore=ts)
        for ns, msg in messages:
            w.write(c, ns, ts.serialize_cdr(msg, msgtype))
    return Path(path)


def pose_messages(kind: str, times, positions, quats, frame: str = "panda_link0"):
    """``(ns, msg)`` of PoseStamped or TransformStamped at ``T0 + times`` (quats w, x, y, z)."""
    ts = m.typestore()
    out = []
    for t, p, q in zip(times, positions, quats, strict=True):
        ns = m.stamp_ns(T0) + m.stamp_ns(t)
        if kind == "pose":
            out.append((ns, m.pose_stamped(ts, ns, frame, p, q)))
        else:
            out.append((ns, m.transform_stamped(ts, ns, frame, "target", p, q)))
    return out


def path_message(times, positions, quats, frame: str = "panda_link0"):
    """One ``nav_msgs/msg/Path`` holding the poses."""
    ts = m.typestore()
    poses = [x for _, x in pose_messages("pose", times, positions, quats, frame)]
    Header, Time = ts.types["std_msgs/msg/Header"], ts.types["builtin_interfaces/msg/Time"]
    msg = ts.types[m.PATH](
        header=Header(stamp=Time(sec=int(T0), nanosec=0), frame_id=frame), poses=poses
    )
    return [(m.stamp_ns(T0), msg)]


def joint_messages(times, names, q):
    ts = m.typestore()
    out = []
    for t, qk in zip(times, q, strict=True):
        ns = m.stamp_ns(T0) + m.stamp_ns(t)
        out.append((ns, m.joint_state(ts, ns, names, qk, np.zeros(len(qk)))))
    return out


def panda_poses(robot, times):
    """Poses near the Panda's task frame at q_ref: positions (K, 3) m, quaternions (K, 4)."""
    from afstik.ros2.messages import quaternion_from_matrix

    p0, R0 = robot.placement(robot.q_ref)
    times = np.asarray(times)
    s = times / times[-1]
    P = p0 + 0.03 * np.c_[np.sin(np.pi * s), 1 - np.cos(np.pi * s), 0.5 * s]
    quats = []
    for a in 0.2 * s:
        c, si = np.cos(a), np.sin(a)
        Rz = np.array([[c, -si, 0.0], [si, c, 0.0], [0.0, 0.0, 1.0]])
        q = quaternion_from_matrix(Rz @ R0)
        quats.append(-q if quats and q @ quats[-1] < 0 else q)  # one smooth sequence
    return P, np.array(quats)
