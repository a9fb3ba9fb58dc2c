"""Does gain adaptation pay? The tuned fuzzy supervisors against their own gains held fixed.

    python tools/tuning_adaptation.py DIR [DIR ...]

For each ``afstik tune --method all`` folder DIR and each tuned fuzzy method:
run the supervisor on the paper experiment (as ``afstik run --config
DIR/best_<method>.toml``) and read its gains; then score, on the tune's own
training objective (1 = untuned CIK):

* the tuned supervisor;
* tuned CIK (the best fixed gains CMA-ES found with the same budget);
* CIK with the supervisor's final gains held fixed from the start
  (``kp``, ``kd`` averaged over x and y at the end of the paper run).

It prints one Markdown table row per folder and method, with the time after which the
supervisor's gains stay within 1 % of their final value (s) and the range of
Kp it visited (1/s^2). If the fuzzy objective beats tuned CIK but the
fixed-at-final gains do worse, the edge is a schedule in time (the start
transient), not adaptation along the path.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

import afstik
from afstik.controllers import make_controller
from afstik.studies.experiments import EXPERIMENTS
from afstik.tuning.objective import Objective
from afstik.tuning.scenarios import scenario_set
from afstik.tuning.spaces import FUZZY_METHODS, scenario_fields


def _settle_time(t: np.ndarray, k: np.ndarray, tol: float = 0.01) -> float:
    """First time after which ``k`` stays within ``tol`` (relative) of its last value."""
    final = k[-1]
    off = np.abs(k - final) > tol * max(abs(final), 1e-12)
    idx = np.nonzero(off)[0]
    return 0.0 if idx.size == 0 else float(t[min(idx[-1] + 1, t.size - 1)])


def rows(folder: Path) -> list:
    doc = json.loads((folder / "tuning.json").read_text())
    s = doc["settings"]
    robot = s["robot"]
    obj = Objective(scenario_set("train", robot, seed=s["seed"]), s["objective"])
    exp = EXPERIMENTS[robot]
    cik = obj.evaluate(doc["best"]["cik"]).value
    out = []
    for method in FUZZY_METHODS:
        if method not in doc["best"]:
            continue
        fields = scenario_fields(doc["best"][method])
        ctrl = make_controller(method, exp.kinematics(), supervisor=fields["supervisor"])
        res = afstik.simulate(ctrl, exp.path(), exp.q0)
        kp_end = float(np.mean(res.kp[-1]))
        kd_end = float(np.mean(res.kd[-1]))
        settle = max(_settle_time(res.t, res.kp[:, i]) for i in range(res.kp.shape[1]))
        fuzzy = obj.evaluate(doc["best"][method]).value
        fixed = obj.evaluate({"method": "cik", "kp": kp_end, "kd": kd_end}).value
        out.append((robot, s["seed"], method, fuzzy, cik, fixed, kp_end, kd_end, settle,
                    float(res.kp.min()), float(res.kp.max())))  # fmt: skip
    return out


def main(argv: list) -> int:
    if not argv:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    print("| robot | seed | method | objective: tuned fuzzy | tuned cik | cik at the fuzzy final"
          " gains | final kp, kd | gains settled after (s) | kp visited |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|")
    ratios: dict = {}
    for d in argv:
        for r in rows(Path(d)):
            robot, seed, method, fz, cik, fixed, kp, kd, settle, lo, hi = r
            print(f"| {robot} | {seed} | {method} | {fz:.4g} | {cik:.4g} | {fixed:.4g} | "
                  f"{kp:.4g}, {kd:.4g} | {settle:.3g} | {lo:.4g} to {hi:.4g} |")  # fmt: skip
            ratios.setdefault(robot, []).append(fz / cik)
    print()
    for robot, v in ratios.items():
        v = np.sort(v)
        print(
            f"- {robot}: tuned supervisor / tuned CIK on the training objective, over "
            f"{v.size} tunes (methods x seeds): median {np.median(v):.3g}, {v[0]:.3g} to "
            f"{v[-1]:.3g}; below 1 in {int(np.sum(v < 1))}."
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
