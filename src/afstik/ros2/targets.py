"""Desired paths read from a recorded topic of a rosbag2 bag.

A topic of one of `TARGET_TYPES` becomes the run's desired path:

* ``geometry_msgs/msg/PoseStamped``, ``geometry_msgs/msg/TransformStamped``:
  one waypoint per message, at its header stamp;
* ``nav_msgs/msg/Path``: the poses of the topic's last message, each at its
  own header stamp;
* ``sensor_msgs/msg/JointState``: joint positions (matched to the robot's
  joints by name) at each stamp.

Times are the stamps less the first one (the run's t = 0 is the first
message), in s. Pose waypoints go through exactly the C2 interpolation of a
waypoint CSV file: positions through
[`afstik.paths.spatial.Waypoints`][afstik.paths.spatial.Waypoints] (clamped cubic spline),
orientations through [`SplineOrientation`][afstik.paths.orientation.SplineOrientation] for tasks
with rotation axes, so the path passes through every recorded pose at its stamp and starts
and ends at rest. Quaternions are taken in the order recorded, each flipped to
the side of its predecessor (``q`` and ``-q`` are one rotation, and bags
mix them). Joint targets go through the same clamped cubic spline in joint
space and then the robot's forward kinematics ([`JointReplay`][afstik.ros2.targets.JointReplay]).
Poses are read in the robot's base frame; ``frame_id`` is kept in
`RecordedTopic.frame` but not transformed.

Refused with one line ([`afstik.errors.InputError`][afstik.errors.InputError]): a path that is no
bag, a topic the bag does not have or of another type, fewer than two
messages, stamps that do not strictly increase, and non-finite values.

Example
-------
>>> from afstik.kinematics import load_robot                  # doctest: +SKIP
>>> path = bag_path(load_robot("panda"), "target_bag", "/target_pose")  # doctest: +SKIP
>>> x_d, v_d, a_d = path.evaluate([0.0, 1.0])                  # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from afstik.errors import InputError
from afstik.paths.orientation import PosePath, SplineOrientation
from afstik.paths.planar import Trajectory
from afstik.paths.spatial import SelectAxes, Waypoints
from afstik.ros2 import messages as msg

__all__ = ["TARGET_TYPES", "RecordedTopic", "read_topic", "bag_path", "JointReplay"]

#: Message types a target topic may have.
TARGET_TYPES = (msg.POSE_STAMPED, msg.TRANSFORM_STAMPED, msg.PATH, msg.JOINT_STATE)


class RecordedTopic(NamedTuple):
    """One target topic as arrays.

    ``times`` (K,) s from the first stamp; ``start_ns`` that stamp (ns);
    poses: ``positions`` (K, 3) m and ``quaternions`` (K, 4) ``(w, x, y, z)``;
    joint states: ``joint_names`` and ``joints`` (K, n) rad or m (the other
    fields None).
    """

    topic: str
    msgtype: str
    frame: str
    times: np.ndarray
    start_ns: int
    positions: np.ndarray | None = None
    quaternions: np.ndarray | None = None
    joint_names: tuple[str, ...] = ()
    joints: np.ndarray | None = None


def _ns(stamp) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _pose_row(p, o) -> list[float]:
    return [p.x, p.y, p.z, o.w, o.x, o.y, o.z]


def _messages(bag, topic: str):
    """``(msgtype, [message, ...])`` of ``topic`` in the bag ``bag``, in log-time order."""
    msg.require_rosbags()
    from rosbags.highlevel import AnyReader

    path = Path(bag)
    try:
        reader = AnyReader([path], default_typestore=msg.typestore())
        reader.open()
    except Exception as exc:  # rosbags raises several kinds for "not a bag"
        allowed = f"a rosbag2 folder or .mcap/.db3 file ({_first_line(exc)})"
        raise InputError("--bag", str(bag), allowed) from None
    try:
        conns = [c for c in reader.connections if c.topic == topic]
        if not conns:
            have = ", ".join(sorted({f"{c.topic} ({c.msgtype})" for c in reader.connections}))
            raise InputError("--topic", topic, f"a topic of the bag: {have or 'it has none'}")
        kind = conns[0].msgtype
        if kind not in TARGET_TYPES:
            raise InputError(
                "--topic", f"{topic} ({kind})", "a topic of type " + ", ".join(TARGET_TYPES)
            )
        try:
            found = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(conns)]
        except Exception as exc:  # a damaged record or message: rosbags raises several kinds
            allowed = f"a bag whose {topic} messages can be read ({_first_line(exc)})"
            raise InputError("--bag", str(bag), allowed) from None
        return kind, found
    finally:
        reader.close()


def _first_line(exc: Exception) -> str:
    """The first line of ``exc``'s message, at most 160 characters: rosbags' messages can
    span lines (a YAML parser's, a message definition's), an afstik error is one line."""
    why = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
    return why if len(why) <= 160 else why[:157] + "..."


def _check_stamps(topic: str, ns: np.ndarray) -> None:
    if ns.size < 2:
        raise InputError(f"{topic} messages", int(ns.size), "at least 2 stamped poses or states")
    bad = np.diff(ns) <= 0
    if np.any(bad):
        k = int(np.argmax(bad)) + 1
        raise InputError(
            f"{topic} stamp (message {k + 1})",
            f"{ns[k] * 1e-9:.9f} s",
            f"a stamp later than the previous message's ({ns[k - 1] * 1e-9:.9f} s): "
            "stamps must strictly increase",
        )


def _check_finite(topic: str, data: np.ndarray, what: str) -> None:
    bad = ~np.all(np.isfinite(data), axis=1)
    if np.any(bad):
        k = int(np.argmax(bad))
        raise InputError(f"{topic} message {k + 1}", data[k].tolist(), f"finite {what}")


def read_topic(bag, topic: str) -> RecordedTopic:
    """Read the target topic ``topic`` of the rosbag2 folder or file ``bag``."""
    kind, msgs = _messages(bag, topic)
    frame = ""
    if kind == msg.JOINT_STATE:
        names = tuple(msgs[0].name) if msgs else ()
        for k, m in enumerate(msgs):
            if tuple(m.name) != names or len(m.position) != len(names):
                raise InputError(
                    f"{topic} message {k + 1}",
                    list(m.name),
                    f"the joints of the first message with one position each ({', '.join(names)})",
                )
        ns = np.array([_ns(m.header.stamp) for m in msgs], dtype=np.int64)
        _check_stamps(topic, ns)
        joints = np.array([np.asarray(m.position, dtype=float) for m in msgs])
        _check_finite(topic, joints, "joint positions")
        return RecordedTopic(
            topic, kind, frame, (ns - ns[0]) * 1e-9, int(ns[0]), joint_names=names, joints=joints
        )
    if kind == msg.PATH:
        if not msgs:
            raise InputError(f"{topic} messages", 0, "at least one nav_msgs/msg/Path")
        stamped = list(msgs[-1].poses)
        rows = [_pose_row(p.pose.position, p.pose.orientation) for p in stamped]
        ns_list = [_ns(p.header.stamp) for p in stamped]
        frame = msgs[-1].header.frame_id
    elif kind == msg.POSE_STAMPED:
        rows = [_pose_row(m.pose.position, m.pose.orientation) for m in msgs]
        ns_list = [_ns(m.header.stamp) for m in msgs]
    else:
        rows = [_pose_row(m.transform.translation, m.transform.rotation) for m in msgs]
        ns_list = [_ns(m.header.stamp) for m in msgs]
    if msgs and kind != msg.PATH:
        frame = msgs[0].header.frame_id
    ns = np.array(ns_list, dtype=np.int64)
    _check_stamps(topic, ns)
    data = np.array(rows, dtype=float).reshape(-1, 7)
    _check_finite(topic, data, "positions (m) and orientations")
    quats = data[:, 3:].copy()
    for k in range(1, quats.shape[0]):
        if quats[k] @ quats[k - 1] < 0:
            quats[k] = -quats[k]
    return RecordedTopic(topic, kind, frame, (ns - ns[0]) * 1e-9, int(ns[0]), data[:, :3], quats)


class JointReplay(Trajectory):
    """Recorded joint positions replayed through a robot's forward kinematics.

    ``q(t)`` is the clamped cubic spline (scipy, as
    [`afstik.paths.spatial.Waypoints`][afstik.paths.spatial.Waypoints]) through ``(times_i,
    joints_i)``; ``x_d = fk(q)``, ``xd_d = J(q) qd`` and ``xdd_d = J(q) qdd + Jdot(q, qd)
    qd``, with the robot's task axes (for rotation rows: angular velocity and
    acceleration, world axes). Outside ``[t_0, t_K]`` it rests at the ends.

    Parameters
    ----------
    robot : afstik.kinematics.base.Kinematics
    times : (K,) s, strictly increasing
    joints : (K, n) rad or m
    """

    name = "bag"

    def __init__(self, robot, times, joints):
        from scipy.interpolate import CubicSpline

        self.robot, self.times = robot, np.asarray(times, dtype=float)
        self.dim = len(robot.axes)
        self._spline = CubicSpline(
            self.times, np.asarray(joints, dtype=float), axis=0, bc_type="clamped"
        )
        self._d1, self._d2 = self._spline.derivative(1), self._spline.derivative(2)

    @property
    def period(self) -> float:
        return float(self.times[-1])

    def joints(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(q, qd, qdd)`` of the joint spline at ``t`` (s), each (N, n)."""
        t = np.asarray(t, dtype=float).reshape(-1)
        tc = np.clip(t, self.times[0], self.times[-1])
        inside = ((t >= self.times[0]) & (t <= self.times[-1]))[:, None]
        return self._spline(tc), self._d1(tc) * inside, self._d2(tc) * inside

    def evaluate(self, t):
        q, qd, qdd = self.joints(t)
        x, v, a = (np.zeros((q.shape[0], self.dim)) for _ in range(3))
        for k in range(q.shape[0]):
            x[k], J, Jdot = self.robot.evaluate(q[k], qd[k])
            v[k] = J @ qd[k]
            a[k] = J @ qdd[k] + Jdot @ qd[k]
        return x, v, a


def _joint_order(robot, rec: RecordedTopic) -> np.ndarray:
    names = tuple(getattr(robot, "joint_names", ())) or tuple(
        f"joint{i + 1}" for i in range(robot.n_joints)
    )
    missing = [n for n in names if n not in rec.joint_names]
    if missing:
        raise InputError(
            f"{rec.topic} joint names",
            ",".join(rec.joint_names),
            "names covering the robot's joints " + ", ".join(names),
        )
    joints = np.asarray(rec.joints, dtype=float)
    return joints[:, [rec.joint_names.index(n) for n in names]]


def bag_path(robot, bag, topic: str) -> Trajectory:
    """The desired path for ``robot`` (a URDF robot; a JointState topic also a planar arm).

    Pose topics give the task frame's position (m) and, for tasks with all of
    rx, ry, rz or a subset of them, orientation (see the module docstring);
    ``bag`` is a rosbag2 folder or its ``.mcap``/``.db3`` file.
    """
    rec = read_topic(bag, topic)
    if rec.joints is not None:
        return JointReplay(robot, rec.times, _joint_order(robot, rec))
    if not hasattr(robot, "R_ref"):
        raise InputError(
            "--topic", f"{topic} ({rec.msgtype})", "a JointState topic for a planar arm"
        )
    path = Waypoints(rec.times, rec.positions)
    path.name, path.quaternions = "bag", rec.quaternions  # results say where the path came from
    if tuple(robot.axes) == ("x", "y", "z"):
        return path
    prof = SplineOrientation(rec.times, rec.quaternions)
    full = PosePath(path, prof, robot.R_ref)
    if tuple(robot.axes) == ("x", "y", "z", "rx", "ry", "rz"):
        return full
    return SelectAxes(full, robot.rows)
