"""Cost of actuator limits and delay in the compiled loop: ``python benchmarks/plant_limits.py``.

Times one compiled run (``simulate(..., backend="fast")``, rrbsi-afstik on
the paper's 80 s figure-eight at 1 kHz) side by side in one process: without
limits, with finite velocity and acceleration limits, with a 2-sample delay
(5 samples make this run diverge early), and with both. Prints the medians
and the ratios to the run without limits as a Markdown table. The numbers
depend on the machine; the ratios are what to compare.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
if (SRC / "afstik").is_dir():  # benchmark this checkout
    sys.path.insert(0, str(SRC))

import numpy as np  # noqa: E402

import afstik  # noqa: E402
from afstik.sim.actuators import ActuatorLimits  # noqa: E402


def _run(kw: dict) -> None:
    arm = afstik.planar2()
    ctrl = afstik.make_controller("rrbsi-afstik", arm)
    kw = dict(kw)
    if "limits" in kw:
        kw["actuators"] = ActuatorLimits.from_values(*kw.pop("limits"), n_joints=2)
    afstik.simulate(ctrl, afstik.FigureEight(), [0.0, 0.9 * np.pi], backend="fast", **kw)


def main(repeat: int = 7) -> None:
    cases = {
        "no limits": {},
        "qd <= 2 rad/s, qdd <= 20 rad/s^2": {"limits": (2.0, 20.0)},
        "delay 2 samples": {"delay_steps": 2},
        "both": {"limits": (2.0, 20.0), "delay_steps": 2},
    }
    times = {name: [] for name in cases}
    for kw in cases.values():  # compile and warm up
        _run(kw)
    for _ in range(repeat):  # interleaved, so load changes hit every case alike
        for name, kw in cases.items():
            t0 = time.perf_counter()
            _run(kw)
            times[name].append(time.perf_counter() - t0)
    base = float(np.median(times["no limits"]))
    print("| plant | median (ms per 80 s run) | ratio to no limits |")
    print("|---|---|---|")
    for name, ts in times.items():
        med = float(np.median(ts))
        print(f"| {name} | {1e3 * med:.1f} | {med / base:.2f} |")


if __name__ == "__main__":
    main()
