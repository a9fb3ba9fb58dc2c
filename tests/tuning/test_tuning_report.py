"""heldout.md: a diverged reference is "diverged", never a ratio of 0; ties are ties."""

import math

from afstik.tuning.report import heldout_markdown, ratio_text, winners


def _rows(values: dict) -> list:
    """Held-out rows with IAE ``values[(method, tuned)]`` (inf: diverged) in one class."""
    out = []
    for (m, tuned), v in values.items():
        st = "ok" if math.isfinite(v) else "diverged"
        out.append({"set": "test", "cls": "delay", "scenario": "test-delay-00", "method": m,
                    "tuned": tuned, "status": st, "IAE": v})  # fmt: skip
    return out


def _table_row(md: str, heading: str) -> list:
    part = md[md.index(heading) :]
    row = next(ln for ln in part.splitlines() if ln.startswith("| delay |"))
    return [c.strip() for c in row.strip("|").split("|")]


def test_diverged_tuned_cik_prints_diverged():
    rows = _rows({("cik", "yes"): math.inf, ("cik", "no"): math.inf,
                  ("rrbsi-afstik", "yes"): 0.5, ("rrbsi-afstik", "no"): math.inf})  # fmt: skip
    md = heldout_markdown(rows, "IAE", {"robot": "planar2"})
    cells = _table_row(md, "## Tuned against tuned")
    assert cells[-2:] == ["rrbsi-afstik", "diverged (tuned cik)"]
    part = md[md.index("## Defaults against tuned") :]
    fz = next(ln for ln in part.splitlines() if ln.startswith("| delay | rrbsi-afstik |"))
    assert [c.strip() for c in fz.strip("|").split("|")][2:5] == [
        "diverged", "0.5", "diverged (default)"]  # fmt: skip


def test_ties_name_every_tied_method():
    rows = _rows({("cik", "yes"): 1.0, ("cik", "no"): 1.0,
                  ("csosm-aik", "yes"): 1.0, ("csosm-aik", "no"): 2.0})  # fmt: skip
    cells = _table_row(heldout_markdown(rows, "IAE", {}), "## Tuned against tuned")
    assert cells[-2:] == ["cik = csosm-aik", "1"]


def test_winners_and_ratio_text():
    assert winners({"a": 2.0, "b": 1.0}) == ["b"]
    assert winners({"a": math.inf, "b": math.inf}) == ["a", "b"]
    assert winners({"a": 1.0, "b": 1.0 + 1e-9}) == ["a"]
    assert ratio_text(3.0, math.inf, ref_name="x") == "diverged (x)"
    assert ratio_text(math.nan, 1.0) == "diverged"


def test_a_degraded_held_out_run_counts_as_not_ok_where_the_tables_say_diverged():
    rows = _rows({("cik", "yes"): 1.0, ("cik", "no"): 2.0})
    rows[0]["status"] = "degraded"  # held at its limits: scored as inf in the tables
    md = heldout_markdown(rows, "IAE", {})
    part = md[md.index("## Held-out runs not ok") :]
    row = next(ln for ln in part.splitlines() if ln.startswith("| test |"))
    assert row == "| test | 1/1 |"
