"""The frozen-gains ablation: a tuned supervisor's gains held at their time-average.

It separates "more knobs" from "adaptation". On each scenario, the tuned
supervisor runs once; its gains per task axis ``i`` are averaged over the run,

    Kp_i = (1/N) sum_k Kp_i(t_k),    Kd_i = (1/N) sum_k Kd_i(t_k)

(1/s^2, 1/s; the ``N`` samples the run computed, fewer if it diverged), and
CIK runs the same scenario with those constant gains. The frozen controller
has the same tuned knobs as the supervisor and no adaptation: if it scores as
well, the supervisor's edge is its tuned gain level, not its adaptation.

Example
-------
>>> from afstik.tuning.scenarios import scenario_set
>>> sc = scenario_set("train", "planar2", quick=True)[:1]
>>> (f,) = frozen_fields({"method": "rrbsi-afstik"}, sc)
>>> f["method"], len(f["kp"]), round(f["kp"][0], 6)
('cik', 2, 500.5)
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from afstik.studies.batch import run_batch
from afstik.tuning.spaces import scenario_fields

__all__ = ["frozen_fields", "frozen_runs"]


def frozen_fields(params: dict, scenarios: list) -> list:
    """Per scenario: CIK fields whose ``kp``, ``kd`` are the supervisor's time-averages.

    ``params``: tuned settings of a fuzzy method (with ``method``);
    ``scenarios``: TunedScenario. One run per scenario with its time series.
    """
    fields_ = scenario_fields(params)
    res = run_batch([replace(s.scenario, **fields_) for s in scenarios], timeseries=True)
    out = []
    for r in res.results or []:
        kp = np.mean(np.asarray(r.kp, dtype=float), axis=0)
        kd = np.mean(np.asarray(r.kd, dtype=float), axis=0)
        out.append({"method": "cik", "kp": tuple(float(v) for v in kp),
                    "kd": tuple(float(v) for v in kd)})  # fmt: skip
    return out


def frozen_runs(params: dict, scenarios: list) -> list:
    """The batch scenarios of the ablation: each scenario with its own frozen CIK gains."""
    return [replace(s.scenario, **f) for s, f in zip(scenarios, frozen_fields(params, scenarios),
                                                     strict=True)]  # fmt: skip
