"""``afstik tune`` on the Panda with the MuJoCo plant: best_*.toml repeats its paper row."""

import csv
import json
import tomllib

import pytest

from afstik.cli import main


@pytest.fixture(scope="module")
def tuned(tmp_path_factory):
    out = tmp_path_factory.mktemp("tune-panda")
    code = main(["tune", "--quick", "--budget", "2", "--robot", "panda", "--plant", "mujoco",
                 "--method", "cik,rrbsi-afstik", "--out", str(out)])  # fmt: skip
    assert code == 0
    return out


@pytest.mark.parametrize("method", ["cik", "rrbsi-afstik"])
def test_best_config_alone_reproduces_the_paper_row(tuned, method, tmp_path):
    cfg = tomllib.loads((tuned / f"best_{method}.toml").read_text())
    assert (cfg["robot"], cfg["plant"], cfg["task"], cfg["method"]) == (
        "panda", "mujoco", "position", method)  # fmt: skip
    # no --robot, --plant: the file carries them
    assert main(["run", "--config", str(tuned / f"best_{method}.toml"), "--out",
                 str(tmp_path)]) == 0  # fmt: skip
    met = json.loads((tmp_path / "metrics.json").read_text())
    with open(tuned / "heldout.csv", newline="") as fh:
        (row,) = [r for r in csv.DictReader(fh) if r["scenario"] == "paper-panda-mujoco"
                  and r["method"] == method and r["tuned"] == "yes"]  # fmt: skip
    assert row["status"] == "ok"
    for name in ("IAE", "ISE", "ITAE"):
        mine = met[name]["x"] + met[name]["y"] + met[name]["z"]
        assert abs(mine - float(row[name])) <= 1e-9 * max(1.0, abs(mine))
    rms = sum(met["rms_after_transient"][a] ** 2 for a in "xyz") ** 0.5
    assert abs(rms - float(row["rms_after_transient"])) <= 1e-9


def test_rows_and_settings_name_the_plant(tuned):
    doc = json.loads((tuned / "tuning.json").read_text())
    assert doc["settings"]["plant"] == "mujoco" and doc["settings"]["task"] == "position"
    assert "payload" in doc["settings"]["classes"]
    with open(tuned / "heldout.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert {r["set"] for r in rows} == {"test", "ood", "paper"}
    assert "x, y and z" in (tuned / "heldout.md").read_text()
    # another plant in the same folder is refused (it would not resume the same tune)
    assert main(["tune", "--quick", "--budget", "2", "--robot", "panda", "--method",
                 "cik,rrbsi-afstik", "--out", str(tuned)]) == 2  # fmt: skip


@pytest.fixture(scope="module")
def tuned_nullspace(tmp_path_factory):
    out = tmp_path_factory.mktemp("tune-panda-nullspace")
    code = main(["tune", "--quick", "--budget", "2", "--robot", "panda", "--plant", "mujoco",
                 "--method", "cik", "--nullspace", "centring", "--out", str(out)])  # fmt: skip
    assert code == 0
    return out


def test_a_null_space_task_reaches_every_run_and_the_best_file(tuned_nullspace, tmp_path):
    """The training, held-out and paper runs all carry it: the best file alone repeats the
    paper row, which it could not if the held-out runs had gone without the task."""
    from afstik.files.tune import read_tuning_json

    doc = json.loads((tuned_nullspace / "tuning.json").read_text())
    assert doc["settings"]["nullspace"] == "centring"
    # the checked reader (the study tools read tune folders through it) takes the key
    assert read_tuning_json(tuned_nullspace / "tuning.json")["settings"]["nullspace"] == "centring"
    assert 'nullspace = "centring"' in (tuned_nullspace / "tune.toml").read_text()
    best = tuned_nullspace / "best_cik.toml"
    assert tomllib.loads(best.read_text())["nullspace"] == "centring"
    assert main(["run", "--config", str(best), "--out", str(tmp_path / "with")]) == 0
    cfg = best.read_text().replace('nullspace = "centring"\n', "")
    (tmp_path / "without.toml").write_text(cfg)
    assert main(["run", "--config", str(tmp_path / "without.toml"), "--out",
                 str(tmp_path / "without")]) == 0  # fmt: skip
    with open(tuned_nullspace / "heldout.csv", newline="") as fh:
        (row,) = [r for r in csv.DictReader(fh) if r["scenario"] == "paper-panda-mujoco"
                  and r["tuned"] == "yes"]  # fmt: skip
    iae = {}
    for name in ("with", "without"):
        met = json.loads((tmp_path / name / "metrics.json").read_text())
        iae[name] = met["IAE"]["x"] + met["IAE"]["y"] + met["IAE"]["z"]
    assert abs(iae["with"] - float(row["IAE"])) <= 1e-9 * max(1.0, iae["with"])
    assert abs(iae["without"] - iae["with"]) > 1e-6 * iae["with"]  # the task changed the run
    # resuming the folder without the task is refused (it would not be the same tune)
    assert main(["tune", "--quick", "--budget", "2", "--robot", "panda", "--plant", "mujoco",
                 "--method", "cik", "--out", str(tuned_nullspace)]) == 2  # fmt: skip
