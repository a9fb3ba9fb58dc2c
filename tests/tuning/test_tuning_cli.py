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


def test_tune_toml_repeats_the_tune(tuned, tmp_path):
    again = tmp_path / "again"
    assert main(["tune", "--config", str(tuned / "tune.toml"), "--out", str(again)]) == 0
    a = json.loads((tuned / "tuning.json").read_text())
    b = json.loads((again / "tuning.json").read_text())
    assert a["methods"] == b["methods"] and a["best"] == b["best"]
    names = sorted(p.name for p in tuned.glob("best_*.toml"))
    assert names and names == sorted(p.name for p in again.glob("best_*.toml"))
    for name in [*names, "heldout.csv", "tune.toml"]:
        assert (again / name).read_bytes() == (tuned / name).read_bytes(), name


def test_flags_override_the_config_file(tuned, tmp_path):
    from afstik.tuning.spec import read_tune_spec

    spec = read_tune_spec(tuned / "tune.toml")
    assert spec.methods == ("cik", "csosm-aik", "rrbsi-afstik") and spec.budget == 3
    assert spec.quick and spec.seed == 0
    out = tmp_path / "o"
    assert main(["tune", "--config", str(tuned / "tune.toml"), "--method", "cik", "--seed", "2",
                 "--out", str(out)]) == 0  # fmt: skip
    mine = read_tune_spec(out / "tune.toml")
    assert mine.methods == ("cik",) and mine.seed == 2 and mine.budget == 3 and mine.quick


@pytest.mark.parametrize(
    "text, field",
    [
        ("method = ['cik']\nbudgte = 3\n", "bad.toml: key 'budgte'"),
        ("method = ['cik']\nbudget = 0\n", "bad.toml: budget"),
        ("method = ['tik']\n", "bad.toml: method"),
        ("method = ['cik']\nquick = 'yes'\n", "bad.toml: quick"),
        ("method = ['cik']\naggregate = 'median'\n", "bad.toml: aggregate"),
        ("method = ['cik'\n", "bad.toml: not valid TOML"),
        ("method = ['cik']\nnullspace = 'centring'\n", "bad.toml: nullspace"),
        ("method = ['cik']\nrobot = 'panda'\nnullspace = 'nope'\n", "bad.toml: nullspace"),
    ],
)
def test_a_bad_config_file_is_one_line_exit_2(text, field, tmp_path, capsys):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    assert main(["tune", "--config", str(cfg), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and field in err and "Traceback" not in err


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
        (["--method", "cik", "--nullspace", "centring"], "--nullspace"),  # a planar arm
        (["--method", "cik", "--robot", "panda", "--nullspace", "up"], "--nullspace"),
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
    assert a["best"] == b["best"] and a["methods"] == b["methods"]
    assert a["methods"]["cik"]["evaluations"] == b["methods"]["cik"]["evaluations"]
    for name in ("heldout.csv", "best_cik.toml", "tune.toml"):  # but the command in a comment
        assert _uncommented(out / name) == _uncommented(ref / name), name


def _uncommented(path: Path) -> list:
    return [line for line in path.read_text().splitlines() if not line.startswith("#")]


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
    from afstik.tuning.spec import read_tune_spec

    assert read_tune_spec(tmp_path / "s" / "tune.toml").seeds == (0, 1)
    one = (tmp_path / "one" / "tune.toml").read_text()
    assert (tmp_path / "s" / "seed1" / "tune.toml").read_text() == one
    with open(tmp_path / "s" / "seed1" / "heldout.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    frozen = {r["method"] for r in rows if r["tuned"] == "frozen"}
    assert frozen == {"rrbsi-afstik", "rrbsi-afstik-reduced"}
    assert (tmp_path / "s" / "seed1" / "heldout.csv").read_text() == (
        tmp_path / "one" / "heldout.csv"
    ).read_text()


def test_a_tune_with_another_inverse_writes_it_into_the_best_file(tmp_path):
    """The held-out runs took ``--inverse qp``: the best file alone repeats the paper row."""
    out = tmp_path / "t"
    assert main(["tune", "--quick", "--budget", "2", "--method", "cik", "--inverse", "qp",
                 "--out", str(out)]) == 0  # fmt: skip
    cfg = out / "best_cik.toml"
    assert tomllib.loads(cfg.read_text())["inverse"] == "qp"
    assert main(["run", "--config", str(cfg), "--out", str(tmp_path / "r")]) == 0
    met = json.loads((tmp_path / "r" / "metrics.json").read_text())
    with open(out / "heldout.csv", newline="") as fh:
        (row,) = [r for r in csv.DictReader(fh) if r["scenario"] == "paper-planar2-figure-eight"
                  and r["tuned"] == "yes"]  # fmt: skip
    mine = met["IAE"]["x"] + met["IAE"]["y"]
    assert abs(mine - float(row["IAE"])) <= 1e-9 * max(1.0, abs(mine))
