"""The tuner itself: CMA-ES in afstik's wrapper finds known optima; tuned is never worse."""

from dataclasses import replace

import numpy as np
import pytest

from afstik.studies.batch import run_batch
from afstik.tuning.objective import Evaluation, Objective, _score
from afstik.tuning.optimizer import tune_method
from afstik.tuning.scenarios import scenario_set
from afstik.tuning.spaces import Param, Space, space_for

X_STAR = np.array([0.3, 0.8, 0.15])


class Quadratic:
    """``f(x) = sum_i (x_i - x*_i)^2`` on the unit box; ``evaluate_many`` as Objective's."""

    def evaluate_many(self, candidates: list) -> list:
        out = []
        for c in candidates:
            x = np.array([c[f"x{i}"] for i in range(X_STAR.size)])
            out.append(Evaluation(float(np.sum((x - X_STAR) ** 2)), "ok", ()))
        return out


def test_cma_es_finds_the_minimum_of_a_quadratic_in_the_unit_box(tmp_path):
    space = Space("quadratic", tuple(Param(f"x{i}", "linear", 0.0, 1.0, default=0.5)
                                     for i in range(X_STAR.size)))  # fmt: skip
    run = tune_method(space, Quadratic(), budget=300, seed=0, state_dir=tmp_path)
    best = run.best()
    x = np.array([best["params"][f"x{i}"] for i in range(X_STAR.size)])
    assert np.max(np.abs(x - X_STAR)) < 5e-3 and best["objective"] < 1e-4
    assert run.evaluations[0]["params"] == {"method": "quadratic", "x0": 0.5, "x1": 0.5, "x2": 0.5}


@pytest.fixture(scope="module")
def delay_scenario():
    """One training scenario with a measurement delay: the best CIK gains are inside the box."""
    (sc,) = [s for s in scenario_set("train", "planar2", seed=0, quick=True) if s.cls == "delay"]
    assert sc.scenario.delay_steps == 8
    return [sc]


def test_cma_es_finds_cik_gains_a_fine_grid_finds(delay_scenario, tmp_path):
    obj = Objective(delay_scenario, "iae")
    space = space_for("cik")
    grid = np.linspace(0.0, 1.0, 41)  # 0.15 decades of kp, 0.125 of kd apart
    points = [space.decode((a, b)) for a in grid for b in grid]
    runs = [replace(delay_scenario[0].scenario, method="cik", **p) for p in points]
    res = run_batch(runs, transient=1.0)
    values = np.array([_score(d, obj.metric) for d in res.runs]) / obj.ref[0]
    k = int(np.argmin(values))
    grid_best, grid_gains = values[k], points[k]
    assert 1e3 < grid_gains["kp"] < 1e4 and 30 < grid_gains["kd"] < 300  # inside the box
    for seed in (0, 1):
        run = tune_method(space, obj, budget=150, seed=seed, state_dir=tmp_path / str(seed))
        best = run.best()
        assert best["objective"] <= 1.05 * grid_best
        for g in ("kp", "kd"):
            assert abs(np.log10(best["params"][g] / grid_gains[g])) < 0.2


@pytest.mark.parametrize("method", ["cik", "rrbsi-afstik"])
def test_the_default_is_evaluated_first_and_tuned_is_never_worse(method, tmp_path):
    obj = Objective(scenario_set("train", "planar2", seed=0, quick=True), "iae")
    space = space_for(method)
    run = tune_method(space, obj, budget=12, seed=3, state_dir=tmp_path)
    first = run.evaluations[0]
    assert first["u"] == pytest.approx(space.default_u().tolist())
    assert first["objective"] == obj.evaluate(first["params"]).value
    assert run.best()["objective"] <= first["objective"]


def test_a_default_on_the_box_edge_is_evaluated_as_it_is(tmp_path):
    """pink's task gain 1 is its box's upper edge: cma would move it inside; evaluation 0 not."""
    from afstik.tuning.objective import Evaluation

    space = space_for("pink")
    assert space.default_u().max() == 1.0  # the default sits on the edge

    class Quadratic:  # an objective whose optimum is inside the box
        def evaluate_many(self, params):
            return [Evaluation(sum((np.log10(v) + 1.0) ** 2 for k, v in p.items() if k != "method"),
                               "ok", ()) for p in params]  # fmt: skip

    run = tune_method(space, Quadratic(), budget=8, seed=0, state_dir=tmp_path)
    first = run.evaluations[0]["params"]
    assert first == {"method": "pink", **space.decode(space.default_u())}
    assert first["task_gain"] == space.default_params()["task_gain"] == 1.0
    assert run.best()["objective"] <= run.evaluations[0]["objective"]
