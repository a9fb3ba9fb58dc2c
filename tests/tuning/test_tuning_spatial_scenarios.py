"""The spatial scenario sets of ``afstik tune``: apart, reachable, seeded; bad targets."""

import numpy as np
import pytest

from afstik.cli import main
from afstik.errors import InputError
from afstik.spec.build import build_run
from afstik.studies.batch import run_batch
from afstik.tuning.scenarios import check_target, paper_keys, scenario_set
from afstik.tuning.spatial_scenarios import (
    CLASSES,
    IN_RANGE,
    MIN_PATH_DISTANCE,
    MIN_START_DISTANCE,
    OOD,
    path_distance,
)


@pytest.mark.parametrize("robot, plant", [("panda", "mujoco"), ("ur5", "kinematic")])
def test_sets_are_apart_seeded_and_of_every_class(robot, plant):
    train = scenario_set("train", robot, seed=3, quick=True, plant=plant)
    assert [t.cls for t in train] == list(CLASSES[plant])
    again = scenario_set("train", robot, seed=3, quick=True, plant=plant)
    assert [t.scenario for t in again] == [t.scenario for t in train]
    other = scenario_set("train", robot, seed=4, quick=True, plant=plant)
    assert [t.scenario.q0 for t in other] != [t.scenario.q0 for t in train]
    for name in ("test", "ood"):
        held = scenario_set(name, robot, seed=3, quick=True, plant=plant)
        assert [t.cls for t in held] == list(CLASSES[plant])
        for h in held:
            for t in train:
                assert path_distance(h.scenario, t.scenario) >= MIN_PATH_DISTANCE
                gap = np.max(np.abs(np.subtract(h.scenario.q0, t.scenario.q0)))
                assert gap >= MIN_START_DISTANCE
    seeds = [t.scenario.uncertainty["seed"] for t in train if t.scenario.uncertainty]
    assert all(10_000 <= s < 20_000 for s in seeds)


def test_classes_draw_their_fields_in_range():
    train = {t.cls: t.scenario for t in scenario_set("train", "panda", quick=True, plant="mujoco")}
    ood = {t.cls: t.scenario for t in scenario_set("ood", "panda", quick=True, plant="mujoco")}
    assert IN_RANGE["payload"][0] <= train["payload"].payload <= IN_RANGE["payload"][1]
    assert OOD["payload"][0] <= ood["payload"].payload <= OOD["payload"][1]
    com = np.linalg.norm(train["payload"].payload_com)
    assert IN_RANGE["payload_com"][0] <= com <= IN_RANGE["payload_com"][1]
    assert train["friction"].friction_scale >= IN_RANGE["friction_scale"][0]
    assert ood["delay"].delay_steps >= OOD["delay_steps"][0] > train["delay"].delay_steps
    effort = build_run(train["torque-limits"]).dynamics.effort_limit
    ratio = np.asarray(train["torque-limits"].torque_limits) / effort
    assert np.allclose(ratio, ratio[0]) and IN_RANGE["torque_scale"][0] <= ratio[0] <= 1.0
    assert train["nominal"].payload is None and train["nominal"].plant == "mujoco"


def test_every_scenario_is_reachable_and_runs():
    sets = [t for n in ("train", "test", "ood")
            for t in scenario_set(n, "ur5", seed=1, quick=True)]  # fmt: skip
    res = run_batch([t.scenario for t in sets])
    assert "unreachable" not in res.counts
    assert res.counts.get("ok", 0) >= len(sets) - 2  # the paper's CIK may leave some ood paths


def test_paper_set_and_the_keys_best_toml_carries():
    (paper,) = scenario_set("paper", "panda", quick=True, plant="mujoco")
    assert paper.name == "paper-panda-mujoco" and paper.scenario.duration == 2.0
    keys = paper_keys("panda", quick=True, plant="mujoco")
    assert keys == {"plant": "mujoco", "task": "position", "duration": 2.0}
    assert paper_keys("planar2") == {}


@pytest.mark.parametrize(
    "robot, task, plant, field",
    [
        ("nosuch", None, "kinematic", "--robot"),
        ("planar2", None, "mujoco", "--plant"),
        ("planar3", "pose", "kinematic", "--task"),
        ("panda", "orientation", "kinematic", "--task"),
        ("panda", None, "gazebo", "--plant"),
    ],
)
def test_bad_targets(robot, task, plant, field):
    with pytest.raises(InputError) as exc:
        check_target(robot, task, plant)
    assert exc.value.field == field


@pytest.mark.parametrize(
    "args, field",
    [
        (["--robot", "nosuch"], "--robot"),
        (["--robot", "planar2", "--plant", "mujoco"], "--plant"),
        (["--robot", "ur5", "--task", "joint"], "--task"),
    ],
)
def test_cli_bad_targets_one_line_exit_2(args, field, tmp_path, capsys):
    assert main(["tune", "--method", "cik", *args, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and field in err and "Traceback" not in err


def test_iae_clips_adds_the_clipped_share():
    from afstik.studies.batch import Scenario
    from afstik.tuning.objective import CLIP_WEIGHT, clip_share, evaluate_runs

    low = Scenario(robot="panda", method="cik", plant="mujoco", duration=0.3,
                   torque_limits=(30.0,) * 7, q0=(0.1, -0.7, 0.0, -2.3, 0.0, 1.6, 0.8))  # fmt: skip
    free = Scenario(robot="panda", method="cik", plant="mujoco", duration=0.3)
    res = run_batch([low, free], transient=1.0)
    share = clip_share(res.runs[0])
    assert 0.0 <= clip_share(res.runs[1]) < share <= 1.0
    ref = np.ones(2)
    plain = evaluate_runs([low, free], "IAE", ref)
    clipped = evaluate_runs([low, free], "IAE", ref, clips=True)
    assert clipped.scores[0] == pytest.approx(plain.scores[0] + CLIP_WEIGHT * share, rel=1e-12)
    assert clipped.scores[1] == pytest.approx(
        plain.scores[1] + CLIP_WEIGHT * clip_share(res.runs[1]), rel=1e-12
    )
