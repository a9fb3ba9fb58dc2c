"""The objective: relative to untuned CIK, penalties instead of crashes."""

from dataclasses import replace

import numpy as np

from afstik.tuning.objective import PENALTY, Objective
from afstik.tuning.scenarios import scenario_set


def _obj(name="iae", classes=("nominal", "uncertainty")):
    sc = [s for s in scenario_set("train", "planar2", seed=0, quick=True) if s.cls in classes]
    return Objective(sc, name)


def test_untuned_cik_scores_one_on_nominal_scenarios():
    for name in ("iae", "rms", "itae"):
        ev = _obj(name, ("nominal",)).evaluate({"method": "cik", "kp": 450.0, "kd": 450.0})
        assert ev.status == "ok" and abs(ev.value - 1.0) < 1e-12


def test_references_are_finite_where_untuned_cik_diverges():
    sc = scenario_set("train", "planar2", seed=0, quick=True)
    delay = [replace(s, scenario=replace(s.scenario, delay_steps=6))
             for s in sc if s.cls == "delay"]  # fmt: skip
    obj = Objective(delay, "iae")
    assert obj.evaluate({"method": "cik", "kp": 450.0, "kd": 450.0}).status == "diverged"
    assert np.all(np.isfinite(obj.ref)) and np.all(obj.ref < 1.0)
    assert obj.evaluate({"method": "cik", "kp": 50.0, "kd": 15.0}).status == "ok"


def test_diverged_run_gets_the_penalty():
    ev = _obj().evaluate({"method": "cik", "kp": 1e9, "kd": 1.0})
    assert ev.status == "diverged"
    assert ev.value == PENALTY and ev.scores == (PENALTY, PENALTY)


def test_evaluate_many_keeps_order():
    obj = _obj()
    c = [{"method": "cik", "kp": k, "kd": 100.0} for k in (100.0, 1000.0)]
    assert [e.value for e in obj.evaluate_many(c)] == [obj.evaluate(x).value for x in c]


def test_noise_scenarios_are_scored_on_the_true_error():
    from afstik.studies.batch import run_batch
    from afstik.tuning.objective import run_metrics

    (noisy,) = [s for s in scenario_set("train", "planar2", seed=0, quick=True)
                if s.cls == "noise"]  # fmt: skip
    obj = Objective([noisy], "iae")
    params = {"method": "cik", "kp": 900.0, "kd": 60.0}
    (doc,) = run_batch([replace(noisy.scenario, **params)]).runs
    true = run_metrics(doc)["IAE"]
    measured = run_metrics({**doc, "metrics": doc["measured_metrics"]})["IAE"]
    assert measured > true  # the noise adds to the measured error, not to the true one
    assert obj.evaluate(params).value == true / obj.ref[0]
