"""Batch-kernel throughput against another revision, side by side in one process.

Usage: ``python benchmarks/batch_throughput.py [--against REV] [--runs 1000] [--repeats 3]``

The kernel files of ``REV`` (default: the merge-base of ``HEAD`` and
``integrate``; ``src/afstik/fast/kernels.py``, ``pack.py``, ``batch_kernel.py`` and,
where the revision has them, ``step.py`` and ``records.py``)
are copied into a package of their own under /tmp and imported next to this
checkout's, so both kernels run in the same process on the same packed runs
(the benchmarks' batch: 1,000 planar2 runs, ``Scenario(q0=(0, 0.9 pi + 1e-4 i))``,
80 s at 1 ms, rrbsi-afstik, 8.0e7 robot steps). Calls alternate (old, new,
old, new, ...) so that both see the same machine load; reported per kernel:
the median wall time, robot-steps/s, CPU time per robot step per busy core
(``time.process_time`` over the call, which counts both numba threads, divided
by the steps) and the ratio old / new of each; and the largest difference of
the metrics between the two (they must agree to round-off).

Writes benchmarks/results/batch_throughput.md and .json. 1e7 robot-steps/s on
2 cores needs at most 200 ns of CPU per step per core with both cores busy.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from afstik.fast import batch_kernel as new_bk  # noqa: E402
from afstik.studies import batch as afb  # noqa: E402
from afstik.studies.batch import Scenario  # noqa: E402

FILES = ("kernels.py", "pack.py", "batch_kernel.py", "step.py", "records.py")
_MODS = "|".join(f.removesuffix(".py") for f in FILES)


def git(*args: str) -> str:
    return subprocess.run(
        ["git", "-C", str(ROOT), *args], check=True, capture_output=True, text=True
    ).stdout.strip()


def load_revision(rev: str):
    """Import the kernel files of ``rev`` as package ``afstik_rev_<sha>`` (under /tmp)."""
    sha = git("rev-parse", rev)
    name = f"afstik_rev_{sha[:10]}"
    pkg = Path("/tmp") / "afstik_batch_throughput" / name
    pkg.mkdir(parents=True, exist_ok=True)
    (pkg / "__init__.py").write_text("")
    have = set(git("ls-tree", "--name-only", sha, "src/afstik/fast/").split())
    for f in FILES:
        if f"src/afstik/fast/{f}" not in have:
            continue
        src = git("show", f"{sha}:src/afstik/fast/{f}")
        src = re.sub(rf"from afstik\.fast import ({_MODS})\b", rf"from {name} import \1", src)
        src = re.sub(rf"afstik\.fast\.({_MODS})\b", rf"{name}.\1", src)
        target = pkg / f
        if not target.exists() or target.read_text() != src + "\n":
            target.write_text(src + "\n")
    sys.path.insert(0, str(pkg.parent))
    return sha, importlib.import_module(f"{name}.batch_kernel")


def built_runs(runs: int):
    """The benchmarks' batch, built as afstik.studies.batch.run_batch builds it."""
    sc = [Scenario(q0=(0.0, 0.9 * np.pi + 1e-4 * i)) for i in range(runs)]
    built = [afb._build(s) for s in sc]
    c = built[0].controller
    key = (c.model.n_joints, c.model.n_axes, 0 if c.inverse.name == "exact" else 1)
    return built, key


def timed(fn):
    c0 = time.process_time()
    w0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - w0, time.process_time() - c0


def max_metric_diff(a: list, b: list) -> float:
    worst = 0.0
    for (sa, _ra, na, ma, _ca), (sb, _rb, nb, mb, _cb) in zip(a, b, strict=True):
        if sa != sb or na != nb:
            return float("inf")
        for name, axes in ma.items():
            for ax, v in axes.items():
                w = mb[name][ax]
                if np.isnan(v) and np.isnan(w):
                    continue
                worst = max(worst, abs(v - w) / max(1.0, abs(v)))
    return worst


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", default=None, help="revision to compare with")
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    args = ap.parse_args()
    rev = args.against or git("merge-base", "HEAD", "integrate")
    sha, old_bk = load_revision(rev)
    head = git("rev-parse", "HEAD")
    dirty = bool(git("status", "--porcelain", "--", "src/afstik/fast"))
    built, key = built_runs(args.runs)
    steps = sum(b.n_samples for b in built)
    kernels = {"old": old_bk, "new": new_bk}
    # warm-up: compile or load the cache, on a few runs
    for bk in kernels.values():
        bk.run_group(built[:4], key, 0.0, 1e-3)
    walls: dict = {k: [] for k in kernels}
    cpus: dict = {k: [] for k in kernels}
    outs: dict = {}
    for _ in range(args.repeats):
        for k, bk in kernels.items():
            outs[k], w, c = timed(lambda bk=bk: bk.run_group(built, key, 0.0, 1e-3))
            walls[k].append(w)
            cpus[k].append(c)
    diff = max_metric_diff(outs["old"], outs["new"])
    res: dict = {
        "against": sha,
        "head": head,
        "working_tree_modified": dirty,
        "runs": args.runs,
        "robot_steps": steps,
        "repeats": args.repeats,
        "load_average_at_end": list(os.getloadavg()),
        "numba_threads": int(os.environ.get("NUMBA_NUM_THREADS", os.cpu_count() or 1)),
        "max_rel_metric_diff": diff,
    }
    for k in kernels:
        w = float(np.median(walls[k]))
        c = float(np.median(cpus[k]))
        res[k] = {
            "wall_s": w,
            "cpu_s": c,
            "walls_s": walls[k],
            "cpus_s": cpus[k],
            "steps_per_s": steps / w,
            "cores_busy": c / w,
            "cpu_ns_per_step": c / steps * 1e9,
        }
    res["ratio_wall_old_over_new"] = res["old"]["wall_s"] / res["new"]["wall_s"]
    res["ratio_cpu_old_over_new"] = res["old"]["cpu_s"] / res["new"]["cpu_s"]
    res["projected_steps_per_s_2_cores"] = 2.0 / (res["new"]["cpu_ns_per_step"] * 1e-9)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "batch_throughput.json").write_text(json.dumps(res, indent=2) + "\n")
    lines = [
        "# Batch kernel throughput, side by side",
        "",
        f"`python benchmarks/batch_throughput.py --against {sha[:10]}` "
        f"(this checkout: {head[:10]}{' + uncommitted changes' if dirty else ''}); "
        f"{args.runs:,} planar2 runs (rrbsi-afstik, 80 s at 1 ms), {steps:,} robot steps, "
        f"{args.repeats} interleaved calls each, medians; load average at the end "
        + ", ".join(f"{v:.2f}" for v in res["load_average_at_end"])
        + ".",
        "",
        "| kernel | wall s | robot-steps/s | cores busy | CPU ns per step per core |",
        "|---|---|---|---|---|",
    ]
    for k, label in (("old", f"{sha[:10]} (against)"), ("new", "this checkout")):
        r = res[k]
        lines.append(
            f"| {label} | {r['wall_s']:.2f} | {r['steps_per_s']:.3g} | {r['cores_busy']:.2f} "
            f"| {r['cpu_ns_per_step']:.0f} |"
        )
    lines += [
        "",
        f"Ratio old / new: wall {res['ratio_wall_old_over_new']:.3f}, "
        f"CPU {res['ratio_cpu_old_over_new']:.3f}. Largest relative metric difference "
        f"between the two: {diff:.3g}.",
        "",
        f"Projected on 2 unshared cores from the CPU time per step: "
        f"{res['projected_steps_per_s_2_cores']:.3g} robot-steps/s "
        "(1e7 needs <= 200 ns of CPU per step per core).",
        "",
    ]
    (out / "batch_throughput.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
