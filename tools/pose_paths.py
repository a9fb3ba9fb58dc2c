"""Pose paths with a varying orientation on the UR5 and the Panda.

    python tools/pose_paths.py [--out results/pose_paths] [--no-figures]

Runs, with the exact model, dt = 1 ms, the DLS inverse, joint limits enforced
(the defaults of ``afstik run`` for URDF robots), the exact SO(3) orientation
error and the readable simulation loop (``backend="python"``, which implements
that error):

1. each robot, each of the five methods, on two 5 s pose paths that start at
   the tool's pose at the robot's reference posture (the robot at rest):
   * ``tangent circle``: radius 0.1 m, period 5 s, ``--orientation tangent``,
     in the plane through the tool whose normal is the tool's z axis and whose
     v axis is the tool's x axis (so the tangent frame at t = 0 is the tool's
     own frame; ``--plane-rpy`` below);
     the robots start with their last joint at :data:`CIRCLE_LAST_JOINT`
     (UR5 -pi, Panda -2.4 rad), so that one whole turn of the tool stays within
     the joint limits;
   * ``waypoints``: ``docs/data/{robot}_turn90.csv``, a 90-degree turn of the
     tool (:data:`TURNS`) in 5 s while it moves 0.1 m along y and 0.05 m up;
2. the acceptance run: UR5, CIK with kp = 1e4, kd = 200 on the
   waypoint file;
3. exact against approximate orientation error on a fast reorientation:
   ``docs/data/ur5_turn90_fast.csv`` (90 degrees in 1 s), the UR5 starting
   0.1 rad off on each wrist joint, all five methods, both error models.

Prints Markdown tables (the ones in docs/robots.md; ``--update-docs`` writes
them there), writes them with every number to ``OUT/pose_paths.json``, and
draws ``docs/img/ur5_tangent_circle.png`` and ``docs/img/panda_turn90.png``
(tool frames along the path). ``--write-waypoints`` regenerates the three CSV
files from the robots' reference poses.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

import afstik  # noqa: E402
from afstik.controllers import METHODS  # noqa: E402
from afstik.io import atomic_path  # noqa: E402
from afstik.kinematics.urdf import load_robot  # noqa: E402
from afstik.paths.spatial import path_for_robot  # noqa: E402
from afstik.sim.limits import JointLimits  # noqa: E402

DATA = ROOT / "docs" / "data"
IMG = ROOT / "docs" / "img"
DURATION = 5.0
AFTER = 2.0
#: The last joint (index, rad) at the start of the tangent circle: one whole turn
#: of the tool from the reference posture would take the UR5's wrist 3 from 0 to
#: its 2 pi limit and the Panda's joint 7 from pi/4 far beyond its 2.9 rad limit.
CIRCLE_LAST_JOINT = {"ur5": (5, -np.pi), "panda": (6, -2.4)}


#: The 90-degree turn of each robot's tool (world axis, angle in rad): the UR5's
#: tool turns from pointing down to pointing forward (+x, away from the base;
#: about world x its wrist would pass a singularity), the Panda's from down to
#: sideways (+y; forward, its joint 6 meets its limit).
TURNS = {"ur5": ((0.0, 1.0, 0.0), -0.5 * np.pi), "panda": ((1.0, 0.0, 0.0), 0.5 * np.pi)}


def _quat(R: np.ndarray) -> np.ndarray:
    import pinocchio as pin

    c = pin.Quaternion(R).coeffs()  # x, y, z, w
    return np.r_[c[3], c[:3]]


def turn90_rows(robot, t_end: float) -> list[list[float]]:
    """Waypoints t,x,y,z,qw,qx,qy,qz: from the reference pose, the turn of :data:`TURNS`."""
    import pinocchio as pin

    p0, R0 = robot.placement(robot.q_ref)
    axis, angle = TURNS[robot.name]
    rows, prev = [], None
    for f in (0.0, 0.5, 1.0):
        R = pin.exp3(np.asarray(axis) * angle * f) @ R0
        q = _quat(R)
        if prev is not None and q @ prev < 0:
            q = -q
        prev = q
        p = p0 + f * np.array([0.0, 0.1, 0.05])
        rows.append([f * t_end, *p.round(6), *q.round(9)])
    return rows


def write_waypoints() -> None:
    DATA.mkdir(parents=True, exist_ok=True)
    files = {"ur5_turn90.csv": ("ur5", 5.0), "panda_turn90.csv": ("panda", 5.0)}
    files["ur5_turn90_fast.csv"] = ("ur5", 1.0)
    for name, (robot_name, t_end) in files.items():
        robot = load_robot(robot_name, task="pose")
        with atomic_path(DATA / name, suffix=".tmp.csv") as tmp, open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["t", "x", "y", "z", "qw", "qx", "qy", "qz"])
            for row in turn90_rows(robot, t_end):
                w.writerow([f"{v:.9g}" for v in row])
        print(f"wrote {DATA / name}")


def tangent_plane_rpy(robot, q0) -> tuple[float, float, float]:
    """Plane (roll, pitch, yaw, rad) whose normal is the tool z and v axis the tool x at q0."""
    R = robot.placement(q0)[1]
    P = R @ np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # u=-y, v=x, n=z
    pitch = -np.arcsin(np.clip(P[2, 0], -1, 1))
    roll = np.arctan2(P[2, 1], P[2, 2])
    yaw = np.arctan2(P[1, 0], P[0, 0])
    return float(roll), float(pitch), float(yaw)


def _pi_text(v: float) -> str:
    named = ((0, "0"), (1, "pi"), (-1, "-pi"), (0.5, "pi/2"), (-0.5, "-pi/2"))
    named += ((0.25, "pi/4"), (-0.25, "-pi/4"), (0.75, "3*pi/4"), (-0.75, "-3*pi/4"))
    for k, text in named:
        if abs(v - k * np.pi) < 1e-9:
            return text
    return f"{v:.6g}"


def run_one(robot, path, method, q0=None, **gains):
    ctrl = afstik.make_controller(method, robot, **gains)
    q0 = robot.q_ref.copy() if q0 is None else q0
    t0 = time.perf_counter()
    res = afstik.simulate(
        ctrl,
        path,
        q0,
        duration=path.period,
        limits=JointLimits.from_robot(robot, "enforce"),
        backend="python",
    )
    wall = time.perf_counter() - t0
    return res, wall


def errors_after(res, after: float = AFTER) -> dict:
    late = res.t >= after
    pos = np.linalg.norm(res.e[late][:, :3], axis=1).max()
    rot = np.linalg.norm(res.e[late][:, 3:], axis=1).max()
    return {
        "status": res.status,
        "max_position_error_mm": float(pos * 1e3),
        "max_orientation_error_rad": float(rot),
        "max_orientation_error_all_rad": float(np.linalg.norm(res.e[:, 3:], axis=1).max()),
        "clamps": int(res.joint_limits.get("clamps", 0)) if res.joint_limits else 0,
    }


def ideal_deviation(res, kp: float, kd: float) -> float:
    """Max |e_R(t) - e_ideal(t)| (rad), e_ideal solving e'' + kd e' + kp e = 0 from e(0), e'(0)."""
    r1, r2 = np.roots([1.0, kd, kp])
    e0, ed0 = res.e[0, 3:], res.e_dot[0, 3:]
    c2 = (ed0 - r1 * e0) / (r2 - r1)
    c1 = e0 - c2
    t = res.t[:, None]
    ideal = np.real(c1 * np.exp(r1 * t) + c2 * np.exp(r2 * t))
    return float(np.abs(res.e[:, 3:] - ideal).max())


def _figure(res, robot, out_png: Path, title: str) -> None:
    from afstik.plots.paper import save_figure
    from afstik.plots.path3d import plot_path3d

    cols = {"t": res.t}
    for i, a in enumerate(res.axes):
        cols[f"xd_{a}"], cols[f"x_{a}"], cols[f"e_{a}"] = res.x_d[:, i], res.x[:, i], res.e[:, i]
    save_figure(plot_path3d(cols, title, R_ref=robot.R_ref), out_png)
    print(f"wrote {out_png}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="results/pose_paths")
    ap.add_argument("--no-figures", action="store_true")
    ap.add_argument("--write-waypoints", action="store_true")
    ap.add_argument(
        "--update-docs", action="store_true", help="write the tables into docs/robots.md"
    )
    a = ap.parse_args(argv)
    if a.write_waypoints:
        write_waypoints()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    report: dict = {"demo": [], "acceptance": {}, "approx_vs_exact": [], "commands": {}}

    lines = [
        "| robot | path | method | max position error after 2 s (mm) | "
        "max orientation error after 2 s (rad) | max orientation error (rad) | clamps |",
        "|---|---|---|---|---|---|---|",
    ]
    for robot_name in ("ur5", "panda"):
        robot = load_robot(robot_name, task="pose", orientation_error="exact")
        q0_circle = robot.q_ref.copy()
        j, value = CIRCLE_LAST_JOINT[robot_name]
        q0_circle[j] = value
        rpy = tangent_plane_rpy(robot, q0_circle)
        wp_file = DATA / f"{robot_name}_turn90.csv"
        paths = {
            "tangent circle": path_for_robot(
                robot, q0_circle, "circle", orientation="tangent", rpy=rpy, period=DURATION
            ),
            "waypoints (90 deg)": path_for_robot(
                robot, robot.q_ref, "waypoints", waypoints=str(wp_file)
            ),
        }
        rel = wp_file.relative_to(ROOT)
        report["commands"][robot_name] = {
            "tangent circle": f"afstik run --robot {robot_name} --task pose --trajectory circle "
            f"--orientation tangent --period 5 --plane-rpy "
            f"{','.join(_pi_text(v) for v in rpy)}"
            + f" --q0 {','.join(_pi_text(v) for v in q0_circle)}"
            + " --method METHOD --out OUT",
            "waypoints (90 deg)": f"afstik run --robot {robot_name} --task pose --trajectory "
            f"waypoints --waypoints {rel} --method METHOD --out OUT",
        }
        for path_name, path in paths.items():
            q0 = q0_circle if path_name == "tangent circle" else robot.q_ref
            for method in METHODS:
                res, wall = run_one(robot, path, method, q0=q0)
                row = {"robot": robot_name, "path": path_name, "method": method, "wall_s": wall}
                row.update(errors_after(res))
                report["demo"].append(row)
                lines.append(
                    f"| {robot_name} | {path_name} | {method} | {row['max_position_error_mm']:.3g}"
                    f" | {row['max_orientation_error_rad']:.3g} | "
                    f"{row['max_orientation_error_all_rad']:.3g} | {row['clamps']} |"
                )
                print(lines[-1], flush=True)
                if not a.no_figures and method == "rrbsi-afstik":
                    if (robot_name, path_name) == ("ur5", "tangent circle"):
                        _figure(
                            res,
                            robot,
                            IMG / "ur5_tangent_circle.png",
                            "UR5, tangent-oriented circle, RRBSI-AFSTIK",
                        )
                    if (robot_name, path_name) == ("panda", "waypoints (90 deg)"):
                        _figure(
                            res,
                            robot,
                            IMG / "panda_turn90.png",
                            "Panda, 90-degree turn in 5 s, RRBSI-AFSTIK",
                        )
    report["demo_table"] = "\n".join(lines)

    # 2. Acceptance: UR5, CIK kp = 1e4, kd = 200, exact model, waypoint file.
    ur5 = load_robot("ur5", task="pose", orientation_error="exact")
    path = path_for_robot(ur5, ur5.q_ref, "waypoints", waypoints=str(DATA / "ur5_turn90.csv"))
    res, _ = run_one(ur5, path, "cik", kp=1e4, kd=200.0)
    report["acceptance"] = errors_after(res)
    acc = report["acceptance"]
    print(
        f"acceptance (ur5 waypoints, cik kp=1e4 kd=200): orientation error after 2 s "
        f"{acc['max_orientation_error_rad']:.3g} rad, "
        f"position {acc['max_position_error_mm']:.3g} mm"
    )

    # 3. Exact vs approximate error on a fast reorientation, starting off the path.
    fast = DATA / "ur5_turn90_fast.csv"
    q0 = ur5.q_ref + np.array([0.0, 0.0, 0.0, 0.1, 0.1, 0.1])
    lines = [
        "| method | IAE rx+ry+rz, exact (rad s) | IAE rx+ry+rz, approx (rad s) | "
        "max abs(e_exact - e_approx) (rad) | max orientation error after 0.5 s, exact / "
        "approx (rad) | CIK: max deviation from e'' + Kd e' + Kp e = 0, exact / approx (rad) |",
        "|---|---|---|---|---|---|",
    ]
    for method in METHODS:
        runs = {}
        for mode in ("exact", "approx"):
            robot = load_robot("ur5", task="pose", orientation_error=mode)
            path = path_for_robot(robot, robot.q_ref, "waypoints", waypoints=str(fast))
            ctrl = afstik.make_controller(method, robot)
            runs[mode] = afstik.simulate(
                ctrl,
                path,
                q0,
                duration=2.0,
                limits=JointLimits.from_robot(robot, "enforce"),
                backend="python",
            )
        row = {"method": method}
        for mode, res in runs.items():
            er = np.linalg.norm(res.e[:, 3:], axis=1)
            row[mode] = {
                "status": res.status,
                "iae_per_axis_sum_rad_s": float(
                    np.trapezoid(np.abs(res.e[:, 3:]), res.t, axis=0).sum()
                ),
                "max_orientation_error_after_0.5s_rad": float(er[res.t >= 0.5].max()),
            }
            if method == "cik":
                row[mode]["ideal_deviation_rad"] = ideal_deviation(res, 450.0, 450.0)
        diff = runs["exact"].e[:, 3:] - runs["approx"].e[:, 3:]
        row["max_abs_difference_rad"] = float(np.abs(diff).max())
        report["approx_vs_exact"].append(row)
        ex, ap = row["exact"], row["approx"]
        dev = (
            f"{ex['ideal_deviation_rad']:.3g} / {ap['ideal_deviation_rad']:.3g}"
            if method == "cik"
            else "–"
        )
        lines.append(
            f"| {method} | {ex['iae_per_axis_sum_rad_s']:.4g} | {ap['iae_per_axis_sum_rad_s']:.4g}"
            f" | {row['max_abs_difference_rad']:.3g} | "
            f"{ex['max_orientation_error_after_0.5s_rad']:.3g} / "
            f"{ap['max_orientation_error_after_0.5s_rad']:.3g} | {dev} |"
        )
        print(lines[-1], flush=True)
    report["approx_vs_exact_table"] = "\n".join(lines)
    with atomic_path(out / "pose_paths.json", suffix=".tmp.json") as tmp:
        Path(tmp).write_text(json.dumps(report, indent=2), encoding="utf-8")
    print(f"wrote {out / 'pose_paths.json'}")
    if a.update_docs:
        update_docs(report)
    return 0


def update_docs(report: dict, path: Path = ROOT / "docs" / "robots.md") -> None:
    """Replace the generated blocks of docs/robots.md with this run's tables."""
    import re

    acc = report["acceptance"]
    blocks = {
        "pose-paths": report["demo_table"],
        "acceptance": (
            f"Measured: orientation error after 2 s {acc['max_orientation_error_rad']:.3g} rad "
            f"(target: below 1e-4 rad), position error after 2 s "
            f"{acc['max_position_error_mm']:.3g} mm."
        ),
        "approx-vs-exact": report["approx_vs_exact_table"],
    }
    text = path.read_text(encoding="utf-8")
    for name, body in blocks.items():
        pattern = re.compile(rf"(<!-- begin:{name} -->\n).*?(\n<!-- end:{name} -->)", re.S)
        if not pattern.search(text):
            raise SystemExit(f"docs/robots.md has no block {name}")
        text = pattern.sub(lambda m, body=body: m.group(1) + body + m.group(2), text)
    with atomic_path(path, suffix=".tmp.md") as tmp:
        Path(tmp).write_text(text, encoding="utf-8")
    print(f"updated {path}")


if __name__ == "__main__":
    sys.exit(main())
