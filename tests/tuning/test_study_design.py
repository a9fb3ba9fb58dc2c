"""study/panda: the Panda study's tune files say what its design file says.

The design (study/panda/design.md) was fixed before the study ran; these checks
keep its tune files, which the sittings run, from drifting away from it.
"""

from __future__ import annotations

import pytest
from repo_tools import ROOT

from afstik.tuning.spec import arms_for, read_tune_spec

STUDY = ROOT / "study" / "panda"
FILES = ("tune-low.toml", "tune-fuzzy.toml", "tune-filtered.toml")
#: The arms of the design's table.
ARMS = {"cik", "csosm-aik", "pink", "mink", "afstik", "rrb-afstik", "rrbsi-afstik",
        "rrbsi-afstik-full-filtered"}  # fmt: skip
#: The fields every group shares: the same target, seeds, objective and sets.
SHARED = ("robot", "task", "plant", "seeds", "objective", "aggregate", "quick", "inverse",
          "nullspace", "supervisor")  # fmt: skip


def _specs():
    return {name: read_tune_spec(STUDY / name) for name in FILES}


def test_every_group_tunes_the_same_target_on_the_same_seeds():
    specs = list(_specs().values())
    first = specs[0]
    assert (first.robot, first.plant, first.task) == ("panda", "mujoco", "position")
    assert first.aggregate == "cvar:0.2" and first.objective == "iae" and not first.quick
    assert first.seeds == tuple(range(10))
    assert first.nullspace == "centring"  # the counterpart of the peers' posture task
    for spec in specs[1:]:
        assert {f: getattr(spec, f) for f in SHARED} == {f: getattr(first, f) for f in SHARED}


def test_the_arms_are_the_designs():
    labels = [a.label for s in _specs().values() for a in arms_for(s.methods, s.space)]
    assert len(labels) == len(set(labels)), "an arm is tuned by two groups"
    assert set(labels) == ARMS
    text = (STUDY / "design.md").read_text()
    for arm in ARMS:
        assert f"`{arm}`" in text or arm in text.split("`")


@pytest.mark.parametrize("name", FILES)
def test_the_budget_follows_the_size_of_the_space(name):
    spec = read_tune_spec(STUDY / name)
    for arm in arms_for(spec.methods, spec.space):
        assert spec.budget == (200 if arm.dim <= 4 else 400), (name, arm.label, arm.dim)


def test_the_fuzzy_groups_carry_the_frozen_gains_ablation():
    specs = _specs()
    assert specs["tune-fuzzy.toml"].frozen and specs["tune-filtered.toml"].frozen
    assert not specs["tune-low.toml"].frozen


def test_the_sitting_script_runs_every_tune_file_and_logs_its_cpu(tmp_path):
    """study/panda/sitting.sh: a valid bash script that runs the three tune files the design
    names, on a local scheduler, with the CPU log the design's seed rule reads."""
    import subprocess

    script = STUDY / "sitting.sh"
    assert subprocess.run(["bash", "-n", str(script)], check=False).returncode == 0
    text = script.read_text()
    assert "for group in low fuzzy filtered" in text and "tune-$group.toml" in text
    assert {f"tune-{g}.toml" for g in ("low", "fuzzy", "filtered")} == set(FILES)
    assert "dask scheduler --host 127.0.0.1" in text and "cpu.log" in text
    usage = subprocess.run(["bash", str(script)], capture_output=True, text=True, check=False)
    assert usage.returncode != 0 and "usage: sitting.sh SEEDS OUT" in usage.stderr
