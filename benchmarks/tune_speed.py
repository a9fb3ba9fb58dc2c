"""Wall time of ``afstik tune``: ``python benchmarks/tune_speed.py [--quick-only] [--robot R]``.

Runs the real CLI in a subprocess (as a user does, warm numba cache: one
untimed ``--quick --budget 1`` run first compiles the kernels), into fresh
temporary folders:

* ``afstik tune --quick --method all`` (target: at most 2 minutes on 2 cores);
* ``afstik tune --method all`` (the default budget; target: at most 20 minutes).

``--robot`` may be repeated (``--robot planar2 --robot planar3``); ``--keep DIR``
writes the default-budget runs into ``DIR/ROBOT``, so that the study of
``docs/tuning.md`` and its timing are one run.

Prints a Markdown table and writes ``benchmarks/results/tune_speed.json``. The
machine's load changes the numbers; the lead regenerates them on a quiet
machine with this command.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"


def _tune(args: list[str], out: Path | None = None) -> float:
    env = {**os.environ, "PYTHONPATH": str(SRC) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "afstik.cli", "tune", *args, "--out", str(out or d)],
                       env=env, check=True, capture_output=True)  # fmt: skip
        return time.perf_counter() - t0


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick-only", action="store_true", help="skip the default-budget run")
    p.add_argument("--robot", action="append", help="planar2 (default) or planar3; repeatable")
    p.add_argument("--keep", metavar="DIR", type=Path,
                   help="write the default-budget runs to DIR/ROBOT (the study) instead of a "
                        "temporary folder; DIR/ROBOT must not hold another tune")  # fmt: skip
    a = p.parse_args()
    robots = a.robot or ["planar2"]
    _tune(["--quick", "--budget", "1", "--method", "all", "--robot", robots[0]])  # compile
    rows = []
    for robot in robots:
        cases = {"afstik tune --quick --method all": (["--quick"], 120.0, None)}
        if not a.quick_only:
            keep = a.keep / robot if a.keep else None
            cases["afstik tune --method all"] = ([], 1200.0, keep)
        for name, (extra, target, out) in cases.items():
            load = os.getloadavg()[0]
            wall = _tune([*extra, "--method", "all", "--robot", robot], out)
            rows.append({"command": f"{name} --robot {robot}", "wall_s": wall,
                         "target_s": target, "load_average_1min": round(load, 2)})  # fmt: skip
            print(f"{name} --robot {robot}: {wall:.1f} s", flush=True)
    print("| command | wall (s) | target (s) | load average |\n|---|---|---|---|")
    for r in rows:
        print(f"| `{r['command']}` | {r['wall_s']:.1f} | {r['target_s']:.0f} | "
              f"{r['load_average_1min']:.1f} |")  # fmt: skip
    doc = {
        "cpu_count": os.cpu_count(),
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "rows": rows,
    }
    out = ROOT / "benchmarks" / "results" / "tune_speed.json"
    out.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
