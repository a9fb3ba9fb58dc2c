"""Per-step cost of a closed-loop run on the Panda, beside the planar arm, in one process.

    python benchmarks/panda_step.py [--steps 3000] [--repeat 7]

Also run as section 6 of ``benchmarks/run.py``.

For each robot and method, the time of :func:`afstik.simulate` divided by its
number of samples (the best of ``--repeat`` runs), and the time of one
kinematics call ``evaluate(q, qd) -> (x, J, Jdot)`` alone. The planar arm runs
the paper's figure-eight; the URDF robots the default 3-D figure-eight of
``afstik run`` from their reference posture, with joint limits enforced.
Needs the ``afstik[robots]`` extra.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from afstik.controllers import make_controller
from afstik.experiments import EXPERIMENTS
from afstik.kinematics.urdf import load_robot
from afstik.limits import JointLimits
from afstik.simulator import simulate

N_EVAL = 2000  # kinematics calls per timing


def _best(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def cases():
    """(label, kinematics, trajectory, q0, limits) of each benchmarked set-up."""
    from afstik.paths3d import path_for_robot

    exp = EXPERIMENTS["planar2"]
    arm = exp.kinematics()
    yield "planar2 (x, y)", arm, exp.path(), np.array(exp.q0), None
    for name, task in (("panda", "position"), ("panda", "pose"), ("ur5", "pose")):
        robot = load_robot(name, task=task)
        traj = path_for_robot(robot, robot.q_ref, "figure-eight")
        label = f"{name} ({', '.join(robot.axes)})"
        yield label, robot, traj, robot.q_ref, JointLimits.from_robot(robot)


def measure(steps: int = 3000, repeat: int = 7, methods=("cik", "rrbsi-afstik", "afstik")):
    """Per-step costs (s): ``(header, rows)`` with one row per robot set-up.

    Each row: label, joints, one kinematics ``evaluate`` call, then one column
    per method (readable path, ``backend="python"``, so that the planar and
    URDF rows compare like with like).
    """
    methods = list(methods)
    dt = 1e-3
    duration = steps * dt
    rows, timers = [], []  # timers: (row, column, callable, divisor)
    for label, kin, traj, q0, limits in cases():
        qd = 0.1 * np.random.default_rng(0).standard_normal(kin.n_joints)
        r = len(rows)
        rows.append([label, kin.n_joints] + [float("inf")] * (1 + len(methods)))

        def evaluate(kin=kin, q0=q0, qd=qd):
            for _ in range(N_EVAL):
                kin.evaluate(q0, qd)

        timers.append((r, 2, evaluate, N_EVAL))
        for j, method in enumerate(methods):
            ctrl = make_controller(method, kin)

            def run(ctrl=ctrl, traj=traj, q0=q0, limits=limits):
                res = simulate(
                    ctrl, traj, q0, dt=dt, duration=duration, limits=limits, backend="python"
                )
                assert res.status == "ok", res.reason

            timers.append((r, 3 + j, run, steps + 1))
    # Interleave the cases round by round and keep each one's best round, so
    # that load from other processes does not favour one robot over another.
    for _ in range(repeat):
        for r, c, fn, div in timers:
            rows[r][c] = min(rows[r][c], _best(fn, 1) / div)
    header = ["robot (task axes)", "joints", "kinematics evaluate"] + methods
    return header, rows


def markdown(header, rows) -> str:
    """The table of :func:`measure` in microseconds per step."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        cells = [row[0], str(row[1]), f"{row[2] * 1e6:.1f}"] + [f"{v * 1e6:.0f}" for v in row[3:]]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--methods", default="cik,rrbsi-afstik,afstik")
    a = ap.parse_args(argv)
    header, rows = measure(a.steps, a.repeat, a.methods.split(","))
    print(
        f"python {platform.python_version()}, numpy {np.__version__}, {a.steps} steps, "
        f"best of {a.repeat} interleaved rounds; microseconds per step (readable path)"
    )
    print()
    print(markdown(header, rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
