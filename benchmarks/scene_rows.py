"""What the distance rows cost: one Panda run with and without a scene, readable and compiled.

    python benchmarks/scene_rows.py [--duration 2.5] [--repeat 3]

The Panda's default figure-eight (dt = 1 ms, URDF joint limits enforced, CIK,
``inverse=ConstrainedStep``) with no scene, with one ball in the hand's way (the
ball of ``tests/constraints/test_distance.py``), with four obstacles, one of
each shape, and with three of them plus self-collision (the 285 sphere pairs of
[`self_pairs`][afstik.scene.pairs.self_pairs]), as a
[`DistanceLimit`][afstik.constraints.distance.DistanceLimit] on the 43 Panda spheres;
each on the readable step (``backend="python"``) and on the
compiled one (``backend="fast"``, the rows of `afstik.fast.distance_rows`), side
by side in this process. Prints, in microseconds of wall time, best of
``--repeat``: the whole constrained step per sample (``solve_time_s``: the
kinematics, the rows, the solver and the records), its ratio to the compiled step
without a scene, the number of active distance rows and the smallest distance;
then ``DistanceLimit.rows`` alone at the ball run's states.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from afstik import make_controller, simulate
from afstik.constraints import ConstrainedStep, DistanceLimit
from afstik.kinematics.urdf import load_robot
from afstik.paths.spatial import path_for_robot
from afstik.scene import Box, Capsule, HalfSpace, Scene, Sphere

BALL = Sphere("ball", [0.2655, 0.2483, 0.6165], 0.03)


#: One obstacle of each shape (tests/fast/test_distance_rows.py's scene).
FOUR = [
    BALL,
    Capsule("pole", [0.3, -0.3, 0.0], [0.5, -0.2, 0.9], 0.04),
    Box("crate", [0.45, -0.2, 0.35], [0.05, 0.05, 0.1], [0.1, 0.2, 0.3]),
    HalfSpace("table", [0.0, 0.0, 1.0], 0.0),
]


def _run(robot, path, scene, duration, backend, own=False):
    extra = [] if scene is None else [DistanceLimit(robot, scene, self_collision=own)]
    ctrl = make_controller("cik", robot, inverse=ConstrainedStep(extra=extra))
    res = simulate(ctrl, path, robot.q_ref, duration=duration, backend=backend)
    assert res.meta["backend"] == backend
    return res


def _rows_cost(robot, scene, res, repeat):
    lim = DistanceLimit(robot, scene)
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for q, qd in zip(res.q, res.qd, strict=True):
            lim.rows(q, qd, 1e-3)
        best = min(best, (time.perf_counter() - t0) / len(res.q))
    return best * 1e6


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=2.5)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    robot = load_robot("panda")
    path = path_for_robot(robot, robot.q_ref, "figure-eight")
    cols = ["run", "step", "constrained step (µs per sample, mean)", "x compiled, no scene",
            "active distance rows", "min distance (m)"]  # fmt: skip
    print("| " + " | ".join(cols) + " |")
    print("|---|---|---:|---:|---:|---:|")
    base = None
    runs = (("no scene", None, False), ("ball", Scene([BALL]), False),
            ("four shapes", Scene(FOUR), False),
            ("three obstacles, self-collision", Scene(FOUR[:3]), True))  # fmt: skip
    for name, sc, own in runs:
        for backend, label in (("fast", "compiled"), ("python", "readable")):
            steps = [_run(robot, path, sc, args.duration, backend, own) for _ in range(args.repeat)]
            mean = min(r.constraints["solve_time_s"]["mean"] for r in steps) * 1e6
            base = mean if base is None else base
            c = steps[0].constraints
            rows = c["active_rows"].get("distance", 0)
            d = min(c["limits"][-1]["min_distance"].values()) if sc is not None else float("nan")
            print(f"| {name} | {label} | {mean:.1f} | {mean / base:.2f} | {rows} | {d:.4f} |")
    ball = _run(robot, path, Scene([BALL]), args.duration, "fast")
    cost = _rows_cost(robot, Scene([BALL]), ball, args.repeat)
    print(f"\n`DistanceLimit.rows` alone at the ball run's states: {cost:.0f} µs per call")


if __name__ == "__main__":
    main()
