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
>>> f["method"], len(f["kp"]), round(f["kp"][0])
('cik', 2, 500)
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from afstik.studies.batch import run_batch
from afstik.tuning.spaces import scenario_fields

__all__ = [
    "frozen_fields",
    "frozen_runs",
    "gain_series",
    "settle_time",
    "SETTLE_TOL",
    "SETTLE_TAIL",
]

#: Band of [`settle_time`][afstik.tuning.ablation.settle_time]: within 1 % of the settled value.
SETTLE_TOL = 0.01
#: Share of the run at its end whose mean is the settled value, and that must stay in the band.
SETTLE_TAIL = 0.1


def gain_series(params: dict, scenarios: list) -> list:
    """The [`SimulationResult`][afstik.sim.result.SimulationResult] of ``params`` on each
    scenario."""
    fields_ = scenario_fields(params)
    res = run_batch([replace(s.scenario, **fields_) for s in scenarios], timeseries=True)
    return list(res.results or [])


def settle_time(t, k, tol: float = SETTLE_TOL, tail: float = SETTLE_TAIL) -> float | None:
    """When ``k`` settles within the band ``|k - k_s| <= tol |k_s|``; None if it never does.

    ``k_s`` is the mean of ``k`` over the last ``tail`` of the run. The settle
    time is the first sample time after which ``k`` stays in the band to the
    end. A gain that is outside the band anywhere in the last ``tail`` of the
    run has not settled (None): a gain "settled" after 79.9 of 80 s is not.

    >>> t = np.linspace(0.0, 10.0, 1001)
    >>> settle_time(t, np.where(t < 2.0, 5.0, 1.0))
    2.0
    >>> settle_time(t, np.sin(t)) is None
    True
    """
    t = np.asarray(t, dtype=float)
    k = np.asarray(k, dtype=float)
    start = t[0] + (1.0 - tail) * (t[-1] - t[0])
    ks = float(np.mean(k[t >= start]))
    out = np.nonzero(np.abs(k - ks) > tol * abs(ks))[0]
    if out.size == 0:
        return float(t[0])
    if out[-1] + 1 >= t.size or t[out[-1] + 1] > start:
        return None
    return float(t[out[-1] + 1])


def frozen_fields(params: dict, scenarios: list, series: list | None = None) -> list:
    """Per scenario: CIK fields whose ``kp``, ``kd`` are the supervisor's time-averages.

    ``params``: tuned settings of a fuzzy method (with ``method``);
    ``scenarios``: TunedScenario; ``series``: [`gain_series`][afstik.tuning.ablation.gain_series] of
    them if already run (else run here, one run per scenario with its time series).
    """
    out = []
    for r in gain_series(params, scenarios) if series is None else series:
        kp = np.mean(np.asarray(r.kp, dtype=float), axis=0)
        kd = np.mean(np.asarray(r.kd, dtype=float), axis=0)
        out.append({"method": "cik", "kp": tuple(float(v) for v in kp),
                    "kd": tuple(float(v) for v in kd)})  # fmt: skip
    return out


def frozen_runs(params: dict, scenarios: list, series: list | None = None) -> list:
    """The batch scenarios of the ablation: each scenario with its own frozen CIK gains."""
    fz = frozen_fields(params, scenarios, series)
    return [replace(s.scenario, **f) for s, f in zip(scenarios, fz, strict=True)]
