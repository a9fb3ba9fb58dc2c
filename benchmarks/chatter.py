"""The fuzzy supervisor's chatter under noise and its filters: ``python benchmarks/chatter.py``.

Runs CIK, the paper's RRBSI-AFSTIK and RRBSI-AFSTIK with its filters on
(``tau_in``, ``tau_gain``; [`afstik.controllers.fuzzy`][afstik.controllers.fuzzy]):

* on the planar arms, the robustness study's measurement-noise scenarios
  ``p2-noise`` (circle, 1 mm noise on x_e) and ``p3-noise`` (butterfly,
  1 mm / 1 mrad), metrics after their 1 s transient;
* on the Panda on MuJoCo, the figure-eight for 6 s with 2 N m joint-torque
  noise (seed 7), as ``afstik run --robot panda --plant mujoco --torque-noise 2
  --seed 7 --duration 6``, metrics after 2 s.

Each row: RMS of the true error after the transient per axis, and the chatter
of kp after the same transient: its standard deviation and its total
variation per second (``afstik.sim.metrics.gain_metrics``). Prints a Markdown
table (docs/robustness.md carries it).

The filter constants are fixed by a rule stated before any run, not tuned on
these runs: ``tau_in = tau_gain = 10 dt`` (10 ms at the 1 ms step). The noise
is white per sample, so a first-order low-pass of time constant ``10 dt``
cuts its variance about ``2 tau / dt = 20`` times, and 10 ms is two orders of
magnitude below the paths' periods (6 s and more), so the schedule keeps up
with the path.
"""

from __future__ import annotations

import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
if (SRC / "afstik").is_dir():  # run this checkout
    sys.path.insert(0, str(SRC))

import numpy as np  # noqa: E402

DT = 1e-3
#: The rule: ten control periods for both filters (see the module docstring).
TAU = 10 * DT
ARMS = (
    ("cik", "cik", {}),
    ("rrbsi-afstik", "rrbsi-afstik (paper, unfiltered)", {}),
    ("rrbsi-afstik", f"rrbsi-afstik, tau_in = tau_gain = {TAU * 1e3:g} ms",
     {"tau_in": TAU, "tau_gain": TAU}),
)  # fmt: skip


def _row(where: str, label: str, res, transient: float) -> list[str]:
    m = res.metrics(transient=transient)
    axes = list(res.axes)
    unit = [1e3] * len(axes)  # m to mm (rad to mrad for phi)

    def cells(key, scale=None, fmt="{:.3g}"):
        vals = [m[key][a] * (scale[i] if scale else 1.0) for i, a in enumerate(axes)]
        return " / ".join(fmt.format(v) for v in vals)

    return [where, label, res.status, cells("rms_after_transient", unit), cells("kp_sd"),
            cells("kp_tv_per_s", fmt="{:.4g}")]  # fmt: skip


def planar_rows() -> list[list[str]]:
    from afstik.studies.robustness import run_scenario_method
    from afstik.studies.scenarios import SCENARIOS

    rows = []
    for name in ("p2-noise", "p3-noise"):
        sc = SCENARIOS[name]
        for method, label, opts in ARMS:
            res, _ = run_scenario_method(sc, method, dt=DT, options=opts)
            axes = "/".join(res.axes)
            rows.append(_row(f"{name} ({axes}, after {sc.transient:g} s)", label, res,
                             sc.transient))  # fmt: skip
    return rows


def panda_rows() -> list[list[str]]:
    from afstik.sim.simulator import simulate
    from afstik.spec.build import build_run
    from afstik.spec.run import RunSpec

    rows = []
    for method, label, opts in ARMS:
        spec = RunSpec(robot="panda", plant="mujoco", method=method, torque_noise=2.0,
                       uncertainty={"seed": 7}, duration=6.0, dt=DT, **opts)  # fmt: skip
        run = build_run(spec)
        with np.errstate(all="ignore"):
            res = simulate(run.controller, run.trajectory, run.q0, **run.simulate_kwargs())
        rows.append(_row("Panda, MuJoCo, 2 N m torque noise (x/y/z, after 2 s)", label, res, 2.0))
    return rows


def table(rows: list[list[str]]) -> str:
    head = ["case", "method", "status", "RMS error after transient (mm; mrad for phi)",
            "kp sd (1/s²)", "kp TV/s (1/s³)"]  # fmt: skip
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def main() -> None:
    print(table(planar_rows() + panda_rows()))


if __name__ == "__main__":
    main()
