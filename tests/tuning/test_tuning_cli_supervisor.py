"""``afstik tune --supervisor FILE``: the user's spec tuned, its files, the run file, bad input."""

import csv
import json
import tomllib

import pytest

from afstik.cli import main
from afstik.fuzzy import formats
from afstik.fuzzy.spec import example_spec
from afstik.tuning.objective import Objective
from afstik.tuning.optimizer import load_state, tune_task
from afstik.tuning.scenarios import scenario_set
from afstik.tuning.spec import DEFAULT_AGGREGATE, tune_spec

METHOD = "rrbsi-afstik"  # the default method with --supervisor


@pytest.fixture(scope="module")
def given(tmp_path_factory):
    path = tmp_path_factory.mktemp("spec") / "mine.toml"
    path.write_text(formats.dumps(example_spec(), "toml"))
    return path


@pytest.fixture(scope="module")
def tuned(given, tmp_path_factory):
    out = tmp_path_factory.mktemp("tune-sup")
    assert main(["tune", "--supervisor", str(given), "--quick", "--budget", "12", "--frozen",
                 "--out", str(out)]) == 0  # fmt: skip
    return out


@pytest.fixture(scope="module")
def train_objective():
    # the tune's own objective: its default aggregate
    return Objective(scenario_set("train", "planar2", seed=0, quick=True), "iae",
                     aggregate=DEFAULT_AGGREGATE)  # fmt: skip


def _evaluations(out) -> list:
    doc = json.loads((out / "tuning.json").read_text())
    assert list(doc["methods"]) == [METHOD]
    return doc["methods"][METHOD]["evaluations"]


def test_the_tuned_spec_keeps_the_structure_and_loads(tuned, given):
    spec = formats.load(given)
    best = formats.load(tuned / f"best_{METHOD}.supervisor.toml")
    assert [(i.kind, i.size, i.labels) for i in best.inputs] == [
        (i.kind, i.size, i.labels) for i in spec.inputs
    ]
    assert (best.rules, best.output_labels, best.kd_mode, best.output) == (
        spec.rules, spec.output_labels, spec.kd_mode, spec.output)  # fmt: skip
    doc = json.loads((tuned / "tuning.json").read_text())
    assert doc["settings"]["supervisor"] == spec.to_dict()
    assert doc["best"][METHOD]["supervisor"] == best.to_dict()
    with open(tuned / "heldout.csv", newline="") as fh:
        assert {r["tuned"] for r in csv.DictReader(fh)} == {"no", "yes", "frozen"}
    evs = _evaluations(tuned)
    assert len(evs) == 12 and evs[0]["params"] == {"method": METHOD, **{
        "supervisor": spec.to_dict()}}  # the spec as given is evaluated first  # fmt: skip


def test_never_worse_than_the_given_spec_on_the_training_objective(tuned, given,
                                                                   train_objective):  # fmt: skip
    evs = _evaluations(tuned)
    mine = train_objective.evaluate({"method": METHOD, "supervisor": formats.load(given)})
    assert evs[0]["objective"] == mine.value
    best = formats.load(tuned / f"best_{METHOD}.supervisor.toml")
    again = train_objective.evaluate({"method": METHOD, "supervisor": best})
    assert again.value == min(e["objective"] for e in evs) <= mine.value


def test_the_run_file_reproduces_the_heldout_paper_row(tuned, tmp_path):
    cfg = tuned / f"best_{METHOD}.toml"
    doc = tomllib.loads(cfg.read_text())
    assert doc == {"robot": "planar2", "method": METHOD,
                   "supervisor": f"best_{METHOD}.supervisor.toml"}  # fmt: skip
    assert main(["run", "--config", str(cfg), "--out", str(tmp_path)]) == 0
    met = json.loads((tmp_path / "metrics.json").read_text())
    with open(tuned / "heldout.csv", newline="") as fh:
        (row,) = [r for r in csv.DictReader(fh) if r["set"] == "paper" and r["tuned"] == "yes"]
    for name in ("IAE", "ISE", "ITAE"):
        mine = met[name]["x"] + met[name]["y"]
        assert abs(mine - float(row[name])) <= 1e-9 * max(1.0, abs(mine))
    rms = (met["rms_after_transient"]["x"] ** 2 + met["rms_after_transient"]["y"] ** 2) ** 0.5
    assert abs(rms - float(row["rms_after_transient"])) <= 1e-9


def test_the_tuned_spec_tunes_again_from_where_it_ended(tuned, tmp_path):
    best = min(e["objective"] for e in _evaluations(tuned))
    out = tmp_path / "again"
    spec = str(tuned / f"best_{METHOD}.supervisor.toml")
    assert main(["tune", "--supervisor", spec, "--method", "afstik", "--quick", "--budget", "1",
                 "--out", str(out)]) == 0  # fmt: skip
    doc = json.loads((out / "tuning.json").read_text())
    assert doc["methods"]["afstik"]["evaluations"][0]["objective"] == best
    assert (out / "best_afstik.supervisor.toml").is_file()


def test_a_dask_seed_task_tunes_the_spec_it_is_given(given, tmp_path):
    spec = formats.load(given)
    tune = tune_spec({"method": "afstik", "budget": 2, "seed": 1, "aggregate": "mean",
                      "quick": True, "supervisor": spec})  # fmt: skip
    inp = {"spec": tune, "arm": "afstik", "state_dir": str(tmp_path)}
    assert tune_task(inp) == {"evaluations": 2}
    run = load_state(tmp_path, "afstik")
    assert run.evaluations[0]["params"] == {"method": "afstik", "supervisor": spec.to_dict()}


def test_another_spec_into_the_same_folder_is_refused(tuned, tmp_path, capsys):
    other = tmp_path / "other.toml"
    other.write_text(formats.dumps(example_spec().replace(tnorm="product"), "toml"))
    args = ["tune", "--supervisor", str(other), "--quick", "--budget", "12", "--out", str(tuned)]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "supervisor" in err


GOOD = formats.dumps(example_spec(), "toml")
BIG = formats.dumps(example_spec().replace(kp_centres=(50.0, 150.0, 400.0, 900.0, 2e5)), "toml")


@pytest.mark.parametrize(
    "text, extra, field",
    [
        (None, [], "--supervisor"),  # no such file
        ("kp = [1,\n", [], "mine.toml: not valid TOML"),
        (BIG, [], "mine.toml: kp"),  # a Kp gain outside the box
        ("name = 'x'\n", [], "mine.toml: inputs"),
        (GOOD, ["--method", "cik"], "--method"),
        (GOOD, ["--method", "all"], "--method"),
        (GOOD, ["--space", "reduced"], "--space"),
    ],
)
def test_bad_input_one_line_exit_2(text, extra, field, tmp_path, capsys):
    spec, out = tmp_path / "mine.toml", tmp_path / "o"
    if text is not None:
        spec.write_text(text)
    assert main(["tune", "--supervisor", str(spec), *extra, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and field in err and "Traceback" not in err
    assert not out.exists()  # refused before any folder is made


def test_without_supervisor_the_method_is_required(tmp_path, capsys):
    assert main(["tune", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--method" in err and "--supervisor" in err


def test_tune_toml_holds_the_spec_as_a_table(tuned, given):
    from afstik.tuning.spec import read_tune_spec

    spec = read_tune_spec(tuned / "tune.toml")
    assert spec.supervisor.to_dict() == formats.load(given).to_dict()
    assert spec.methods == (METHOD,) and spec.frozen and spec.budget == 12
    assert "[supervisor]" in (tuned / "tune.toml").read_text()
