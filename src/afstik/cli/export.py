"""``afstik export``: one run as a rosbag2 folder with MCAP storage.

    afstik export runs/panda runs/panda_bag
    ros2 bag info runs/panda_bag          (on a machine with ROS 2 Jazzy or later)

``afstik run`` takes the same bags through [`add_bag_flags`][afstik.cli.export.add_bag_flags]:
``--bag OUT`` writes the run's bag next to its folder, and ``--trajectory
bag --bag FILE --topic T`` reads the desired path from a recorded topic
([`afstik.ros2.bag_path`][afstik.ros2.targets.bag_path]); with the run spec, ``trajectory = "bag"``
and the ``bag`` and ``topic`` fields.

Topics ``/joint_states``, ``/target_pose``, ``/tool_pose``, ``/tf``,
``/afstik/error``, ``/afstik/kp`` and ``/afstik/kd``, one message each per
sample, stamped at the run's sample times ([`afstik.ros2.export`][afstik.ros2.export]). Needs
``afstik[ros2]``; URDF runs also ``afstik[robots]`` (the links' frames).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from afstik.cli.common import EXIT_OK
from afstik.errors import InputError

__all__ = [
    "NAME",
    "add_parser",
    "cmd",
    "add_bag_flags",
    "check_bag_out",
    "write_bag",
]

NAME = "export"


def add_parser(sub) -> argparse.ArgumentParser:
    """Add ``afstik export`` to the subparsers ``sub``."""
    p = sub.add_parser(NAME, help="write one run as a ROS 2 bag (rosbag2, MCAP storage)")
    p.add_argument("run_dir", metavar="RUN_DIR", help="a run folder (timeseries.csv, metrics.json)")
    p.add_argument("out", metavar="OUT", help="the bag folder to create (must not exist)")
    return p


def cmd(a: argparse.Namespace) -> int:
    """Run ``afstik export``; returns the exit code."""
    from afstik.files.lock import LOCK_NAME, hold_folder
    from afstik.ros2.export import export_run

    out = Path(a.out)
    if out.name and not out.exists():  # one export into OUT at a time: a lock file beside it
        out.parent.mkdir(parents=True, exist_ok=True)
        hold_folder(out, "OUT", lock_file=out.parent / f".{out.name}{LOCK_NAME}")
    res = export_run(a.run_dir, a.out)
    n = sum(res.messages.values())
    print(f"{n} messages on {len(res.messages)} topics written to {res.path} ({res.mcap.name})")
    return EXIT_OK


def add_bag_flags(r: argparse.ArgumentParser) -> None:
    """``--bag`` and ``--topic`` of ``afstik run`` (needs afstik[ros2])."""
    g = r.add_argument_group("ROS 2 bags (needs afstik[ros2])")
    g.add_argument(
        "--bag",
        help="OUT: also write the run as a rosbag2 MCAP folder; with --trajectory bag, the "
        "recorded bag (folder or .mcap file) to read the desired path from",
    )
    g.add_argument(
        "--topic",
        help="with --trajectory bag: a PoseStamped, TransformStamped, nav_msgs/Path or "
        "JointState topic of the bag (e.g. /target_pose)",
    )


def check_bag_out(name: str, bag_out: str | None) -> None:
    """Before a run: the bag folder of ``--bag OUT`` must not exist yet."""
    if bag_out is not None and Path(bag_out).exists():
        raise InputError(
            name, bag_out, "a path that does not exist yet (a bag is never overwritten)"
        )


def write_bag(bag_out: str | None, out) -> None:
    """After a run: with ``--bag OUT``, export the run folder ``out`` and say where."""
    if bag_out is None:
        return
    from afstik.ros2.export import export_run

    print(f"bag in {export_run(out, bag_out).path}")
