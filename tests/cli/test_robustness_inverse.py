"""``--inverse`` on ``afstik robustness`` and ``afstik tune``; the qp row of the crossing study."""

from __future__ import annotations

import csv
import json
from dataclasses import replace

import pytest

from afstik.cli import EXIT_USAGE, main


def test_robustness_inverse_replaces_the_scenarios_own(tmp_path):
    pytest.importorskip("daqp")
    out = tmp_path / "rb"
    args = ["robustness", "--scenarios", "p2-exact,p2-near-base", "--methods", "cik"]
    args += ["--inverse", "qp,dls", "--duration", "0.3", "--no-figures", "--out", str(out)]
    assert main(args) == 0
    rows = list(csv.DictReader((out / "robustness.csv").open()))
    # p2-near-base runs dls and exact on its own: here qp and dls, on both scenarios
    assert [(r["scenario"], r["inverse"]) for r in rows] == [
        ("p2-exact", "qp"), ("p2-exact", "dls"), ("p2-near-base", "qp"), ("p2-near-base", "dls"),
    ]  # fmt: skip
    summary = json.loads((out / "summary.json").read_text())
    assert summary["counts"]["ok"] + summary["counts"]["degraded"] == 4
    assert "## Who wins where (DLS inverse" in (out / "robustness.md").read_text()


def test_robustness_qp_alone_ranks_on_qp(tmp_path):
    pytest.importorskip("daqp")
    out = tmp_path / "rb"
    args = ["robustness", "--scenarios", "p2-exact", "--methods", "cik,rrbsi-afstik"]
    args += ["--inverse", "qp", "--duration", "0.3", "--no-figures", "--out", str(out)]
    assert main(args) == 0
    md = (out / "robustness.md").read_text()
    assert "## Who wins where (QP inverse" in md
    assert "| p2-exact | none finished" not in md


@pytest.mark.parametrize(
    "args",
    [
        ["robustness", "--inverse", "qpp"],
        ["robustness", "--inverse", "qp,qp"],
        ["tune", "--method", "cik", "--inverse", "qpp"],
    ],
)
def test_bad_inverse_one_line_exit_2(tmp_path, capsys, args):
    rc = main([*args, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == EXIT_USAGE
    assert "--inverse" in err and err.count("\n") == 1


def test_tuning_objective_passes_the_inverse_through():
    pytest.importorskip("daqp")
    from afstik.tuning.objective import Objective
    from afstik.tuning.scenarios import scenario_set

    # an acceleration limit that binds: the qp step plans within it, DLS is clipped by it
    train = [replace(ts, scenario=replace(ts.scenario, duration=0.5, qdd_max=2.0))
             for ts in scenario_set("train", "planar2", quick=True)[:1]]  # fmt: skip
    obj = Objective(train, "iae", inverse="qp")
    assert [s.scenario.inverse for s in obj.scenarios] == ["qp"]
    qp = obj.evaluate({"method": "cik", "kp": 300.0, "kd": 300.0})
    dls = Objective(train, "iae").evaluate({"method": "cik", "kp": 300.0, "kd": 300.0})
    assert qp.status == dls.status == "ok"
    assert qp.value != dls.value  # the qp runs were scored, not the dls ones


def test_crossing_study_has_qp_rows():
    pytest.importorskip("daqp")
    from afstik.studies.experiments import CROSSING_QP_DT, crossing_study

    assert CROSSING_QP_DT == 1e-3
    rows = crossing_study(methods=("cik",), dts=(1e-3,), inverses=("dls",), window=(0.2, 0.3))
    assert [(r["inverse"], r["dt"]) for r in rows] == [("dls", 1e-3), ("qp", 1e-3)]
    assert all(r["status"] == "ok" for r in rows)
    # no limit is active on planar2 here, so the constrained step is the DLS step
    dls, qp = rows
    assert qp["max_abs_e_window"] == pytest.approx(dls["max_abs_e_window"], rel=1e-9, abs=1e-15)
