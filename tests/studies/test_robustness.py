"""Reduced robustness studies: files, reuse of finished runs, saturation and delay reports."""

import csv
import json

import numpy as np
import pytest

from afstik.cli import main
from afstik.paths.planar import Circle
from afstik.sim.uncertainty import Uncertainty
from afstik.studies.robustness import COLUMNS, run_study
from afstik.studies.scenarios import SCENARIOS, RobustnessScenario


def test_reduced_study(tmp_path, monkeypatch):
    """A diverging scenario does not stop the others; every status is counted."""
    diverging = RobustnessScenario(
        "test-diverge", "starts exactly folded with the exact inverse", "singular", "planar2",
        Circle(cx=0.2, cy=0.0, radius=0.2), 0.2, q0=(0.0, np.pi), inverses=("exact",),
    )  # fmt: skip
    monkeypatch.setitem(SCENARIOS, "test-diverge", diverging)
    names = ["p2-exact", "test-diverge", "p2-figure8-tool", "p3-through-wrist"]
    summary = run_study(tmp_path, scenarios=names, duration=0.05)
    assert summary["complete"] and not summary["interrupted"]
    c = summary["counts"]
    assert c["unreachable"] == 1
    assert c["ok"] == 5 + 10
    assert c["diverged"] >= 1 and c["ok"] + c["diverged"] == 20
    assert summary["finished"] == summary["planned"] == 21 == sum(c.values())
    with open(tmp_path / "robustness.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == list(COLUMNS) and len(rows) == 21
    div = [r for r in rows if r["status"] == "diverged"]
    assert all(r["reason"].startswith("t = ") for r in div)
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert doc["counts"] == c
    md = (tmp_path / "robustness.md").read_text()
    assert "Who wins where" in md and "exact inverse vs DLS" in md
    for block in md.split("\n\n"):  # every Markdown table keeps its column count
        lines = [ln for ln in block.splitlines() if ln.startswith("|")]
        cells = {ln.replace("\\|", "").count("|") for ln in lines}
        assert len(cells) <= 1, block
    for name in ["p2-exact", "p3-through-wrist"]:
        assert (tmp_path / "figures" / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        for m in ("cik", "rrbsi-afstik"):
            run = json.loads((tmp_path / "runs" / name / f"{m}-dls" / "metrics.json").read_text())
            assert run["status"] == "ok" and run["settings"]["scenario"] == name
    assert (tmp_path / "figures" / "overview.png").is_file()


def test_true_error_excludes_measurement_noise():
    from afstik.studies.robustness import run_scenario_method

    sc = SCENARIOS["p2-noise"]
    res, plant = run_scenario_method(sc, "cik", duration=0.2)
    true_e = np.array([xd - plant.fk(q) for xd, q in zip(res.x_d, res.q, strict=True)])
    assert not np.allclose(true_e, res.e)  # the controller saw noisy errors
    assert np.std(res.e - true_e) == pytest.approx(0.001, rel=0.1)


def test_cli_robustness_list_and_quick(tmp_path, capsys):
    assert main(["robustness", "--list"]) == 0
    assert "p2-through-base" in capsys.readouterr().out
    code = main(
        ["robustness", "--out", str(tmp_path), "--scenarios", "p2-tool", "--methods",
         "cik,rrbsi-afstik", "--duration", "0.02", "--no-figures", "--quiet"]
    )  # fmt: skip
    out = capsys.readouterr().out
    assert code == 0 and "2 runs (2 ok)" in out


def test_uncertainty_describe():
    assert Uncertainty().describe() == "exact"
    assert "tool +0.15 m" in Uncertainty(tool_extension=0.15).describe()


def test_rerun_reuses_finished_runs_and_recomputes_missing_ones(tmp_path):
    kw = {"scenarios": ["p2-exact", "p2-figure8-tool"], "methods": ["cik", "rrbsi-afstik"],
          "duration": 0.05, "figures": False}  # fmt: skip
    first = run_study(tmp_path, **kw)
    assert first["chunks"]["computed"] == 4 and first["chunks"]["reused"] == 0
    csv_bytes = (tmp_path / "robustness.csv").read_bytes()
    chunk_files = sorted((tmp_path / "chunks").glob("chunk-*.npz"))
    assert len(chunk_files) == 4
    chunk_files[1].unlink()
    again = run_study(tmp_path, **kw)
    assert again["chunks"] == {**first["chunks"], "reused": 3, "computed": 1}
    assert again["counts"] == first["counts"] and again["finished"] == first["finished"] == 3
    assert (tmp_path / "robustness.csv").read_bytes() == csv_bytes


def test_study_reports_saturations_and_delay(tmp_path):
    summary = run_study(tmp_path, scenarios=["p2-sat-qdd", "p2-delay-5ms"], methods=["cik"],
                        figures=False)  # fmt: skip
    assert summary["counts"]["ok"] + summary["counts"]["diverged"] == 2
    with open(tmp_path / "robustness.csv", newline="") as fh:
        rows = {r["scenario"]: r for r in csv.DictReader(fh)}
    assert int(rows["p2-sat-qdd"]["qdd_saturations"]) > 0
    assert rows["p2-sat-qdd"]["qd_saturations"] == "0"
    assert rows["p2-delay-5ms"]["qdd_saturations"] == ""  # no limits, only the delay
    md = (tmp_path / "robustness.md").read_text()
    assert "## Actuator limits and delay" in md and "| p2-delay-5ms | delay 5 samples | cik |" in md
    run = json.loads((tmp_path / "runs" / "p2-delay-5ms" / "cik-dls" / "metrics.json").read_text())
    assert run["settings"]["delay_steps"] == 5 and run["actuators"]["delay_s"] == 0.005
