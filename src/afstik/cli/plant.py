"""The "plant" option group of ``afstik run``: kinematic (default) or MuJoCo dynamics.

    afstik run --robot panda --plant mujoco --payload 1 --out runs/panda1kg
    afstik run --robot planar2 --plant mujoco --torque-limits 60,30 --video run.mp4 --out r

With ``--plant mujoco`` (extra ``afstik[mujoco]``) the commanded acceleration
becomes a joint torque through inverse dynamics on the controller's nominal
model, clipped to the effort limits, and MuJoCo moves the true robot
([`afstik.plants.mujoco`][afstik.plants.mujoco]). ``timeseries.csv`` gains ``tau1..taun`` (N m)
and ``metrics.json`` gains ``torque_limits``, ``torque_clips``,
``torque_clips_per_joint``, ``max_abs_tau``, ``max_abs_tau_commanded`` and the
plant's settings.
``--video OUT.mp4`` renders the run offscreen at 30 frames per simulated
second ([`afstik.plants.video`][afstik.plants.video]). The values are checked, and the plant
made, by [`afstik.spec.build.build_run`][afstik.spec.build.build_run].
"""

from __future__ import annotations

import argparse

import numpy as np

from afstik.spec.build import MUJOCO_FIELDS
from afstik.spec.config import PLANTS

__all__ = ["PLANTS", "MUJOCO_FLAGS", "add_plant_flags", "finish"]

#: Flags that only ``--plant mujoco`` accepts (argparse destinations).
MUJOCO_FLAGS = (*MUJOCO_FIELDS, "video")


def add_plant_flags(p: argparse.ArgumentParser) -> None:
    """The "plant" group: ``--plant`` and the MuJoCo plant's settings."""
    g = p.add_argument_group(
        "plant",
        "what turns the commanded joint acceleration into motion "
        "(mujoco needs afstik[mujoco]; see docs/dynamics.md)",
    )
    g.add_argument(
        "--plant",
        help="kinematic (default: exact integration of qdd) or mujoco (computed torque on "
        "the nominal model, MuJoCo dynamics)",
    )
    g.add_argument("--payload", help="mass in kg at the task frame, unknown to the controller")
    g.add_argument("--payload-com", help="x,y,z in m of the payload in the task frame (default 0)")
    g.add_argument(
        "--friction-scale",
        help="factor on the URDF's joint damping and friction (default 1; 0 turns them off)",
    )
    g.add_argument("--torque-noise", help="std of Gaussian joint-torque noise in N m (default 0)")
    g.add_argument(
        "--torque-limits",
        help="urdf (default for URDF robots), off (default for planar arms), or one limit "
        "in N m per joint, e.g. 60,30",
    )
    g.add_argument("--substeps", help="MuJoCo steps per control period dt (default 1)")
    g.add_argument("--video", help="OUT.mp4: render the run (30 frames per simulated second)")


def finish(video, plant, res, scene=None) -> str:
    """After a finished run: render ``--video`` (with the run's ``scene``, if any); return the
    torque summary for the run's line."""
    if plant is None:
        return ""
    if video is not None:
        from afstik.plants.video import render_video

        render_video(plant, res, video, scene=scene)
    peak = res.torque["max_abs_tau"]
    j = int(np.argmax(peak)) if len(peak) else 0
    text = (
        f"; mujoco plant: peak |tau| {peak[j]:.3g} N m (joint {j + 1}), "
        f"{res.torque['torque_clips']} torque clips"
    )
    if video is not None:
        text += f"; video {video}"
    return text
