"""What the distance rows cost: one Panda run with and without a scene, readable constrained step.

    python benchmarks/scene_rows.py [--duration 2.5] [--repeat 3]

The Panda's default figure-eight (dt = 1 ms, URDF joint limits enforced, CIK,
``inverse=ConstrainedStep``) with no scene, and with one ball in the hand's way
(the ball of ``tests/constraints/test_distance.py``) as a
[`DistanceLimit`][afstik.constraints.distance.DistanceLimit] on the 43 Panda
spheres. Prints, in microseconds of wall time, best of ``--repeat``: the whole
constrained step per sample (``solve_time_s``), ``DistanceLimit.rows`` alone at
the run's recorded states, and the number of active distance rows; then the
smallest distance with and without the scene. The rows run on the readable
step only (no compiled form yet), so ``simulate`` is told ``backend="python"``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from afstik import make_controller, simulate
from afstik.constraints import ConstrainedStep, DistanceLimit
from afstik.kinematics.urdf import load_robot
from afstik.paths.spatial import path_for_robot
from afstik.scene import Scene, Sphere

BALL = Sphere("ball", [0.2655, 0.2483, 0.6165], 0.03)


def _run(robot, path, scene, duration):
    extra = [] if scene is None else [DistanceLimit(robot, scene)]
    ctrl = make_controller("cik", robot, inverse=ConstrainedStep(extra=extra))
    return simulate(ctrl, path, robot.q_ref, duration=duration, backend="python")


def _rows_cost(robot, scene, res, repeat):
    lim = DistanceLimit(robot, scene)
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for q, qd in zip(res.q, res.qd, strict=True):
            lim.rows(q, qd, 1e-3)
        best = min(best, (time.perf_counter() - t0) / len(res.q))
    return best * 1e6, lim.min_distance["ball"]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=2.5)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    robot = load_robot("panda")
    path = path_for_robot(robot, robot.q_ref, "figure-eight")
    scene = Scene([BALL])
    cols = [
        "run",
        "constrained step (µs per sample, mean)",
        "active distance rows",
        "min distance (m)",
    ]
    print("| " + " | ".join(cols) + " |")
    print("|---|---|---|---|")
    for name, sc in (("no scene", None), ("ball", scene)):
        steps = [_run(robot, path, sc, args.duration) for _ in range(args.repeat)]
        mean = min(r.constraints["solve_time_s"]["mean"] for r in steps) * 1e6
        rows = steps[0].constraints["active_rows"].get("distance", 0)
        _, d_min = _rows_cost(robot, scene, steps[0], 1)
        print(f"| {name} | {mean:.0f} | {rows} | {d_min:.4f} |")
        if sc is not None:
            cost, _ = _rows_cost(robot, scene, steps[0], args.repeat)
            print(f"\n`DistanceLimit.rows` alone at the ball run's states: {cost:.0f} µs per call")


if __name__ == "__main__":
    main()
