"""The compiled step in your own loop, measured as a real-time loop sees it.

    python benchmarks/step_latency.py [--calls 1000000] [--methods cik,rrbsi-afstik]
                                      [--out benchmarks/results/step_latency.md]

For each method on the Panda (position task, the default figure-eight of
``afstik run`` from the reference posture, dt = 1 ms), with the DLS inverse and
with the constrained step (``ConstrainedStep`` with the Panda's position and
velocity limits, DAQP included), a closed loop of
``--calls`` steps of ``make_controller(method, robot, backend="fast").step(...,
out=qdd)`` with the state integrated by the zero-order hold, as a ros2_control
``update()`` would call it. Every call is timed alone with
``time.perf_counter_ns`` around it, and the distribution is printed: median,
p99, p99.9 and the maximum, in microseconds. The loop's first 1,000 calls are
a warm-up and are not counted. Beside each, Pinocchio's
``computeJointJacobiansTimeVariation`` (the one Pinocchio call inside the
step) timed the same way, the floor of the step.

Allocations per call, counted two ways over the counted calls:

* numba's runtime statistics (``NUMBA_NRT_STATS=1``, set by this script before
  numba loads): allocations made by compiled code;
* tracemalloc: the peak of Python's traced heap above its level before the
  loop (the integration writes into preallocated arrays, so what shows is
  the step's own). 0 bytes means no call reached Python's allocator.

The maximum and p99.9 depend on what else the machine runs (these are shared
2-core machines): the result prints the load average beside them.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
import tracemalloc

os.environ.setdefault("NUMBA_NRT_STATS", "1")  # before numba is imported

import numpy as np  # noqa: E402

WARMUP = 1000
DT = 1e-3


def _setup(method: str, steps: int, inverse: str = "dls"):
    from afstik.constraints import ConstrainedStep
    from afstik.constraints.binding import run_limits
    from afstik.controllers import make_controller
    from afstik.kinematics.urdf import load_robot
    from afstik.paths.spatial import path_for_robot
    from afstik.sim.limits import JointLimits

    robot = load_robot("panda", task="position")
    traj = path_for_robot(robot, robot.q_ref, "figure-eight")
    period = min(steps, 20_000)  # the path's samples, repeated (its period is longer)
    x_d, xd_d, xdd_d = (np.ascontiguousarray(a) for a in traj.evaluate(np.arange(period) * DT))
    inv: object = inverse
    if inverse == "qp":
        limits = JointLimits.from_robot(robot, "enforce")
        inv = ConstrainedStep(run_limits(robot.n_joints, joint_limits=limits))
    step = make_controller(method, robot, inv, backend="fast")
    return robot, step, (x_d, xd_d, xdd_d)


def _loop(step, robot, path, calls: int, *, pinocchio_only: bool = False):
    """Per-call nanoseconds of ``calls`` closed-loop steps (after ``WARMUP``), and the peak."""
    import pinocchio as pin

    x_d, xd_d, xdd_d = path
    period = x_d.shape[0]
    q, qd = robot.q_ref.copy(), np.zeros(robot.n_joints)
    qdd, tmp = np.zeros(robot.n_joints), np.zeros(robot.n_joints)
    model, data = robot.model, robot.model.createData()
    jjtv = pin.computeJointJacobiansTimeVariation
    ns = np.empty(calls, dtype=np.int64)
    clock = time.perf_counter_ns
    traced = tracemalloc.is_tracing()
    base = 0
    for k in range(WARMUP + calls):
        if k == WARMUP and traced:
            tracemalloc.reset_peak()
            base = tracemalloc.get_traced_memory()[0]
        i = k % period
        t0 = clock()
        if pinocchio_only:
            jjtv(model, data, q, qd)
        else:
            step.step(q, qd, x_d[i], xd_d[i], xdd_d[i], DT, out=qdd)
        t1 = clock()
        if k >= WARMUP:
            ns[k - WARMUP] = t1 - t0
        # zero-order hold, in place: q += dt qd + dt^2/2 qdd; qd += dt qdd
        np.multiply(qdd, 0.5 * DT * DT, out=tmp)
        q += tmp
        np.multiply(qd, DT, out=tmp)
        q += tmp
        np.multiply(qdd, DT, out=tmp)
        qd += tmp
    peak = tracemalloc.get_traced_memory()[1] - base if traced else None
    return ns, peak


def _row(label: str, ns: np.ndarray) -> dict:
    us = ns / 1e3
    return {
        "case": label,
        "calls": int(us.size),
        "median": float(np.median(us)),
        "p99": float(np.percentile(us, 99)),
        "p99.9": float(np.percentile(us, 99.9)),
        "max": float(us.max()),
    }


def measure(calls: int, methods: list[str]) -> tuple[list[dict], list[dict]]:
    """Latency rows and allocation rows for each method (and Pinocchio's call)."""
    from numba.core.runtime import rtsys

    latency, allocs = [], []
    robot, _, path = _setup("cik", calls)
    ns, _ = _loop(None, robot, path, calls, pinocchio_only=True)
    latency.append(_row("Pinocchio computeJointJacobiansTimeVariation alone", ns))
    for method, inverse in ((m, inv) for inv in ("dls", "qp") for m in methods):
        robot, step, path = _setup(method, calls, inverse)
        ns, _ = _loop(step, robot, path, calls)
        latency.append(_row(f"{method}, {inverse}: FastStep.step(..., out=qdd)", ns))
        # allocations: a second loop, traced (tracemalloc slows every allocation,
        # so its times are not the ones reported)
        n_alloc = min(calls, 100_000)
        before = rtsys.get_allocation_stats()
        tracemalloc.start()
        _, peak = _loop(step, robot, path, n_alloc)
        tracemalloc.stop()
        after = rtsys.get_allocation_stats()
        allocs.append(
            {
                "case": f"{method}, {inverse}",
                "calls": n_alloc + WARMUP,
                "nrt_allocs_per_call": (after.alloc - before.alloc) / (n_alloc + WARMUP),
                "python_heap_peak_bytes": peak,
            }
        )
    return latency, allocs


def table(latency: list[dict], allocs: list[dict]) -> str:
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    when = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    lines = [
        f"`python benchmarks/step_latency.py --calls {latency[0]['calls']}` "
        f"({when}; {platform.machine()}, {os.cpu_count()} cores, load average "
        f"{load[0]:.1f} at the end; Python {platform.python_version()}):",
        "",
        "| call (Panda, position task, dt = 1 ms) | calls | median µs | p99 µs | p99.9 µs "
        "| max µs |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for r in latency:
        lines.append(
            f"| {r['case']} | {r['calls']:,} | {r['median']:.2f} | {r['p99']:.2f} | "
            f"{r['p99.9']:.2f} | {r['max']:.1f} |"
        )
    lines += [
        "",
        "| method, inverse | calls traced | compiled-code allocations per call (numba NRT) | "
        "Python heap above its level before the loop |",
        "|---|---:|---:|---:|",
    ]
    for r in allocs:
        lines.append(
            f"| {r['case']} | {r['calls']:,} | {r['nrt_allocs_per_call']:g} | "
            f"{r['python_heap_peak_bytes']} bytes |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--calls", type=int, default=1_000_000)
    parser.add_argument("--methods", default="cik,rrbsi-afstik")
    parser.add_argument("--out", help="also write the tables to this Markdown file")
    args = parser.parse_args(argv)
    if args.calls < 1:
        parser.error(f"--calls: got {args.calls}; allowed: a whole number >= 1")
    text = table(*measure(args.calls, args.methods.split(",")))
    print(text, end="")
    if args.out:
        sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "src"))
        from afstik.io import write_text

        write_text(args.out, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
