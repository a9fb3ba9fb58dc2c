"""tools/tuning_adaptation.py: supervisor against its frozen gains on the same scenarios."""

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from afstik.studies.batch import run_batch
from afstik.tuning.ablation import settle_time
from afstik.tuning.objective import Objective, evaluate_runs
from afstik.tuning.scenarios import scenario_set
from afstik.tuning.spaces import scenario_fields, space_for

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def tool(load_tool):
    return load_tool("tuning_adaptation")


def _folder(tmp_path, best: dict, aggregate: str = "mean") -> Path:
    settings = {"robot": "planar2", "seed": 0, "quick": True, "objective": "iae",
                "aggregate": aggregate}  # fmt: skip
    (tmp_path / "tuning.json").write_text(json.dumps({"settings": settings, "best": best}))
    return tmp_path


def _fuzzy(**changes) -> dict:
    s = space_for("rrbsi-afstik")
    p = {"method": "rrbsi-afstik", **s.decode(s.default_u())}
    return {**p, **changes}


def test_the_frozen_gains_are_scored_on_the_tunes_own_scenarios_and_objective(tool, tmp_path):
    p = _fuzzy(e_range=0.01, e_dot_range=0.1)
    cik = {"method": "cik", "kp": 450.0, "kd": 450.0}
    (row,) = tool.rows(_folder(tmp_path, {"cik": cik, "w": p}, "cvar:0.4"))
    _, _, arm, fuzzy, cik_value, frozen, n_ok, n, latest, lo, hi = row
    train = scenario_set("train", "planar2", 0, True)
    obj = Objective(train, "iae", aggregate="cvar:0.4")
    assert arm == "w" and n == len(train)
    assert fuzzy == obj.evaluate(p).value and cik_value == obj.evaluate(cik).value
    # the ablation, computed here: each scenario with the mean of its own supervisor gains
    fields = scenario_fields(p)
    res = run_batch([replace(t.scenario, **fields) for t in train], timeseries=True)
    runs = []
    for t, r in zip(train, res.results, strict=True):
        kp, kd = (tuple(np.mean(g, axis=0).tolist()) for g in (r.kp, r.kd))
        runs.append(replace(t.scenario, method="cik", kp=kp, kd=kd))
    assert frozen == evaluate_runs(runs, obj.metric, obj.ref, how="cvar:0.4").value
    assert lo == min(float(r.kp.min()) for r in res.results)


def test_an_adapting_supervisor_differs_from_its_frozen_gains(tool, tmp_path):
    narrow = _fuzzy(e_range=1e-3, e_dot_range=1e-2, output="absolute")
    (row,) = tool.rows(_folder(tmp_path, {"n": narrow}))
    fuzzy, frozen, lo, hi = row[3], row[5], row[9], row[10]
    assert hi / lo > 10 and abs(fuzzy / frozen - 1) > 1e-3


def test_settled_means_settled_within_the_band():
    t = np.linspace(0.0, 80.0, 80_001)
    assert settle_time(t, np.where(t < 0.5, 3.0, 2.0)) == pytest.approx(0.5)
    assert settle_time(t, np.where(t < 79.9, 3.0, 2.0)) is None  # not "settled after 79.9 s"
    assert settle_time(t, 2.0 + 0.05 * np.sin(t)) is None  # 2.5 % swings: never in a 1 % band
    assert settle_time(t, 2.0 + 0.005 * np.sin(t)) == 0.0  # always within 1 %
