"""pink and mink tuned alike: their space, ``afstik tune --method cik,pink,mink``, reruns."""

import csv
import json
from dataclasses import replace

import numpy as np
import pytest

from afstik.cli import main
from afstik.errors import InputError

pytest.importorskip("pink")
pytest.importorskip("mink")
pytest.importorskip("cma")


def test_peer_space_shares_afstiks_gain_boxes():
    from afstik.peers import DEFAULT_GAINS
    from afstik.tuning.spaces import KD_BOX, KP_BOX, TASK_GAIN_BOX, space_for

    cik = {p.name: p for p in space_for("cik").params}
    for peer in ("pink", "mink"):
        s = space_for(peer)
        assert s.names == ("task_gain", "kp", "kd")
        p = {q.name: q for q in s.params}
        for name in ("kp", "kd"):
            assert (p[name].kind, p[name].lo, p[name].hi) == (cik[name].kind, cik[name].lo,
                                                              cik[name].hi)  # fmt: skip
        assert (p["kp"].lo, p["kp"].hi, p["kd"].lo, p["kd"].hi) == (*KP_BOX, *KD_BOX)
        assert (p["task_gain"].kind, p["task_gain"].lo, p["task_gain"].hi) == (
            "log",
            *TASK_GAIN_BOX,
        )
        assert s.default_params() == {"method": peer, **DEFAULT_GAINS}
        got = s.decode(s.default_u())
        assert all(abs(got[k] - v) <= 1e-9 * v for k, v in DEFAULT_GAINS.items())
        # the box's ends: the libraries take a gain in [0, 1]
        assert s.decode(np.ones(3))["task_gain"] == 1.0
        assert s.decode(np.zeros(3))["task_gain"] == pytest.approx(1e-3)


def test_bad_peer_names_and_targets_are_one_line_errors(capsys, tmp_path):
    from afstik.cli.tune import parse_methods

    assert parse_methods("all,pink,mink")[-2:] == ["pink", "mink"]
    assert "pink" not in parse_methods("all")
    with pytest.raises(InputError, match="--method"):
        parse_methods("cik,pinky")
    for argv in (["--robot", "panda", "--plant", "mujoco", "--method", "cik,pinky"],
                 ["--robot", "planar2", "--method", "mink"],
                 ["--robot", "panda", "--task", "pose", "--method", "pink"]):  # fmt: skip
        assert main(["tune", "--quick", *argv, "--out", str(tmp_path / "t")]) == 2
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and err.startswith("afstik: error: --")
        assert "Traceback" not in err
    assert not (tmp_path / "t").exists()  # refused before anything is written


def test_make_peer_refuses_bad_gains():
    from afstik.kinematics.urdf import load_robot
    from afstik.peers import make_peer

    panda = load_robot("panda")
    with pytest.raises(InputError, match="task_gain"):
        make_peer("pink", panda, task_gain=1.5)
    with pytest.raises(InputError, match="kp"):
        make_peer("mink", panda, kp=-1.0)
    with pytest.raises(InputError, match="peer"):
        make_peer("pinky", panda)


def _short(original):
    """Scenario sets cut to two training runs and one of each held-out set, 0.15 s each."""

    def scenario_set(name, robot, seed=0, quick=False, task=None, plant="kinematic"):
        sets = original(name, robot, seed, quick, task, plant)[: 2 if name == "train" else 1]
        return [replace(ts, scenario=replace(ts.scenario, duration=0.15)) for ts in sets]

    return scenario_set


@pytest.fixture(scope="module")
def tuned(tmp_path_factory):
    import afstik.tuning.report as report
    import afstik.tuning.scenarios as scenarios

    mp = pytest.MonkeyPatch()
    short = _short(scenarios.scenario_set)
    mp.setattr(scenarios, "scenario_set", short)
    mp.setattr(report, "scenario_set", short)
    out = tmp_path_factory.mktemp("tune-peers")
    try:
        code = main(["tune", "--quick", "--budget", "3", "--robot", "panda", "--plant", "mujoco",
                     "--method", "cik,pink,mink", "--out", str(out), "--quiet"])  # fmt: skip
        assert code == 0
        yield out, short
    finally:
        mp.undo()


@pytest.mark.parametrize("peer", ["pink", "mink"])
def test_best_peer_file_reproduces_its_heldout_rows(tuned, peer):
    from afstik.peers import DEFAULT_GAINS
    from afstik.tuning.objective import run_metrics
    from afstik.tuning.peer_runs import load_best, peer_docs

    out, short = tuned
    best = load_best(out / f"best_{peer}.toml")
    assert (best["method"], best["robot"], best["plant"]) == (peer, "panda", "mujoco")
    doc = json.loads((out / "tuning.json").read_text())
    assert doc["methods"][peer]["count"] == 3
    assert {k: best[k] for k in DEFAULT_GAINS} == pytest.approx(
        {k: doc["best"][peer][k] for k in DEFAULT_GAINS}, rel=1e-15)  # fmt: skip
    with open(out / "heldout.csv", newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["method"] == peer]
    assert {(r["set"], r["tuned"]) for r in rows} == {
        (s, t) for s in ("test", "ood", "paper") for t in ("no", "yes")}  # fmt: skip
    for tuned_, params in (("yes", best), ("no", {"method": peer, **DEFAULT_GAINS})):
        for set_name in ("test", "ood", "paper"):
            (ts,) = short(set_name, "panda", 0, True, "position", "mujoco")
            (row,) = [r for r in rows if r["set"] == set_name and r["tuned"] == tuned_]
            (d,) = peer_docs([ts.scenario], params)
            assert d["status"] == row["status"]  # 0.15 s: "degraded" (no samples after 2 s)
            assert run_metrics(d)["IAE"] == pytest.approx(float(row["IAE"]), rel=1e-9, abs=0)


def test_afstiks_rows_beside_the_peers_are_their_own(tuned):
    """The peers' documents are merged in order: CIK's default rows are its batch runs."""
    from afstik.studies.batch import run_batch
    from afstik.tuning.objective import run_metrics

    out, short = tuned
    with open(out / "heldout.csv", newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["method"] == "cik" and r["tuned"] == "no"]
    for set_name in ("test", "ood", "paper"):
        (ts,) = short(set_name, "panda", 0, True, "position", "mujoco")
        (row,) = [r for r in rows if r["set"] == set_name]
        (d,) = run_batch([ts.scenario]).runs
        assert run_metrics(d)["IAE"] == pytest.approx(float(row["IAE"]), rel=1e-12, abs=0)
    text = (out / "best_pink.toml").read_text()
    assert "task-gain = " in text and "load_best" in text


@pytest.mark.parametrize("peer", ["pink", "mink"])
def test_a_peer_evaluation_on_the_lean_loop_is_the_readable_loops(monkeypatch, peer):
    """The Panda MuJoCo training set (every class, cut to 0.3 s): the same objective value and
    scores on the lean loop (``BACKEND = "auto"``) as with the readable loop forced."""
    import afstik.tuning.peer_runs as peer_runs
    from afstik.tuning.objective import Objective
    from afstik.tuning.scenarios import scenario_set
    from afstik.tuning.spaces import space_for

    train = [replace(ts, scenario=replace(ts.scenario, duration=0.3))
             for ts in scenario_set("train", "panda", 0, False, "position", "mujoco")]  # fmt: skip
    params = space_for(peer).default_params()
    assert peer_runs.BACKEND == "auto"
    lean = Objective(train, "iae", aggregate="cvar:0.2").evaluate(params)
    (doc,) = peer_runs.peer_docs([train[0].scenario], params)
    assert doc["backend"] == "lean"
    monkeypatch.setattr(peer_runs, "BACKEND", "python")
    readable = Objective(train, "iae", aggregate="cvar:0.2").evaluate(params)
    assert np.isfinite(lean.value) and lean.status == "ok"
    assert (lean.value, lean.status, lean.scores) == (readable.value, readable.status,
                                                      readable.scores)  # fmt: skip
