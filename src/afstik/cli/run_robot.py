"""``afstik run`` on URDF robots (``--robot panda``, ``ur5`` or ``PATH.urdf``).

    afstik run --robot panda --out runs/panda
    afstik run --robot ur5 --task pose --trajectory circle --out runs/ur5
    afstik run --robot my_arm.urdf --frame tool --task x,y,z,rz --out runs/arm

Defaults for URDF robots (all documented in ``docs/robots.md``):

* ``q0``: the robot's reference posture (`afstik.kinematics.urdf.BUNDLED`;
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
  ([`afstik.kinematics.so3`][afstik.kinematics.so3]).

[`afstik.spec.build.build_run`][afstik.spec.build.build_run] builds the run from the spec;
[`report`][afstik.cli.run_robot.report] prints its summary. The output files are those of the planar
arms: ``timeseries.csv`` and ``metrics.json``, with task axes named x, y, z,
rx, ry, rz.
"""

from __future__ import annotations

import numpy as np

from afstik.spec.build import URDF_FIELDS

__all__ = ["add_urdf_flags", "report", "ROBOT_ONLY_FLAGS"]

#: Flags that only URDF robots accept (argparse destination names).
ROBOT_ONLY_FLAGS = URDF_FIELDS


def add_urdf_flags(r) -> None:
    """The "URDF robots" group of ``afstik run`` (the `ROBOT_ONLY_FLAGS`)."""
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
    g.add_argument(
        "--scene",
        help="scene file (TOML, docs/scene.md): obstacles the arm keeps clear of; needs "
        "--inverse qp",
    )
    g.add_argument(
        "--self-collision",
        help="on: the arm's links also keep clear of each other (the SRDF's pairs exempted, "
        "docs/scene.md); off (default); needs --inverse qp",
    )


def report(run, res, elapsed: float, out, torque: str = "") -> None:
    """Print the summary of a finished URDF run: errors after 2 s, limits, IAE."""
    met = res.metrics()
    pos = [ax for ax in ("x", "y", "z") if ax in res.axes]
    late = res.t >= min(2.0, res.t[-1])
    when = "after 2 s" if res.t[-1] >= 2.0 else "at the end"
    msg = f"{run.kinematics.name} {run.trajectory_name} {run.spec.method}: "
    msg += f"{res.n_samples} samples in {elapsed:.2f} s"
    if pos:
        idx = [res.axes.index(ax) for ax in pos]
        err = np.linalg.norm(res.e[late][:, idx], axis=1).max()
        msg += f"; max position error {when} {err * 1e3:.3g} mm"
    rot = [i for i, ax in enumerate(res.axes) if ax.startswith("r")]
    if rot:
        msg += f"; max orientation error {when} {np.abs(res.e[late][:, rot]).max():.3g} rad"
    lim = res.joint_limits
    msg += f"; joint limits {lim['handling']} ({lim['clamps']} clamps)"
    msg += torque
    print(f"{msg}; IAE " + ", ".join(f"{ax} {v:.3g}" for ax, v in met["IAE"].items()))
    print(f"results in {out}")
