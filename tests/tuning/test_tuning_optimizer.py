"""The CMA-ES driver: same seed, same result; an interrupted run resumes to the same result."""

import pytest

from afstik.errors import InputError
from afstik.tuning.objective import Objective
from afstik.tuning.optimizer import POPSIZE, tune_method
from afstik.tuning.scenarios import scenario_set
from afstik.tuning.spaces import space_for


@pytest.fixture(scope="module")
def obj():
    return Objective(scenario_set("train", "planar2", seed=0, quick=True)[:1], "iae")


def _u(run):
    return [e["u"] for e in run.evaluations]


def test_same_seed_same_best(obj, tmp_path):
    a = tune_method(space_for("rrbsi-afstik"), obj, budget=12, seed=5, state_dir=tmp_path / "a")
    b = tune_method(space_for("rrbsi-afstik"), obj, budget=12, seed=5, state_dir=tmp_path / "b")
    c = tune_method(space_for("rrbsi-afstik"), obj, budget=12, seed=6, state_dir=tmp_path / "c")
    assert a.best() == b.best() and _u(a) == _u(b)
    assert _u(a) != _u(c)
    assert len(a.evaluations) == 12  # the budget exactly, with a partial last generation


def test_interrupted_run_resumes_to_the_same_result(obj, tmp_path):
    ref = tune_method(space_for("cik"), obj, budget=2 * POPSIZE + 3, seed=1,
                      state_dir=tmp_path / "ref")  # fmt: skip

    def stop(run):
        if run.generation == 1:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        tune_method(space_for("cik"), obj, budget=2 * POPSIZE + 3, seed=1,
                    state_dir=tmp_path / "x", on_generation=stop)  # fmt: skip
    again = tune_method(space_for("cik"), obj, budget=2 * POPSIZE + 3, seed=1,
                        state_dir=tmp_path / "x")  # fmt: skip
    assert _u(again) == _u(ref) and again.best() == ref.best()


def test_budget_must_be_positive(obj, tmp_path):
    with pytest.raises(InputError):
        tune_method(space_for("cik"), obj, budget=0, seed=0, state_dir=tmp_path)


def test_a_larger_budget_continues_to_the_result_of_a_fresh_run(obj, tmp_path):
    fresh = tune_method(space_for("cik"), obj, budget=3 * POPSIZE, seed=2, state_dir=tmp_path / "f")
    tune_method(space_for("cik"), obj, budget=POPSIZE, seed=2, state_dir=tmp_path / "x")
    more = tune_method(space_for("cik"), obj, budget=3 * POPSIZE, seed=2, state_dir=tmp_path / "x")
    assert _u(more) == _u(fresh) and more.best() == fresh.best()
    gens = [e["generation"] for e in fresh.evaluations]
    assert [e["generation"] for e in more.evaluations] == gens


def test_a_budget_that_cannot_be_continued_exactly_is_refused(obj, tmp_path):
    tune_method(space_for("cik"), obj, budget=POPSIZE + 3, seed=0, state_dir=tmp_path)
    with pytest.raises(InputError, match="inside a generation"):
        tune_method(space_for("cik"), obj, budget=2 * POPSIZE, seed=0, state_dir=tmp_path)
    with pytest.raises(InputError, match="already saved"):
        tune_method(space_for("cik"), obj, budget=POPSIZE, seed=0, state_dir=tmp_path)


def _prepare_spec(out, budget, seed=0, **kw):
    from afstik.tuning.optimizer import _prepare, _settings
    from afstik.tuning.spec import tune_spec

    spec = tune_spec({"method": "cik", "budget": budget, "seed": seed, "quick": True, **kw})
    return _prepare(out, spec, _settings(spec))


def test_a_folder_resumes_with_its_budget_or_a_larger_whole_one(tmp_path):
    _prepare_spec(tmp_path, 2 * POPSIZE)
    _prepare_spec(tmp_path, 4 * POPSIZE)  # raised: continued
    with pytest.raises(InputError, match="--budget"):
        _prepare_spec(tmp_path, 2 * POPSIZE)  # lowered
    with pytest.raises(InputError, match="seed was 0"):
        _prepare_spec(tmp_path, 4 * POPSIZE, seed=1)
    with pytest.raises(InputError, match="inverse was 'dls'"):  # the specs are compared
        _prepare_spec(tmp_path, 4 * POPSIZE, inverse="exact")
    _prepare_spec(tmp_path / "odd", POPSIZE + 3)
    with pytest.raises(InputError, match="multiple of"):
        _prepare_spec(tmp_path / "odd", 2 * POPSIZE)


def test_a_folder_without_tune_toml_resumes_by_its_settings(tmp_path):
    from afstik.tuning.optimizer import _prepare, _settings
    from afstik.tuning.spec import tune_spec

    spec = tune_spec({"method": "cik", "budget": POPSIZE, "quick": True})
    _prepare(tmp_path, spec, _settings(spec))
    (tmp_path / "tune.toml").unlink()  # as tuned before tune.toml was written
    _prepare(tmp_path, spec, _settings(spec))
    other = tune_spec({"method": "cik", "budget": POPSIZE, "quick": True, "seed": 3})
    (tmp_path / "tune.toml").unlink()
    with pytest.raises(InputError, match="seed was 0"):
        _prepare(tmp_path, other, _settings(other))


def test_heldout_runs_need_every_arm_tuned(obj, tmp_path):
    from afstik.errors import AfstikError
    from afstik.tuning.optimizer import heldout_task
    from afstik.tuning.spec import tune_spec

    state_dir = _prepare_spec(tmp_path, POPSIZE)
    tune_method(space_for("cik"), obj, budget=POPSIZE, seed=0, state_dir=state_dir)
    spec = tune_spec({"method": "cik,csosm-aik", "budget": POPSIZE, "quick": True})
    with pytest.raises(AfstikError, match="csosm-aik is not tuned yet"):
        heldout_task({"spec": spec, "state_dir": str(state_dir)})
