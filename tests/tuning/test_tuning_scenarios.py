"""Scenario sets: seeded, reachable, and nothing shared between train and test."""

from dataclasses import replace

import numpy as np
import pytest

from afstik.studies.batch import run_batch
from afstik.tuning.objective import nominal_twin
from afstik.tuning.scenarios import (
    FAMILIES,
    IN_RANGE,
    MIN_PATH_DISTANCE,
    MIN_START_DISTANCE,
    OOD_FAMILIES,
    SIZES,
    available_classes,
    path_distance,
    scenario_set,
    start_distance,
)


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
    sc = [t.scenario for n in ("test", "ood") for t in scenario_set(n, robot, seed=0, quick=True)]
    assert "unreachable" not in run_batch(sc).counts
    # untuned CIK may diverge under delay; its nominal twins (the references) all finish
    assert run_batch([nominal_twin(s) for s in sc]).counts == {"ok": len(sc)}


def test_paper_set_names():
    assert [t.name for t in scenario_set("paper", "planar2")] == ["paper-planar2-figure-eight"]
    assert [t.name for t in scenario_set("paper", "planar3")] == ["paper-planar3-butterfly"]


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
@pytest.mark.parametrize(("robot", "quick"), [("planar2", False), ("planar3", True)])
def test_held_out_sets_are_apart_from_train_by_the_stated_distance(robot, quick, seed):
    train = [t.scenario for t in scenario_set("train", robot, seed=seed, quick=quick)]
    for name in ("test", "ood"):
        held = [t.scenario for t in scenario_set(name, robot, seed=seed, quick=quick)]
        for s in held:
            assert min(path_distance(s, t) for t in train) >= MIN_PATH_DISTANCE
            assert min(start_distance(s, t) for t in train) >= MIN_START_DISTANCE


def test_test_has_thirty_scenarios_per_class():
    test = scenario_set("test", "planar2", seed=0)
    assert {c: sum(t.cls == c for t in test) for c in available_classes()} == dict.fromkeys(
        available_classes(), 30
    )


@pytest.mark.parametrize("robot", ["planar2", "planar3"])
def test_ood_lies_outside_the_training_ranges(robot):
    train_duration = SIZES[("train", False)][1]
    ood = scenario_set("ood", robot, seed=1)
    assert {t.cls for t in ood} == set(available_classes())
    for t in ood:
        s = t.scenario
        assert 3 * train_duration <= s.duration <= 10 * train_duration
        p = s.trajectory_params
        if s.trajectory == "circle":  # at least as fast as the fastest training circle
            assert p["omega"] >= 2 * np.pi / IN_RANGE["period"][0]
        elif s.trajectory == "rose":  # a family training never uses
            assert p["petals"] in (2, 3) and 0.15 <= p["radius"] <= 0.3
        else:  # larger than the largest training butterfly
            assert p["sx"] >= IN_RANGE["sx"][1] and p["sy"] >= IN_RANGE["sy"][1]
        if t.cls == "delay":
            assert s.delay_steps > IN_RANGE["delay_steps"][1]
        if t.cls == "noise":
            assert s.uncertainty["noise_std"] >= IN_RANGE["noise_std"][1]
        if t.cls == "saturation":
            assert s.qd_max <= IN_RANGE["qd_max"][0] and s.qdd_max <= IN_RANGE["qdd_max"][0]
        if t.cls == "uncertainty":
            assert min(abs(v) for v in s.uncertainty["link_errors"]) >= IN_RANGE["link_error"][1]
            assert s.uncertainty["jacobian_error"] >= IN_RANGE["jacobian_error"][1]


@pytest.mark.parametrize("robot", ["planar2", "planar3"])
def test_ood_draws_roses_and_train_never_does(robot):
    for seed in (0, 1):
        for quick in (True, False):
            train = scenario_set("train", robot, seed=seed, quick=quick)
            test = scenario_set("test", robot, seed=seed, quick=quick)
            fams = {t.scenario.trajectory for t in train + test}
            assert fams <= set(FAMILIES) and "rose" not in fams
            assert quick or fams == set(FAMILIES)
    ood = scenario_set("ood", robot, seed=0)
    per_class = {c: [t.scenario.trajectory for t in ood if t.cls == c] for c in available_classes()}
    for fams in per_class.values():  # a third of every class: 10 of 30
        assert {f: fams.count(f) for f in OOD_FAMILIES} == dict.fromkeys(OOD_FAMILIES, 10)
    quick = scenario_set("ood", robot, seed=0, quick=True)
    assert "rose" in {t.scenario.trajectory for t in quick}


def test_path_distance_counts_another_family_as_far():
    (circle,) = [t.scenario for t in scenario_set("train", "planar2", seed=0)][:1]
    roses = [t.scenario for t in scenario_set("ood", "planar2", seed=0, quick=True)
             if t.scenario.trajectory == "rose"]  # fmt: skip
    assert circle.trajectory == "circle" and roses
    assert path_distance(roses[0], circle) == np.inf == path_distance(circle, roses[0])
    assert path_distance(roses[0], roses[0]) == 0.0
    other = replace(
        roses[0],
        trajectory_params={
            **roses[0].trajectory_params,
            "petals": 5 - roses[0].trajectory_params["petals"],
        },
    )
    assert path_distance(roses[0], other) == pytest.approx(2.0)  # one petal count: scale 0.5
