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
