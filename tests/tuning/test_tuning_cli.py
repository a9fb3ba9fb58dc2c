"""``afstik tune`` end to end: files, the paper row from ``afstik run``, bad input, kill -9."""

import csv
import json
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

from afstik.cli import main
from afstik.tuning.optimizer import load_state
from afstik.tuning.report import HELDOUT_COLUMNS

SRC = Path(__file__).resolve().parents[2] / "src"


@pytest.fixture(scope="module")
def tuned(tmp_path_factory):
    out = tmp_path_factory.mktemp("tune")
    code = main(["tune", "--quick", "--budget", "3", "--method", "cik,csosm-aik,rrbsi-afstik",
                 "--out", str(out)])  # fmt: skip
    assert code == 0
    return out


def test_files(tuned):
    names = {p.name for p in tuned.iterdir()}
    assert {"tuning.json", "heldout.csv", "heldout.md", "convergence.png"} <= names
    with open(tuned / "heldout.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert tuple(rows[0]) == HELDOUT_COLUMNS
    assert {r["tuned"] for r in rows} == {"yes", "no"}
    assert {r["set"] for r in rows} == {"test", "ood", "paper"}
    doc = json.loads((tuned / "tuning.json").read_text())
    assert [len(doc["methods"][m]["evaluations"]) for m in doc["methods"]] == [3, 3, 3]
    for e in doc["methods"]["cik"]["evaluations"]:
        assert set(e) >= {"params", "objective", "status"}


@pytest.mark.parametrize("method", ["cik", "csosm-aik", "rrbsi-afstik"])
def test_best_config_reproduces_the_paper_row(tuned, method, tmp_path):
    cfg = tuned / f"best_{method}.toml"
    assert tomllib.loads(cfg.read_text())["method"] == method
    assert main(["run", "--config", str(cfg), "--robot", "planar2", "--out", str(tmp_path)]) == 0
    met = json.loads((tmp_path / "metrics.json").read_text())
    with open(tuned / "heldout.csv", newline="") as fh:
        (row,) = [r for r in csv.DictReader(fh) if r["scenario"] == "paper-planar2-figure-eight"
                  and r["method"] == method and r["tuned"] == "yes"]  # fmt: skip
    for name in ("IAE", "ISE", "ITAE"):
        mine = met[name]["x"] + met[name]["y"]
        assert abs(mine - float(row[name])) <= 1e-9 * max(1.0, abs(mine))
    rms = (met["rms_after_transient"]["x"] ** 2 + met["rms_after_transient"]["y"] ** 2) ** 0.5
    assert abs(rms - float(row["rms_after_transient"])) <= 1e-9


@pytest.mark.parametrize(
    "args, field",
    [
        (["--method", "tik"], "--method"),
        (["--method", "cik", "--objective", "mse"], "--objective"),
        (["--method", "cik", "--budget", "0"], "--budget"),
        (["--method", "cik", "--robot", "nosuch"], "--robot"),
        (["--method", "cik", "--seed", "-1"], "--seed"),
        (["--method", "cik", "--seeds", "3-1"], "--seeds"),
        (["--method", "cik", "--seeds", "0,x"], "--seeds"),
        (["--method", "cik", "--aggregate", "cvar:0"], "--aggregate"),
        (["--method", "cik", "--aggregate", "median"], "--aggregate"),
        (["--method", "cik", "--space", "tiny"], "--space"),
    ],
)
def test_bad_input_one_line_exit_2(args, field, tmp_path, capsys):
    assert main(["tune", *args, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and field in err and "Traceback" not in err


def test_other_settings_in_the_same_folder_are_refused(tuned, capsys):
    assert main(["tune", "--quick", "--budget", "4", "--method", "cik", "--out", str(tuned)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "budget" in err


def test_a_larger_budget_continues_a_finished_folder(tmp_path, capsys):
    args = ["tune", "--quick", "--method", "cik"]
    assert main([*args, "--budget", "10", "--out", str(tmp_path / "x")]) == 0
    assert main([*args, "--budget", "20", "--out", str(tmp_path / "x")]) == 0
    assert main([*args, "--budget", "20", "--out", str(tmp_path / "fresh")]) == 0
    a = json.loads((tmp_path / "x" / "tuning.json").read_text())
    b = json.loads((tmp_path / "fresh" / "tuning.json").read_text())
    assert a["methods"] == b["methods"] and a["methods"]["cik"]["count"] == 20
    assert a["settings"]["budget"] == 20
    capsys.readouterr()
    assert main([*args, "--budget", "10", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--budget: got 10" in err and "20" in err


def _cli(args):
    env = {**os.environ, "PYTHONPATH": str(SRC) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.Popen([sys.executable, "-m", "afstik.cli", *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip


@pytest.mark.skipif(os.name != "posix", reason="POSIX signals")
def test_sigkill_leaves_a_folder_that_resumes(tmp_path):
    args = ["tune", "--quick", "--budget", "200", "--method", "cik"]
    out = tmp_path / "killed"
    proc = _cli([*args, "--out", str(out)])
    state = out / "state" / "cik.pkl"
    end = time.monotonic() + 300
    while not state.exists():
        assert proc.poll() is None, proc.communicate()[1][-2000:]
        assert time.monotonic() < end, "no state file"
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    run = load_state(out / "state", "cik")
    assert not run.done and len(run.evaluations) < 200
    done = _cli([*args, "--out", str(out)])
    assert done.wait() == 0, done.communicate()[1][-2000:]
    ref = tmp_path / "ref"
    assert main([*args, "--out", str(ref)]) == 0
    a = json.loads((out / "tuning.json").read_text())
    b = json.loads((ref / "tuning.json").read_text())
    assert a["best"] == b["best"]
    assert a["methods"]["cik"]["evaluations"] == b["methods"]["cik"]["evaluations"]
    assert (out / "heldout.csv").read_text() == (ref / "heldout.csv").read_text()


@pytest.mark.parametrize("workers", ["1", "2"])  # a generation in 1 task, or in 2 of 5
def test_on_a_local_dask_cluster_gives_the_same_evaluations(tmp_path, workers):
    args = ["tune", "--quick", "--budget", "12", "--method", "cik"]
    assert main([*args, "--out", str(tmp_path / "here")]) == 0
    assert main([*args, "--workers", workers, "--out", str(tmp_path / "dask")]) == 0
    a = json.loads((tmp_path / "here" / "tuning.json").read_text())
    b = json.loads((tmp_path / "dask" / "tuning.json").read_text())
    assert a["methods"] == b["methods"] and a["best"] == b["best"]


def test_seeds_on_dask_give_each_seed_what_one_seed_gives_here(tmp_path):
    args = ["tune", "--quick", "--budget", "4", "--method", "cik,rrbsi-afstik", "--space", "both",
            "--aggregate", "cvar:0.4", "--frozen"]  # fmt: skip
    assert main([*args, "--seeds", "0-1", "--workers", "2", "--out", str(tmp_path / "s")]) == 0
    assert main([*args, "--seed", "1", "--out", str(tmp_path / "one")]) == 0
    a = json.loads((tmp_path / "s" / "seed1" / "tuning.json").read_text())
    b = json.loads((tmp_path / "one" / "tuning.json").read_text())
    assert list(a["methods"]) == ["cik", "rrbsi-afstik", "rrbsi-afstik-reduced"]
    assert a["methods"] == b["methods"] and a["best"] == b["best"]
    assert a["settings"]["aggregate"] == "cvar:0.4" and (tmp_path / "s" / "seed0").is_dir()
    with open(tmp_path / "s" / "seed1" / "heldout.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    frozen = {r["method"] for r in rows if r["tuned"] == "frozen"}
    assert frozen == {"rrbsi-afstik", "rrbsi-afstik-reduced"}
    assert (tmp_path / "s" / "seed1" / "heldout.csv").read_text() == (
        tmp_path / "one" / "heldout.csv"
    ).read_text()
