"""tools/tuning_tables.py: the docs' study tables from tune folders, one seed or several."""

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
METHODS = ("cik", "csosm-aik", "rrbsi-afstik")


@pytest.fixture(scope="module")
def tool(load_tool):
    return load_tool("tuning_tables")


def _folder(root: Path, robot: str, seed: int, iae: dict) -> Path:
    """A tune folder whose tuned rows have the IAE ``iae[(class, method)]`` (None: diverged)."""
    d = root / f"seed{seed}" / robot
    d.mkdir(parents=True)
    cmd = f"afstik tune --method all --robot {robot} --seed {seed} --out /tmp/x/{robot}"
    settings = {"robot": robot, "seed": seed, "metric": "IAE", "command": cmd}
    (d / "tuning.json").write_text(json.dumps({"settings": settings}))
    rows = ["set,scenario,method,tuned,status,IAE,ISE,ITAE,rms_after_transient"]
    for (cls, m), v in iae.items():
        st, val = ("diverged", "nan") if v is None else ("ok", repr(v))
        s, name = ("paper", "paper-x") if cls == "paper" else ("test", f"test-{cls}-00")
        if cls.startswith("ood "):
            s, name = "ood", f"ood-{cls[4:]}-00"
        rows.append(f"{s},{name},{m},yes,{st},{val},0,0,0")
        rows.append(f"{s},{name},{m},no,ok,99.0,0,0,0")  # defaults: not counted
    (d / "heldout.csv").write_text("\n".join(rows) + "\n")
    (d / "heldout.md").write_text(f"# heldout {robot} {seed}\n\nCommand: x\n\n## Tuned\n\nrow\n")
    return d


def test_several_seeds_give_medians_ranges_and_win_counts(tool, tmp_path):
    seeds = [
        {("nominal", "cik"): 1.0, ("nominal", "csosm-aik"): 0.5, ("nominal", "rrbsi-afstik"): 2.0},
        {("nominal", "cik"): 2.0, ("nominal", "csosm-aik"): 4.0, ("nominal", "rrbsi-afstik"): 1.0},
        {("nominal", "cik"): 1.0, ("nominal", "csosm-aik"): 0.8, ("nominal", "rrbsi-afstik"): None},
    ]
    dirs = [_folder(tmp_path, "planar2", s, v) for s, v in enumerate(seeds)]
    text = tool.section(list(reversed(dirs)))  # order of the arguments does not matter
    row = next(line for line in text.splitlines() if line.startswith("| nominal | 1,"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[0] == "nominal"
    assert cells[1] == "1, 0/3"  # cik against itself
    assert cells[2] == "0.8 (0.5 to 2), 2/3"  # ratios 0.5, 2, 0.8
    assert cells[3] == "2 (0.5 to diverged), 1/3"  # ratios 2, 0.5, inf
    assert "### planar2 (seed 0)" in text
    # a seed whose tuned CIK diverged gives no ratios, and says so
    seeds.append({("nominal", "cik"): None, ("nominal", "csosm-aik"): 9.0,
                  ("nominal", "rrbsi-afstik"): None})  # fmt: skip
    dirs.append(_folder(tmp_path, "planar2", 3, seeds[-1]))
    row = next(line for line in tool.section(dirs).splitlines() if line.startswith("| nominal |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[1:3] == [
        "1 (diverged in 1), 0/4",
        "0.8 (0.5 to 2), 3/4",
    ]  # the lowest seed's heldout.md
    assert "--out study/seed0/planar2" in text
    assert "study/seed0/planar2 study/seed1/planar2 study/seed2/planar2 --write" in text


def test_one_seed_per_robot_keeps_the_short_form(tool, tmp_path):
    a = _folder(tmp_path, "planar2", 0, {("paper", "cik"): 2.0, ("paper", "rrbsi-afstik"): 1.0})
    b = _folder(tmp_path, "planar3", 0, {("paper", "cik"): 1.0, ("paper", "rrbsi-afstik"): 3.0})
    text = tool.section([a, b])
    assert "Across seeds" not in text
    assert (
        "| paper | rrbsi-afstik | 0.5 | 0.5 (rrbsi-afstik) | cik | 1 | 3 (rrbsi-afstik) |" in text
    )
    assert "--out study/planar3" in text


def test_write_replaces_only_the_marked_section(tool, tmp_path):
    doc = tmp_path / "doc.md"
    doc.write_text(f"head\n{tool.BEGIN}\nold\n{tool.END}\ntail\n")
    d = _folder(tmp_path, "planar2", 0, {("paper", "cik"): 2.0, ("paper", "rrbsi-afstik"): 1.0})
    assert tool.main([str(d), "--write", str(doc)]) == 0
    text = doc.read_text()
    assert text.startswith("head\n") and text.endswith("tail\n") and "old" not in text
    assert tool.main([str(tmp_path / "missing")]) == 2


def _summary_row(text: str, cls: str) -> list:
    """The cells of the summary table's row of ``cls`` (the one with a ``best tuned`` name)."""
    head = text.index("### Summary")
    row = next(ln for ln in text[head:].splitlines() if ln.startswith(f"| {cls} |"))
    return [c.strip() for c in row.strip("|").split("|")]


def test_a_diverged_reference_prints_diverged_not_zero(tool, tmp_path):
    d = _folder(tmp_path, "planar2", 0, {("delay", "cik"): None, ("delay", "csosm-aik"): 2.0,
                                         ("delay", "rrbsi-afstik"): 1.0})  # fmt: skip
    cells = _summary_row(tool.section([d]), "delay")
    assert cells[1:] == ["rrbsi-afstik", "diverged (tuned cik)",
                         "diverged (tuned cik) (rrbsi-afstik)"]  # fmt: skip


def test_ties_are_ties_in_the_summary_and_the_win_counts(tool, tmp_path):
    tie = {("nominal", "cik"): 2.0, ("nominal", "csosm-aik"): 1.0, ("nominal", "rrbsi-afstik"): 1.0}
    other = {("nominal", "cik"): 2.0, ("nominal", "csosm-aik"): 3.0,
             ("nominal", "rrbsi-afstik"): 1.0}  # fmt: skip
    dirs = [_folder(tmp_path, "planar2", 0, tie), _folder(tmp_path, "planar2", 1, other)]
    text = tool.section(dirs)
    assert _summary_row(text, "nominal")[1:3] == ["csosm-aik = rrbsi-afstik", "0.5"]
    row = next(ln for ln in text.splitlines() if ln.startswith("| nominal | 1,"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[2].endswith("0/2 (+1 tied)") and cells[3].endswith("1/2 (+1 tied)")


def test_ood_rows_are_grouped_by_class_apart_from_test(tool, tmp_path):
    iae = {("ood delay", "cik"): 2.0, ("ood delay", "csosm-aik"): 1.0,
           ("delay", "cik"): 1.0, ("delay", "csosm-aik"): 3.0}  # fmt: skip
    d = _folder(tmp_path, "planar2", 0, iae)
    text = tool.section([d])
    assert _summary_row(text, "ood delay")[1:3] == ["csosm-aik", "0.5"]
    assert _summary_row(text, "delay")[1:3] == ["cik", "1"]
