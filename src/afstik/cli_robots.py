"""``afstik run`` on URDF robots (``--robot panda``, ``ur5`` or ``PATH.urdf``).

    afstik run --robot panda --out runs/panda
    afstik run --robot ur5 --task pose --trajectory circle --out runs/ur5
    afstik run --robot my_arm.urdf --frame tool --task x,y,z,rz --out runs/arm

Defaults for URDF robots (all documented in ``docs/robots.md``):

* ``q0``: the robot's reference posture (:data:`afstik.kinematics.urdf.BUNDLED`;
  for a URDF file the neutral posture, mid-range where 0 is outside the limits),
  at rest (``qd0 = 0``).
* the path starts at the task frame's position at ``q0``, in the vertical
  plane ``--plane-rpy 0,-pi/2,0`` (u = world z, v = world y); pose tasks hold
  the orientation at ``q0``.
* ``--limits enforce`` (clamp, every clamp recorded in ``metrics.json``);
  ``avoid`` uses the null-space joint-limit avoidance task instead.
* ``--tool-offset dx,dy,dz`` (m, task-frame axes): the real robot carries a
  tool the controller does not know; ``x_e`` is measured at its tip.

The output files are those of the planar arms: ``timeseries.csv`` and
``metrics.json``, with task axes named x, y, z, rx, ry, rz.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from afstik.controllers import make_controller
from afstik.errors import InputError, check_choice, check_positive
from afstik.paths3d import path_for_robot

__all__ = ["cmd_run_robot", "ROBOT_ONLY_FLAGS"]

#: Flags that only URDF robots accept (argparse destination names).
ROBOT_ONLY_FLAGS = (
    "frame",
    "task",
    "waypoints",
    "plane_origin",
    "plane_rpy",
    "size",
    "period",
    "limits",
    "nullspace",
    "nullspace_gains",
    "limit_margin",
    "tool_offset",
)


def cmd_run_robot(a) -> int:
    """Run one method on a URDF robot; returns the exit code."""
    from afstik.cli import (
        EXIT_OK,
        _check_out_dir,
        controller_options,
        simulate_and_save,
    )
    from afstik.kinematics.urdf import load_robot, with_tool_offset
    from afstik.limits import HANDLINGS, JointLimits
    from afstik.nullspace import SECONDARY, make_secondary
    from afstik.parsing import parse_number, parse_vector
    from afstik.paths3d import DEFAULT_PLANE_RPY, PATHS3D

    opts, bound = controller_options(a)
    method, tnorm, kd_mode = opts["method"], opts["tnorm"], opts["kd_mode"]
    traj_name = check_choice("--trajectory", a.trajectory or "figure-eight", PATHS3D)
    handling = check_choice("--limits", a.limits or "enforce", HANDLINGS)
    secondary = check_choice("--nullspace", a.nullspace or "none", SECONDARY)
    if handling == "avoid":
        if secondary == "centring":
            raise InputError(
                "--nullspace",
                secondary,
                "limits or none with --limits avoid (the null space "
                "then holds the joint-limit avoidance task)",
            )
        secondary = "limits"
    robot = load_robot(a.robot, frame=a.frame, task=a.task or "position")
    dt = check_positive("--dt", parse_number("--dt", a.dt))
    q0 = parse_vector("--q0", a.q0, robot.n_joints) if a.q0 else robot.q_ref.copy()
    outside = (q0 < robot.lower - 1e-12) | (q0 > robot.upper + 1e-12)
    if handling != "off" and np.any(outside):
        i = int(np.argmax(outside))
        raise InputError(
            "--q0",
            a.q0,
            f"joint positions within the URDF limits ({robot.joint_names[i]} must lie in "
            f"[{robot.lower[i]:.4g}, {robot.upper[i]:.4g}])",
        )
    path_options = {
        "rpy": parse_vector("--plane-rpy", a.plane_rpy, 3) if a.plane_rpy else DEFAULT_PLANE_RPY,
        "origin": parse_vector("--plane-origin", a.plane_origin, 3) if a.plane_origin else None,
        "size": parse_number("--size", a.size) if a.size else None,
        "period": parse_number("--period", a.period) if a.period else None,
        "waypoints": a.waypoints,
    }
    plant = None
    if a.tool_offset:
        offset = parse_vector("--tool-offset", a.tool_offset, 3)
        plant = with_tool_offset(robot, offset)
    # The path starts where the real tool is (the plant's frame, if any).
    traj = path_for_robot(plant or robot, q0, traj_name, **path_options)
    if a.duration is not None:
        duration = check_positive("--duration", parse_number("--duration", a.duration))
    else:
        duration = traj.period
    ctrl = make_controller(model=robot, **opts)
    ns = {}
    if a.nullspace_gains:
        gains = parse_vector("--nullspace-gains", a.nullspace_gains, 2)
        ns["kp"] = check_positive("--nullspace-gains", gains[0])
        ns["kd"] = check_positive("--nullspace-gains", gains[1])
    if a.limit_margin:
        margin = check_positive("--limit-margin", parse_number("--limit-margin", a.limit_margin))
        if margin >= 0.5:
            raise InputError(
                "--limit-margin", a.limit_margin, "a fraction of the range in (0, 0.5)"
            )
        if secondary != "limits":
            raise InputError(
                "--limit-margin", a.limit_margin, "only with --nullspace limits or --limits avoid"
            )
        ns["margin"] = margin
    ctrl.secondary = make_secondary(secondary, robot, **ns)
    limits = JointLimits.from_robot(robot, handling)
    meta = {
        "tnorm": tnorm,
        "kd_mode": kd_mode,
        "frame": robot.frame,
        "task": robot.task,
        "urdf": None if a.robot in ("panda", "ur5") else str(Path(a.robot).resolve()),
        "nullspace": repr(ctrl.secondary) if ctrl.secondary is not None else "none",
        "joint_names": list(robot.joint_names),
        "path_options": {k: v for k, v in path_options.items() if v is not None},
        "tool_offset": None if plant is None else offset.tolist(),
    }
    out = _check_out_dir("--out", a.out)
    res, elapsed, code = simulate_and_save(
        out,
        ctrl,
        traj,
        q0,
        dt=dt,
        duration=duration,
        error_bound=bound,
        meta=meta,
        limits=limits,
        plant=plant,
    )
    if code is not None:
        return code
    met = res.metrics()
    pos = [ax for ax in ("x", "y", "z") if ax in res.axes]
    late = res.t >= min(2.0, res.t[-1])
    when = "after 2 s" if res.t[-1] >= 2.0 else "at the end"
    msg = f"{robot.name} {traj_name} {method}: {res.n_samples} samples in {elapsed:.2f} s"
    if pos:
        idx = [res.axes.index(ax) for ax in pos]
        err = np.linalg.norm(res.e[late][:, idx], axis=1).max()
        msg += f"; max position error {when} {err * 1e3:.3g} mm"
    rot = [i for i, ax in enumerate(res.axes) if ax.startswith("r")]
    if rot:
        msg += f"; max orientation error {when} {np.abs(res.e[late][:, rot]).max():.3g} rad"
    lim = res.joint_limits
    msg += f"; joint limits {lim['handling']} ({lim['clamps']} clamps)"
    print(f"{msg}; IAE " + ", ".join(f"{ax} {v:.3g}" for ax, v in met["IAE"].items()))
    print(f"results in {out}")
    return EXIT_OK
