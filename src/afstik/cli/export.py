"""``afstik export``: one run as a rosbag2 folder with MCAP storage.

    afstik export runs/panda runs/panda_bag
    ros2 bag info runs/panda_bag          (on a machine with ROS 2 Jazzy or later)

Topics ``/joint_states``, ``/target_pose``, ``/tool_pose``, ``/tf``,
``/afstik/error``, ``/afstik/kp`` and ``/afstik/kd``, one message each per
sample, stamped at the run's sample times (:mod:`afstik.ros2.export`). Needs
``afstik[ros2]``; URDF runs also ``afstik[robots]`` (the links' frames).
"""

from __future__ import annotations

import argparse

from afstik.cli.common import EXIT_OK

__all__ = ["NAME", "add_parser", "cmd"]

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
