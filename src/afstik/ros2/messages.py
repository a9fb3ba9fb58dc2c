"""ROS 2 message types and their construction from afstik's arrays.

Every message is built with the ROS 2 Jazzy message definitions that
``rosbags`` carries ([`typestore`][afstik.ros2.messages.typestore]), so no ROS installation is
needed. Units are ROS's (REP 103): m, rad, rad/s, N m, s; time stamps are integer
nanoseconds ([`stamp_ns`][afstik.ros2.messages.stamp_ns]). Quaternions are ROS's ``(x, y, z, w)`` in
messages and afstik's scalar-first ``(w, x, y, z)`` in arrays
([`quaternion_from_matrix`][afstik.ros2.messages.quaternion_from_matrix]).

Example
-------
>>> import numpy as np
>>> quaternion_from_matrix(np.eye(3)).tolist()
[1.0, 0.0, 0.0, 0.0]
>>> stamp_ns(1.25)
1250000000
"""

from __future__ import annotations

from typing import Any

import numpy as np

from afstik.errors import AfstikError

__all__ = [
    "JOINT_STATE",
    "POSE_STAMPED",
    "TRANSFORM_STAMPED",
    "TF_MESSAGE",
    "PATH",
    "FLOAT64_MULTI_ARRAY",
    "require_rosbags",
    "typestore",
    "stamp_ns",
    "quaternion_from_matrix",
    "joint_state",
    "pose_stamped",
    "transform_stamped",
    "tf_message",
    "float_array",
]

JOINT_STATE = "sensor_msgs/msg/JointState"
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
TRANSFORM_STAMPED = "geometry_msgs/msg/TransformStamped"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
PATH = "nav_msgs/msg/Path"
FLOAT64_MULTI_ARRAY = "std_msgs/msg/Float64MultiArray"


def require_rosbags() -> None:
    """Raise a one-line [`AfstikError`][afstik.errors.AfstikError] when ``rosbags`` is not
    installed."""
    try:
        import rosbags  # noqa: F401
    except ImportError:  # pragma: no cover - depends on the environment
        raise AfstikError("ROS 2 bags need rosbags: pip install 'afstik[ros2]'") from None


def typestore() -> Any:
    """The ROS 2 Jazzy message definitions of ``rosbags`` (a ``rosbags`` Typestore)."""
    require_rosbags()
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


def stamp_ns(t: float) -> int:
    """Time ``t`` (s) as integer nanoseconds, rounded to the nearest (ROS time's resolution)."""
    return int(round(float(t) * 1e9))


def quaternion_from_matrix(R) -> np.ndarray:
    """Unit quaternion ``(w, x, y, z)`` (scalar first, ``w >= 0``) of a rotation matrix ``R``.

    Shepperd's method: the largest of ``1 + trace``, ``1 + 2 R_ii - trace``
    picks the well-conditioned formula.

    >>> R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # 90 deg about z
    >>> quaternion_from_matrix(R).round(12).tolist()
    [0.707106781187, 0.0, 0.0, 0.707106781187]
    """
    R = np.asarray(R, dtype=float)
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    cands = [tr, R[0, 0], R[1, 1], R[2, 2]]
    i = int(np.argmax(cands))
    if i == 0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q = [s / 4, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    elif i == 1:
        s = 2.0 * np.sqrt(1.0 + 2 * R[0, 0] - tr)
        q = [(R[2, 1] - R[1, 2]) / s, s / 4, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s]
    elif i == 2:
        s = 2.0 * np.sqrt(1.0 + 2 * R[1, 1] - tr)
        q = [(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, s / 4, (R[1, 2] + R[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + 2 * R[2, 2] - tr)
        q = [(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, s / 4]
    out = np.array(q)
    out /= np.linalg.norm(out)
    return -out if out[0] < 0 else out


def _header(ts, ns: int, frame: str):
    Time = ts.types["builtin_interfaces/msg/Time"]
    Header = ts.types["std_msgs/msg/Header"]
    return Header(stamp=Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000), frame_id=frame)


def joint_state(ts, ns: int, names, q, qd, tau=None):
    """A ``sensor_msgs/msg/JointState`` at ``ns`` (ns): ``q`` rad or m, ``qd`` per s, ``tau`` N m.

    ``tau`` None leaves ``effort`` empty (a kinematic plant has no torque).
    """
    Msg = ts.types[JOINT_STATE]
    effort = np.zeros(0) if tau is None else np.ascontiguousarray(tau, dtype=np.float64)
    return Msg(
        header=_header(ts, ns, ""),
        name=list(names),
        position=np.ascontiguousarray(q, dtype=np.float64),
        velocity=np.ascontiguousarray(qd, dtype=np.float64),
        effort=effort,
    )


def pose_stamped(ts, ns: int, frame: str, p, quat):
    """A ``geometry_msgs/msg/PoseStamped``: position ``p`` (m), ``quat`` ``(w, x, y, z)``."""
    G = ts.types
    w, x, y, z = (float(v) for v in quat)
    pose = G["geometry_msgs/msg/Pose"](
        position=G["geometry_msgs/msg/Point"](x=float(p[0]), y=float(p[1]), z=float(p[2])),
        orientation=G["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w),
    )
    return G[POSE_STAMPED](header=_header(ts, ns, frame), pose=pose)


def transform_stamped(ts, ns: int, parent: str, child: str, p, quat):
    """A ``geometry_msgs/msg/TransformStamped`` of ``child`` in ``parent`` (``p`` m)."""
    G = ts.types
    w, x, y, z = (float(v) for v in quat)
    tf = G["geometry_msgs/msg/Transform"](
        translation=G["geometry_msgs/msg/Vector3"](x=float(p[0]), y=float(p[1]), z=float(p[2])),
        rotation=G["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w),
    )
    return G[TRANSFORM_STAMPED](header=_header(ts, ns, parent), child_frame_id=child, transform=tf)


def tf_message(ts, transforms: list):
    """A ``tf2_msgs/msg/TFMessage`` holding ``transforms`` (TransformStamped messages)."""
    return ts.types[TF_MESSAGE](transforms=list(transforms))


def float_array(ts, values, labels) -> Any:
    """A ``std_msgs/msg/Float64MultiArray`` of one value per task axis.

    The layout has one dimension whose label is the axis names joined by
    commas (``"x,y,z"``), size and stride the number of axes.
    """
    G = ts.types
    data = np.ascontiguousarray(values, dtype=np.float64)
    dim = G["std_msgs/msg/MultiArrayDimension"](
        label=",".join(labels), size=data.size, stride=data.size
    )
    layout = G["std_msgs/msg/MultiArrayLayout"](dim=[dim], data_offset=0)
    return G[FLOAT64_MULTI_ARRAY](layout=layout, data=data)
