"""Does gain adaptation pay? Each tuned supervisor against its own gains frozen, same scenarios.

    python tools/tuning_adaptation.py DIR [DIR ...]

For each ``afstik tune`` folder DIR and each tuned fuzzy arm, on the tune's
own training scenarios (the same seed, set and size) and its own objective
(metric, aggregate, references; 1 = untuned CIK on a nominal scenario):

* the tuned supervisor;
* tuned CIK (the best fixed gains CMA-ES found with the same budget);
* the frozen-gains ablation (:mod:`afstik.tuning.ablation`): on each scenario,
  CIK with the supervisor's gains held at their time-average on that scenario:
  the same tuned knobs, no adaptation.

The check is ``tuned supervisor < frozen``: adaptation pays on the training
objective only if the supervisor beats its own averaged gains. It can fail
either way. The table also gives, over the training scenarios, in how many
the supervisor's gains settled (within 1 % of their mean over the last 10 %
of the run, and stayed there for at least that last 10 %: see
:func:`afstik.tuning.ablation.settle_time`) and the latest such settle time,
and the range of Kp visited (1/s^2).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from afstik.tuning.ablation import SETTLE_TAIL, SETTLE_TOL, frozen_runs, gain_series, settle_time
from afstik.tuning.objective import Objective, evaluate_runs
from afstik.tuning.scenarios import scenario_set

HEADER = (
    "| robot | seed | arm | objective: tuned supervisor | tuned cik | frozen gains "
    "| supervisor / frozen | gains settled (scenarios) | latest settle (s) | kp visited |"
)


def _settled(series: list) -> tuple:
    """``(settled scenarios, total, latest settle time or None)`` over every axis of Kp and Kd."""
    times, n_ok = [], 0
    for r in series:
        ts = [settle_time(r.t, g[:, i]) for g in (r.kp, r.kd) for i in range(g.shape[1])]
        if all(x is not None for x in ts):
            n_ok += 1
            times.append(max(ts))
    return n_ok, len(series), (max(times) if times else None)


def rows(folder: Path) -> list:
    from afstik.files.tune import read_tuning_json

    doc = read_tuning_json(folder / "tuning.json", need=("best",))  # checked: damage is one line
    s = doc["settings"]
    robot = s["robot"]
    train = scenario_set("train", robot, seed=s["seed"], quick=s.get("quick", False))
    obj = Objective(train, s["objective"], aggregate=s.get("aggregate", "mean"))
    cik = obj.evaluate(doc["best"]["cik"]).value if "cik" in doc["best"] else float("nan")
    out = []
    for arm, params in doc["best"].items():
        if "levels" not in params:
            continue
        series = gain_series(params, train)
        fuzzy = obj.evaluate(params).value
        runs = frozen_runs(params, train, series)
        frozen = evaluate_runs(runs, obj.metric, obj.ref, how=obj.aggregate).value
        n_ok, n, latest = _settled(series)
        lo = min(float(np.min(r.kp)) for r in series)
        hi = max(float(np.max(r.kp)) for r in series)
        out.append((robot, s["seed"], arm, fuzzy, cik, frozen, n_ok, n, latest, lo, hi))
    return out


def main(argv: list) -> int:
    from afstik.errors import InputError

    try:
        return _main(argv)
    except InputError as exc:  # a damaged file: one line, as the CLI prints it
        print(f"tuning_adaptation: {exc}", file=sys.stderr)
        return 2


def _main(argv: list) -> int:
    if not argv:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    print(HEADER)
    print("|---|---|---|---|---|---|---|---|---|---|")
    ratios: dict = {}
    for d in argv:
        for r in rows(Path(d)):
            robot, seed, arm, fz, cik, frozen, n_ok, n, latest, lo, hi = r
            when = "-" if latest is None else f"{latest:.3g}"
            print(f"| {robot} | {seed} | {arm} | {fz:.4g} | {cik:.4g} | {frozen:.4g} | "
                  f"{fz / frozen:.3g} | {n_ok}/{n} | {when} | {lo:.4g} to {hi:.4g} |")  # fmt: skip
            ratios.setdefault(robot, []).append(fz / frozen)
    print()
    print(f"Settled: within {SETTLE_TOL:.0%} of the mean over the last {SETTLE_TAIL:.0%} of "
          "the run, and in that band for at least that last part.")  # fmt: skip
    for robot, v in ratios.items():
        v = np.sort(v)
        print(
            f"- {robot}: tuned supervisor / its frozen gains on the training objective, over "
            f"{v.size} tunes: median {np.median(v):.3g}, {v[0]:.3g} to {v[-1]:.3g}; "
            f"adaptation paid (below 1) in {int(np.sum(v < 1))}."
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
