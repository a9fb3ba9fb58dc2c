"""A tune builds its training runs once: the same objective values as building them every time.

"The old way" is every candidate's runs built from their specs again
(``evaluate_runs``: MuJoCo model, path, start, noise, limits); the objective now
builds the set once (``built_runs``) and changes only the controller.
"""

from dataclasses import replace

import pytest

from afstik.spec.build import build_run, with_controller
from afstik.tuning.objective import Objective, built_runs, evaluate_payload, evaluate_runs
from afstik.tuning.scenarios import scenario_set
from afstik.tuning.spaces import scenario_fields, space_for

CANDIDATES = [
    {"method": "cik", "kp": 300.0, "kd": 120.0},
    {"method": "cik", "kp": 1e9, "kd": 1.0},  # diverges
    {"method": "csosm-aik", "kp": 450.0, "kd": 200.0, "ki": 400.0, "k1": 150.0},
]


def _candidates():
    fuzzy = space_for("rrbsi-afstik")
    reduced = space_for("afstik", "reduced")
    return [*CANDIDATES, {"method": fuzzy.method, **fuzzy.decode(fuzzy.default_u() * 0.9)},
            {"method": reduced.method, **reduced.decode(reduced.default_u())}]  # fmt: skip


def _old_way(obj: Objective, params: dict):
    runs = [replace(s.scenario, **scenario_fields(params)) for s in obj.scenarios]
    return evaluate_runs(runs, obj.metric, obj.ref, how=obj.aggregate, clips=obj.clips)


def _check_same_values(obj: Objective) -> None:
    cands = _candidates()
    first = [obj.evaluate(p) for p in cands]
    again = [obj.evaluate(p) for p in reversed(cands)][::-1]  # plants reset between runs
    for p, a, b in zip(cands, first, again, strict=True):
        assert a == b == _old_way(obj, p), p["method"]
    assert built_runs(obj.key, obj.scenarios) is built_runs(obj.key, obj.scenarios)


def test_planar_values_equal_the_old_way():
    obj = Objective(
        scenario_set("train", "planar2", seed=1, quick=True), "iae", aggregate="cvar:0.4"
    )
    _check_same_values(obj)


def test_mujoco_values_equal_the_old_way():
    pytest.importorskip("mujoco")
    train = scenario_set("train", "panda", 0, True, "position", "mujoco")
    assert {"payload", "friction", "delay"} <= {s.cls for s in train}
    _check_same_values(Objective(train, "iae+clips"))


def test_a_dask_payload_gives_the_in_process_values():
    obj = Objective(scenario_set("train", "planar2", seed=0, quick=True), "iae")
    cands = _candidates()
    inp = {"scenarios": obj.scenarios, "params": cands, "metric": obj.metric,
           "ref": obj.ref.tolist(), "aggregate": obj.aggregate, "clips": obj.clips}  # fmt: skip
    cached = evaluate_payload({**inp, "key": obj.key})["evaluations"]
    rebuilt = evaluate_payload(inp)["evaluations"]
    assert cached == rebuilt
    assert [c["value"] for c in cached] == [obj.evaluate(p).value for p in cands]


def test_with_controller_refuses_another_run():
    (s,) = scenario_set("train", "planar2", quick=True)[:1]
    b = build_run(s.scenario)
    with pytest.raises(Exception, match="duration"):
        with_controller(b, replace(s.scenario, duration=1.0))
