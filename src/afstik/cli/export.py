"""``afstik export``: one run as a rosbag2 folder with MCAP storage.

    afstik export runs/panda runs/panda_bag
    ros2 bag info runs/panda_bag          (on a machine with ROS 2 Jazzy or later)

``afstik run`` takes the same bags through :func:`add_bag_flags`:
``--bag OUT`` writes the run's bag next to its folder, and ``--trajectory
bag --bag FILE --topic T`` reads the desired path from a recorded topic
(:func:`afstik.ros2.bag_path`).

Topics ``/joint_states``, ``/target_pose``, ``/tool_pose``, ``/tf``,
``/afstik/error``, ``/afstik/kp`` and ``/afstik/kd``, one message each per
sample, stamped at the run's sample times (:mod:`afstik.ros2.export`). Needs
``afstik[ros2]``; URDF runs also ``afstik[robots]`` (the links' frames).
"""

from __future__ import annotations

import argparse

from afstik.cli.common import EXIT_OK

__all__ = [
    "NAME",
    "add_parser",
    "cmd",
    "add_bag_flags",
    "check_bag_flags",
    "bag_trajectory",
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
    from afstik.ros2.export import export_run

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


def check_bag_flags(a: argparse.Namespace) -> None:
    """Before a run: ``--topic`` only with ``--trajectory bag``; ``--bag OUT`` must be new."""
    from pathlib import Path

    from afstik.errors import InputError

    reading = getattr(a, "trajectory", None) == "bag"
    if getattr(a, "topic", None) and not reading:
        raise InputError("--topic", a.topic, "only with --trajectory bag")
    if getattr(a, "bag", None) and not reading and Path(a.bag).exists():
        raise InputError(
            "--bag", a.bag, "a path that does not exist yet (a bag is never overwritten)"
        )


def bag_trajectory(a: argparse.Namespace, robot):
    """The desired path of ``--trajectory bag`` for ``robot``: ``--bag FILE --topic T``."""
    from afstik.errors import InputError
    from afstik.ros2.targets import bag_path

    for flag in ("bag", "topic"):
        if not getattr(a, flag, None):
            raise InputError(f"--{flag}", None, f"a {flag} with --trajectory bag")
    return bag_path(robot, a.bag, a.topic)


def write_bag(a: argparse.Namespace, out) -> None:
    """After a run: with ``--bag OUT`` (and not ``--trajectory bag``), export it and say where."""
    if not getattr(a, "bag", None) or getattr(a, "trajectory", None) == "bag":
        return
    from afstik.ros2.export import export_run

    print(f"bag in {export_run(out, a.bag).path}")
