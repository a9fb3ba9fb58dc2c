import csv
import json

import numpy as np
import pytest

from afstik.studies.experiments import (
    EXPERIMENTS,
    PAPER_TABLES,
    error_dynamics_poles,
    reproduce,
    rule_base_agreement,
)


def test_paper_setups():
    p2, p3 = EXPERIMENTS["planar2"], EXPERIMENTS["planar3"]
    assert p2.duration == 80.0 and p2.q0 == pytest.approx((0.0, 0.9 * np.pi))
    assert p3.duration == pytest.approx(12 * np.pi)
    assert p3.kinematics().fk(np.array(p3.q0)) == pytest.approx([0.0, 1.0, 0.0], abs=1e-12)


def test_rule_base_agreement_is_measured():
    r = rule_base_agreement(n=201)
    assert r["product"]["max_abs_diff_7_vs_49"] < 1e-9
    assert r["product"]["max_abs_diff_16_vs_49"] < 1e-9
    assert r["min"]["max_abs_diff_7_vs_49"] > 10.0


def test_slow_pole_near_minus_one():
    for row in error_dynamics_poles():
        if row["K"] >= 100:
            assert row["slow_time_constant_s"] == pytest.approx(1.0, rel=0.02)
            assert row["critical_time_constant_s"] < 0.1


def test_reproduce_writes_every_file(tmp_path):
    msgs = []
    reproduce(tmp_path, duration=0.2, progress=msgs.append)
    expected = {
        "table4.csv",
        "table5.csv",
        "tables.md",
        "rule_bases.json",
        "error_dynamics.json",
        "summary.json",
    }
    names = {p.name for p in tmp_path.iterdir()}
    assert expected <= names
    figs = {n for n in names if n.endswith(".png")}
    assert len(figs) == 12
    rows = list(csv.DictReader(open(tmp_path / "table4.csv")))
    assert [r["method"] for r in rows][:5] == [
        "cik",
        "csosm-aik",
        "afstik",
        "rrb-afstik",
        "rrbsi-afstik",
    ]
    assert {"IAE_x", "IAE_y", "ISE_x", "ITAE_y"} <= set(rows[0])
    assert "IAE_phi" in next(csv.DictReader(open(tmp_path / "table5.csv")))
    md = (tmp_path / "tables.md").read_text()
    assert "| rrbsi-afstik | paper | 65.5 | 60.6 |" in md
    assert json.loads((tmp_path / "summary.json").read_text())["experiments"]
    assert any("[14/14]" in m for m in msgs)  # 7 rows x 2 experiments
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_paper_tables_are_transcribed():
    assert PAPER_TABLES["table5"]["csosm-aik"]["IAE"] == (83.004, 67.35)
    assert PAPER_TABLES["table4"]["cik"]["ITAE"] == (140.2, 138.2)


def test_progress_bar_counts_every_planned_run(tmp_path):
    """reproduce tells the bar how many runs it plans and ticks once per run."""
    from afstik.studies.experiments import CROSSING_RUNS, VARIANTS, planned_runs

    class Bar:
        total, done = None, 0

        def set_total(self, n):
            self.total = n

        def advance(self, n=1):
            self.done += n

    runs = 2 * len(VARIANTS)  # every variant (incl. +critical, +increment) on both arms
    assert runs == 14
    assert planned_runs() == planned_runs(80.0) == runs + CROSSING_RUNS == 35
    assert planned_runs(2.0) == planned_runs(None, crossing=False) == runs
    bar = Bar()
    reproduce(tmp_path, duration=0.1, backend="python", bar=bar)
    assert bar.total == bar.done == runs
