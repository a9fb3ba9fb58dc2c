"""The ``model-error`` class of the URDF tuning sets: drawn in range, seeded, run, twinned."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pinocchio")

from afstik.sim.uncertainty import JointOffsetModel, PerturbedJacobian  # noqa: E402
from afstik.spec.build import build_run  # noqa: E402
from afstik.studies.batch import run_batch  # noqa: E402
from afstik.tuning.objective import nominal_twin  # noqa: E402
from afstik.tuning.scenarios import scenario_set  # noqa: E402
from afstik.tuning.spatial_scenarios import CLASSES, IN_RANGE, OOD  # noqa: E402


def _model_error(name: str, robot: str, plant: str, seed: int = 0):
    (sc,) = [t.scenario for t in scenario_set(name, robot, seed=seed, quick=True, plant=plant)
             if t.cls == "model-error"]  # fmt: skip
    return sc


def _check_range(sc, r: dict) -> None:
    off = np.abs(sc.uncertainty["joint_offsets"])
    assert np.all((r["joint_offset"][0] <= off) & (off <= r["joint_offset"][1]))
    lo, hi = r["jacobian_error"]
    assert lo <= sc.uncertainty["jacobian_error"] <= hi
    lo, hi = r["tool_offset"]
    assert lo <= np.linalg.norm(sc.tool_offset) <= hi


@pytest.mark.parametrize("robot, plant", [("panda", "kinematic"), ("ur5", "mujoco")])
def test_model_error_class_draws_in_range_and_runs(robot, plant):
    assert "model-error" in CLASSES[plant]
    train, ood = _model_error("train", robot, plant), _model_error("ood", robot, plant)
    _check_range(train, IN_RANGE)
    _check_range(ood, OOD)
    assert 10_000 <= train.uncertainty["seed"] < 20_000 <= 30_000 <= ood.uncertainty["seed"]
    assert _model_error("train", robot, plant) == train  # seeded
    assert _model_error("train", robot, plant, seed=1) != train
    b = build_run(train)
    assert type(b.controller.model) is PerturbedJacobian
    assert type(b.controller.model.base) is JointOffsetModel
    res = run_batch([train, ood])
    assert res.counts.get("unreachable", 0) == 0
    assert [d["backend"] for d in res.runs] == ["fast", "fast"]


def test_the_nominal_twin_drops_every_model_error():
    sc = _model_error("train", "panda", "kinematic")
    twin = nominal_twin(sc)
    assert twin.uncertainty is None and twin.tool_offset is None
    assert (twin.q0, twin.trajectory, twin.plane_origin) == (sc.q0, sc.trajectory, sc.plane_origin)
