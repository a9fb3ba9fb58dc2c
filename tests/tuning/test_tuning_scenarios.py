"""Scenario sets: seeded, reachable, and nothing shared between train and test."""

import pytest

from afstik.studies.batch import run_batch
from afstik.tuning.objective import nominal_twin
from afstik.tuning.scenarios import available_classes, scenario_set


def _key_path(s):
    return (s.trajectory, tuple(sorted(s.trajectory_params.items())), s.phi)


def _seed(s):
    return None if s.uncertainty is None else s.uncertainty.get("seed")


@pytest.mark.parametrize("robot", ["planar2", "planar3"])
@pytest.mark.parametrize("quick", [True, False])
def test_train_and_test_share_no_path_seed_or_start(robot, quick):
    train = scenario_set("train", robot, seed=0, quick=quick)
    test = scenario_set("test", robot, seed=0, quick=quick)
    assert {t.cls for t in train} == {t.cls for t in test} == set(available_classes())
    tr, te = [t.scenario for t in train], [t.scenario for t in test]
    assert not {_key_path(s) for s in tr} & {_key_path(s) for s in te}
    assert not {s.q0 for s in tr} & {s.q0 for s in te}
    seeds_tr = {_seed(s) for s in tr} - {None}
    seeds_te = {_seed(s) for s in te} - {None}
    assert seeds_tr and seeds_te and not seeds_tr & seeds_te
    assert not {t.name for t in train} & {t.name for t in test}


def test_sets_are_seeded():
    a = scenario_set("train", "planar2", seed=3, quick=True)
    b = scenario_set("train", "planar2", seed=3, quick=True)
    c = scenario_set("train", "planar2", seed=4, quick=True)
    assert a == b and a != c


@pytest.mark.parametrize("robot", ["planar2", "planar3"])
def test_every_scenario_is_reachable_and_runs(robot):
    sc = [t.scenario for t in scenario_set("test", robot, seed=0, quick=True)]
    assert "unreachable" not in run_batch(sc).counts
    # untuned CIK may diverge under delay; its nominal twins (the references) all finish
    assert run_batch([nominal_twin(s) for s in sc]).counts == {"ok": len(sc)}


def test_paper_set_names():
    assert [t.name for t in scenario_set("paper", "planar2")] == ["paper-planar2-figure-eight"]
    assert [t.name for t in scenario_set("paper", "planar3")] == ["paper-planar3-butterfly"]
