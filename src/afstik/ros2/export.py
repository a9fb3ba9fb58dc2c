"""Write a run folder as a rosbag2 bag with MCAP storage.

One message per topic at every sample ``t_k`` of ``timeseries.csv``,
stamped (header and log time) ``round(t_k 1e9)`` ns, so the bag starts at
ROS time 0:

=================== ================================ =====================================
topic               type                             content
=================== ================================ =====================================
``/joint_states``   ``sensor_msgs/msg/JointState``   URDF joint names (``joint1..n`` for
                                                     planar arms); ``q`` (rad or m), ``qd``,
                                                     ``tau`` (N m; empty on a kinematic
                                                     plant)
``/target_pose``    ``geometry_msgs/msg/PoseStamped`` desired task-frame pose (``xd_*``)
``/tool_pose``      ``geometry_msgs/msg/PoseStamped`` measured task-frame pose (``x_*``)
``/tf``             ``tf2_msgs/msg/TFMessage``       every link's frame in ``world``
``/afstik/error``   ``std_msgs/msg/Float64MultiArray`` ``e`` per task axis (m or rad)
``/afstik/kp``      ``std_msgs/msg/Float64MultiArray`` ``kp`` per task axis (1/s^2)
``/afstik/kd``      ``std_msgs/msg/Float64MultiArray`` ``kd`` per task axis (1/s)
=================== ================================ =====================================

Poses are those of [`afstik.ros2.frames.run_poses`][afstik.ros2.frames.run_poses]. The folder holds
``metadata.yaml`` in the rosbag2 format version `ROSBAG2_VERSION`
(ROS 2 Jazzy and later read it with ``ros2 bag info``) and ``NAME.mcap``; the
run's description (``metrics.json`` less its metrics) is in the metadata's
``custom_data`` under ``afstik.run`` (JSON), with ``afstik.version``.

Example
-------
>>> from afstik.ros2 import export_run                          # doctest: +SKIP
>>> export_run("runs/panda", "runs/panda_bag").messages["/tf"]  # doctest: +SKIP
2001
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

from afstik.errors import InputError
from afstik.report.folder import read_folder, read_run
from afstik.ros2 import messages as msg
from afstik.ros2.frames import WORLD, run_poses

__all__ = ["TOPICS", "ROSBAG2_VERSION", "BagExport", "export_run"]

#: Topic name -> message type of an exported run.
TOPICS = {
    "/joint_states": msg.JOINT_STATE,
    "/target_pose": msg.POSE_STAMPED,
    "/tool_pose": msg.POSE_STAMPED,
    "/tf": msg.TF_MESSAGE,
    "/afstik/error": msg.FLOAT64_MULTI_ARRAY,
    "/afstik/kp": msg.FLOAT64_MULTI_ARRAY,
    "/afstik/kd": msg.FLOAT64_MULTI_ARRAY,
}
#: rosbag2 metadata format version written (9: ROS 2 Jazzy).
ROSBAG2_VERSION = 9
#: metrics.json keys that are results, not settings (left out of the bag's metadata).
_RESULTS = ("IAE", "ISE", "ITAE", "max_abs_error", "rms_after_transient", "settling_time")


@dataclass(frozen=True)
class BagExport:
    """A written bag: its folder, its MCAP file and the message count per topic."""

    path: Path
    mcap: Path
    messages: dict[str, int]


def _settings(metrics: dict) -> str:
    return json.dumps({k: v for k, v in metrics.items() if k not in _RESULTS}, sort_keys=True)


def export_run(run_dir, out) -> BagExport:
    """Write the run in ``run_dir`` as a rosbag2 MCAP folder ``out`` (see the module docstring).

    ``out`` must not exist yet (rosbag2 folders are never overwritten); it is
    written in a hidden sibling folder and renamed into place when complete.
    """
    msg.require_rosbags()
    from rosbags.rosbag2 import StoragePlugin, Writer

    from afstik import __version__

    out = Path(out)
    if out.exists():
        raise InputError(
            "OUT", str(out), "a path that does not exist yet (a bag is never overwritten)"
        )
    folder = read_folder(run_dir)
    if folder.kind != "run":
        raise InputError("RUN_DIR", str(run_dir), "the folder of one run (afstik run --out)")
    run = read_run(folder.path)
    poses = run_poses(run)
    ts = msg.typestore()
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        counts = _write(Writer, StoragePlugin, ts, tmp / out.name, run, poses, __version__)
        os.replace(tmp / out.name, out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return BagExport(out, out / f"{out.name}.mcap", counts)


def _write(Writer, plugin, ts, path: Path, run, poses, version: str) -> dict[str, int]:
    axes = run.axes
    tau_cols = run.joint_columns("tau")
    q, qd = run.q, run.block(run.joint_columns("qd"))
    tau = run.block(tau_cols) if tau_cols else None
    arrays = {
        f"/afstik/{k}": run.block([f"{p}_{a}" for a in axes])
        for k, p in (("error", "e"), ("kp", "kp"), ("kd", "kd"))
    }
    counts = dict.fromkeys(TOPICS, 0)
    with Writer(path, version=ROSBAG2_VERSION, storage_plugin=plugin.MCAP) as w:
        w.set_custom_data("afstik.version", version)
        w.set_custom_data("afstik.run", _settings(run.metrics))
        conn = {t: w.add_connection(t, ty, typestore=ts) for t, ty in TOPICS.items()}
        links = poses.links
        for k, t in enumerate(run.t):
            ns = msg.stamp_ns(t)
            out = {
                "/joint_states": msg.joint_state(
                    ts, ns, poses.joint_names, q[k], qd[k], None if tau is None else tau[k]
                ),
                "/target_pose": msg.pose_stamped(
                    ts, ns, WORLD, poses.target[0][k], poses.target[1][k]
                ),
                "/tool_pose": msg.pose_stamped(ts, ns, WORLD, poses.tool[0][k], poses.tool[1][k]),
                "/tf": msg.tf_message(
                    ts,
                    [
                        msg.transform_stamped(
                            ts, ns, WORLD, name, links.positions[k, j], links.quaternions[k, j]
                        )
                        for j, name in enumerate(links.names)
                    ],
                ),
            }
            out.update({topic: msg.float_array(ts, a[k], axes) for topic, a in arrays.items()})
            for topic, m in out.items():
                w.write(conn[topic], ns, ts.serialize_cdr(m, TOPICS[topic]))
                counts[topic] += 1
    return counts
