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
* pose tasks: ``--orientation fixed`` (default; a waypoint file with
  ``qw,qx,qy,qz`` columns gives its own) or ``tangent``, and
  ``--orientation-error exact`` (default) or ``approx``
  (:mod:`afstik.kinematics.so3`).

The output files are those of the planar arms: ``timeseries.csv`` and
``metrics.json``, with task axes named x, y, z, rx, ry, rz.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from afstik.cli import export as bags
from afstik.cli import options as opt
from afstik.cli import plant as plant_opts
from afstik.cli.common import EXIT_OK, simulate_and_save
from afstik.controllers import make_controller
from afstik.errors import InputError, check_choice, check_positive
from afstik.paths.spatial import path_for_robot

__all__ = ["add_urdf_flags", "cmd", "ROBOT_ONLY_FLAGS"]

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
    "orientation",
    "orientation_error",
)


def add_urdf_flags(r) -> None:
    """The "URDF robots" group of ``afstik run`` (the :data:`ROBOT_ONLY_FLAGS`)."""
    g = r.add_argument_group("URDF robots (panda, ur5, PATH.urdf; needs afstik[robots])")
    g.add_argument("--frame", help="task frame (default panda_hand_tcp, tool0, or the last frame)")
    g.add_argument(
        "--task", help="position (default), pose, or a subset of x,y,z,rx,ry,rz such as x,y,z,rz"
    )
    g.add_argument(
        "--waypoints",
        help="CSV file of t,x,y,z rows (s, m) for --trajectory waypoints; with the header "
        "t,x,y,z,qw,qx,qy,qz also the orientation (unit quaternion, scalar first)",
    )
    g.add_argument(
        "--orientation",
        help="pose tasks on planar paths: fixed (default: the orientation at q0) or tangent "
        "(tool x along the path velocity, z along the plane normal)",
    )
    g.add_argument(
        "--orientation-error",
        help="rate of the orientation error log(R_d R^T): exact (default, e'' = -v exactly) "
        "or approx (w_d - w)",
    )
    g.add_argument(
        "--plane-origin",
        help="x,y,z in m of the path's centre (default: the path starts at the frame at q0)",
    )
    g.add_argument(
        "--plane-rpy",
        help="roll,pitch,yaw in rad of the path's plane (default 0,-pi/2,0: u = z up, v = y)",
    )
    g.add_argument("--size", help="main size of the path in m (default 0.2; circle radius 0.1)")
    g.add_argument("--period", help="period of the path in s (default 10; butterfly 12*pi)")
    g.add_argument(
        "--limits",
        help="joint limits from the URDF: enforce (default: clamp, each clamp recorded), "
        "avoid (null-space avoidance) or off",
    )
    g.add_argument(
        "--nullspace", help="secondary task for redundant robots: none (default), centring, limits"
    )
    g.add_argument(
        "--nullspace-gains",
        help="KP,KD of the null-space task in 1/s^2, 1/s (default 25,10 centring; 100,10 limits)",
    )
    g.add_argument(
        "--tool-offset",
        help="dx,dy,dz in m (task-frame axes): an unknown tool on the real robot; the "
        "controller keeps the nominal model and x_e is measured at the tool tip",
    )
    g.add_argument(
        "--limit-margin",
        help="fraction of each joint range where limit avoidance pushes (default 0.1)",
    )


def cmd(a) -> int:
    """Run one method on a URDF robot (``a`` already resolved by the run command)."""
    from afstik.controllers.nullspace import SECONDARY, make_secondary
    from afstik.kinematics.so3 import ORIENTATION_ERRORS
    from afstik.kinematics.urdf import load_robot, with_tool_offset
    from afstik.parsing import parse_number, parse_vector
    from afstik.paths.orientation import ORIENTATIONS
    from afstik.paths.spatial import DEFAULT_PLANE_RPY, PATHS3D
    from afstik.sim.limits import HANDLINGS, JointLimits

    opts, bound = opt.controller_options(a)
    method, fz_meta = opts["method"], opt.fuzzy_meta(opts)
    traj_name = check_choice("--trajectory", a.trajectory or "figure-eight", (*PATHS3D, "bag"))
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
    orientation = check_choice("--orientation", a.orientation or "fixed", ORIENTATIONS)
    orientation_error = check_choice(
        "--orientation-error", a.orientation_error or "exact", ORIENTATION_ERRORS
    )
    robot = load_robot(
        a.robot, frame=a.frame, task=a.task or "position", orientation_error=orientation_error
    )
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
    traj = (
        bags.bag_trajectory(a, plant or robot)
        if traj_name == "bag"
        else path_for_robot(plant or robot, q0, traj_name, orientation, **path_options)
    )
    dynamics = plant_opts.make_plant(a, robot, kinematics=plant)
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
    actuators, delay = opt.actuators_from_args(a, robot.n_joints, robot.joint_names)
    meta = {
        **fz_meta,
        "frame": robot.frame,
        "task": robot.task,
        "urdf": None if a.robot in ("panda", "ur5") else str(Path(a.robot).resolve()),
        "nullspace": repr(ctrl.secondary) if ctrl.secondary is not None else "none",
        "joint_names": list(robot.joint_names),
        "path_options": {k: v for k, v in path_options.items() if v is not None},
        "tool_offset": None if plant is None else offset.tolist(),
        "orientation": orientation,
        "orientation_error": orientation_error,
        # Reference orientation of the rx, ry, rz coordinates (r = log(R R_ref^T)),
        # so that plots can draw the tool frames.
        "R_ref": robot.R_ref.tolist(),
    }
    out = opt.check_out_dir("--out", a.out)
    backend = opt.backend(a)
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
        plant=dynamics or plant,
        actuators=actuators,
        delay_steps=delay,
        backend=backend,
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
    msg += plant_opts.finish(a, dynamics, res)
    print(f"{msg}; IAE " + ", ".join(f"{ax} {v:.3g}" for ax, v in met["IAE"].items()))
    print(f"results in {out}")
    bags.write_bag(a, out)
    return EXIT_OK
