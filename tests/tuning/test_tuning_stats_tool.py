"""tools/tuning_stats.py: paired statistics, divergences, and the docs equal the committed files."""

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
COLS = ["set", "scenario", "method", "tuned", "status", "IAE", "ISE", "ITAE",
        "rms_after_transient"]  # fmt: skip


@pytest.fixture(scope="module")
def tool(load_tool):
    return load_tool("tuning_stats")


def _tune_folder(root: Path, seed: int, iae) -> Path:
    """A tune folder: cik and rrbsi-afstik on 6 test and 6 ood scenarios; ``iae(seed, i, m)``."""
    d = root / f"seed{seed}"
    d.mkdir(parents=True)
    settings = {"robot": "planar2", "seed": seed, "metric": "IAE", "budget": 3,
                "objective": "iae", "aggregate": "cvar:0.2", "command": "x"}  # fmt: skip
    evs = {m: {"evaluations": [{"index": i, "objective": 3.0 - i} for i in range(3)]}
           for m in ("cik", "rrbsi-afstik")}  # fmt: skip
    (d / "tuning.json").write_text(json.dumps({"settings": settings, "methods": evs}))
    with open(d / "heldout.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(COLS)
        for st in ("test", "ood"):
            for i in range(6):
                for m in ("cik", "rrbsi-afstik"):
                    v = iae(seed, i, m)
                    status = "ok" if math.isfinite(v) else "diverged"
                    w.writerow([st, f"{st}-delay-{i:02d}", m, "yes", status, v, 0, 0, 0])
                    w.writerow([st, f"{st}-delay-{i:02d}", m, "no", "ok", 9.0, 0, 0, 0])
                    if m != "cik":  # adaptation doubles the error: frozen is half as large
                        f = v / 2 if math.isfinite(v) else 1.0
                        w.writerow([st, f"{st}-delay-{i:02d}", m, "frozen", "ok", f, 0, 0, 0])
        for m in ("cik", "rrbsi-afstik"):
            w.writerow(["paper", "paper-planar2-figure-eight", m, "yes", "ok",
                        1.0 + seed + (m == "cik"), 0, 0, 0])  # fmt: skip
    return d


def test_collect_then_write_gives_paired_statistics_and_divergences(tool, tmp_path):
    def iae(seed, i, m):
        if m == "cik":
            return math.inf if (seed, i) == (0, 0) else 1.0 + 0.1 * i + seed
        return 0.5 * (1.0 + 0.1 * i + seed)

    dirs = [_tune_folder(tmp_path / "tunes", s, iae) for s in range(3)]
    tool.collect(dirs, tmp_path / "study" / "planar2")
    text = tool.section(tmp_path / "study")
    assert "| test | **all** | 1/18 | 0/18 |" in text  # cik diverged once (seed 0, scenario 0)
    assert "| paper | **all** | 0/3 | 0/3 |" in text
    row = next(ln for ln in text.splitlines() if ln.startswith("| delay | rrbsi-afstik |"))
    assert row.startswith("| delay | rrbsi-afstik | 0.5 [0.5, 0.5] | 100% | ")
    assert row.endswith("| 18 | better |")
    paper = next(ln for ln in text.splitlines() if ln.startswith("| paper | rrbsi-afstik | 0."))
    assert paper.endswith("| 3 | better |")  # one scenario per seed: 3 pairs
    # tuned over default (9.0), pooled over the classes of the set: every ratio below 1
    default = next(ln for ln in text.splitlines() if ln.startswith("| test | cik | 0."))
    # the diverged tuned cik run counts as a loss: 17 wins of 18 pairs
    assert default.endswith("| 94% | 0.0019 | 18 | better |")
    # the frozen gains do twice as well: adaptation hurt, tuned / frozen = 2
    frozen = [ln for ln in text.splitlines() if ln.startswith("| test | rrbsi-afstik | 2 [2, 2]")]
    assert len(frozen) == 1 and frozen[0].endswith("| 18 | worse |")
    settings = json.loads((tmp_path / "study" / "planar2" / "settings.json").read_text())
    assert settings["seeds"] == [0, 1, 2] and settings["aggregate"] == "cvar:0.2"
    rows = tool.read_csv(tmp_path / "study" / "planar2" / "heldout.csv.gz")
    assert len(rows) == 3 * (2 * 6 * 5 + 2) and rows[0]["seed"] == "0"
    again = tmp_path / "again"
    tool.collect(dirs, again)
    for name in ("heldout.csv.gz", "curves.csv.gz", "settings.json"):  # byte for byte
        assert (again / name).read_bytes() == (tmp_path / "study" / "planar2" / name).read_bytes()
    c = tool.curves(tmp_path / "study" / "planar2")
    assert c["cik"].shape == (3, 3) and c["cik"][0].tolist() == [3.0, 2.0, 1.0]


def test_no_difference_where_the_interval_straddles_one(tool):
    arm = {(s, f"t{i}"): 1.25 if (s + i) % 2 else 0.8 for s in range(4) for i in range(6)}
    cik = dict.fromkeys(arm, 1.0)
    st = tool.paired_stats(arm, cik)
    assert st["lo"] < 1 < st["hi"] and tool.verdict(st) == "no difference found"
    assert st["win"] == pytest.approx(0.5) and st["p"] > 0.5
    fewer = tool.paired_stats({k: v for k, v in arm.items() if k != (0, "t0")}, cik)
    assert fewer["n"] == 23 and tool.verdict(fewer) == "no difference found"


def test_the_budget_rule_reads_the_last_quarter_of_the_median_curve(tool):
    flat = np.array([[4.0, 2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]] * 3)
    late = flat.copy()
    late[:, -1] = 0.9  # a 10 % gain in the last quarter (evaluations 7-8)
    assert tool.change(np.median(flat, axis=0)) == 0.0
    assert tool.change(np.median(late, axis=0)) == pytest.approx(-0.1)
    assert "the budget is enough" in tool.budget_verdict({"cik": flat})
    verdict = tool.budget_verdict({"cik": flat, "afstik": late})
    assert "not enough" in verdict and ": afstik." in verdict
    table = tool.budget_table({"cik": flat, "afstik": late})
    assert table[0].endswith("| change over evaluations 7-8 |")
    assert table[2:] == ["| cik | 0.0% |", "| afstik | -10.0% |"]  # no CURVE_AT below 8


def test_the_budget_rule_is_applied_to_each_budget_tried(tool, monkeypatch):
    monkeypatch.setattr(tool, "TRIED", (8, 16))
    curve = np.array([[4.0, 2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.9] + [0.9] * 8] * 3)
    table = tool.budget_table({"afstik": curve})
    assert table[0].endswith("| change over evaluations 7-8 | change over evaluations 13-16 |")
    assert table[2] == "| afstik | -10.0% | 0.0% |"
    verdict = tool.budget_verdict({"afstik": curve})
    assert verdict.startswith("At 8 evaluations still improving") and "not enough for it" in verdict
    assert verdict.endswith(
        "At 16 evaluations no arm's median best objective improved by 1% or "
        "more over the last quarter of the budget: the budget is enough."
    )


def test_readme_summary_gives_each_arms_divergences_and_verdicts(tool, tmp_path):
    def iae(seed, i, m):
        if m == "cik":
            return math.inf if (seed, i) == (1, 2) else 1.0 + i + seed
        return (1.0 + i + seed) * (1.0 + 1e-3 * (-1) ** i)  # no clear difference

    dirs = [_tune_folder(tmp_path / "t", s, iae) for s in range(3)]
    tool.collect(dirs, tmp_path / "study" / "planar2")
    lines = tool.summary(tmp_path / "study").splitlines()
    assert lines[2].startswith("| planar2 (3 seeds) | held-out runs not ok (test · ood · paper)")
    assert lines[4] == "| cik | 1/18 · 1/18 · 0/3 | reference | reference | reference | 0.556 |"
    # test and ood straddle 1; on the paper's path tuned cik is 1 worse in every seed
    arm = lines[5].split(" | ")
    assert arm[:3] == ["| rrbsi-afstik", "0/18 · 0/18 · 0/3", "no difference in 1 of 1 classes"]
    assert arm[4] == "better"


def test_check_fails_when_a_number_in_the_doc_differs(tool, tmp_path):
    # 18 pairs: scipy's Wilcoxon is asymptotic (up to 13 pairs with ties it enumerates, slowly)
    dirs = [_tune_folder(tmp_path / "t", s, lambda s, i, m: 1.0 + i + (m == "cik"))
            for s in range(3)]  # fmt: skip
    tool.collect(dirs, tmp_path / "study" / "planar2")
    doc = tmp_path / "doc.md"
    doc.write_text(f"head\n{tool.BEGIN}\n{tool.END}\ntail\n")
    (tmp_path / "img").mkdir()
    assert tool.main(["write", str(tmp_path / "study"), "--doc", str(doc),
                      "--img", str(tmp_path / "img")]) == 0  # fmt: skip
    assert (tmp_path / "img" / "tuning_curves_planar2.png").stat().st_size > 0
    assert tool.main(["check", str(tmp_path / "study"), "--doc", str(doc)]) == 0
    doc.write_text(doc.read_text().replace("0/18", "1/18", 1))
    assert tool.main(["check", str(tmp_path / "study"), "--doc", str(doc)]) == 1
    readme = tmp_path / "README.md"
    readme.write_text(f"{tool.BEGIN}\n{tool.END}\n")
    args = [str(tmp_path / "study"), "--doc", str(doc), "--readme", str(readme)]
    assert tool.main(["write", *args, "--img", str(tmp_path / "img")]) == 0
    assert "| planar2 (3 seeds) |" in readme.read_text()
    assert tool.main(["check", *args]) == 0
    readme.write_text(readme.read_text().replace("3 seeds", "2 seeds"))
    assert tool.main(["check", *args]) == 1


def test_the_docs_tables_equal_the_committed_result_files(tool):
    args = ["check", str(ROOT / "study" / "tuning"), "--doc", str(ROOT / "docs" / "tuning.md"),
            "--readme", str(ROOT / "README.md")]  # fmt: skip
    assert tool.main(args) == 0


@pytest.fixture(scope="module")
def quick_tune(tmp_path_factory):
    from afstik.cli import main

    out = tmp_path_factory.mktemp("verify") / "tune"
    assert main(["tune", "--quick", "--budget", "3", "--method", "cik,rrbsi-afstik", "--frozen",
                 "--out", str(out)]) == 0  # fmt: skip
    return out


def test_verify_reruns_sampled_heldout_rows_of_a_quick_tune(tool, quick_tune, capsys):
    n, bad = tool.verify(quick_tune, sample=20, seed=1)
    assert n == 20 and bad == []
    assert tool.main(["verify", str(quick_tune), "--sample", "5"]) == 0
    assert "5 held-out rows" in capsys.readouterr().out


def test_verify_finds_a_changed_metric(tool, quick_tune, tmp_path, capsys):
    import shutil

    d = tmp_path / "t"
    shutil.copytree(quick_tune, d)
    with open(d / "heldout.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    rows[0]["IAE"] = repr(float(rows[0]["IAE"]) * (1 + 1e-7))
    with open(d / "heldout.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    n, bad = tool.verify(d, sample=len(rows))
    assert n == len(rows) and len(bad) == 1 and "IAE" in bad[0]
    assert tool.main(["verify", str(d), "--sample", str(len(rows))]) == 1
    assert "1 mismatches" in capsys.readouterr().out


def _group_folder(root: Path, seed: int, arms: tuple, budget: int, frozen: bool) -> Path:
    """One group's tune folder of one seed (the Panda study tunes its arms in three files)."""
    d = root / f"seed{seed}"
    d.mkdir(parents=True)
    settings = {"robot": "panda", "seed": seed, "metric": "IAE", "budget": budget,
                "objective": "iae", "aggregate": "cvar:0.2", "command": "x", "task": "position",
                "plant": "mujoco", "nullspace": "centring", "methods": list(arms),
                "frozen": frozen}  # fmt: skip
    evs = {m: {"evaluations": [{"index": i, "objective": 9.0 - i} for i in range(budget)]}
           for m in arms}  # fmt: skip
    (d / "tuning.json").write_text(json.dumps({"settings": settings, "methods": evs}))
    with open(d / "heldout.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(COLS)
        for i in range(4):
            for m in arms:
                v = (1.0 if m == "cik" else 0.8) * (1.0 + 0.1 * i + seed)
                w.writerow(["test", f"test-payload-{i:02d}", m, "yes", "ok", v, 0, 0, 0])
                w.writerow(["test", f"test-payload-{i:02d}", m, "no", "ok", 5.0, 0, 0, 0])
    return d


def test_groups_of_one_study_are_collected_seed_by_seed(tool, tmp_path):
    low, fuzzy = tmp_path / "low", tmp_path / "fuzzy"
    dirs = [_group_folder(low, s, ("cik", "mink"), 3, False) for s in (0, 1)]
    dirs += [_group_folder(fuzzy, s, ("rrbsi-afstik",), 5, True) for s in (0, 1)]
    out = tmp_path / "study" / "panda"
    tool.collect(dirs, out)
    settings = json.loads((out / "settings.json").read_text())
    assert settings["budgets"] == {"cik": 3, "mink": 3, "rrbsi-afstik": 5}
    assert settings["budget"] == 5 and len(settings["groups"]) == 2
    assert settings["seeds"] == [0, 1] and settings["nullspace"] == "centring"
    rows = tool.read_csv(out / "heldout.csv.gz")
    # seed 0's rows (both groups, low first as given), then seed 1's
    assert [r["seed"] for r in rows] == ["0"] * 24 + ["1"] * 24
    assert [r["method"] for r in rows[:2]] == ["cik", "cik"]
    assert rows[16]["method"] == "rrbsi-afstik"
    text = tool.section(tmp_path / "study")
    assert "budget 3 (cik, mink); 5 (rrbsi-afstik)" in text and "summed over x, y and z" in text
    row = next(ln for ln in text.splitlines() if ln.startswith("| payload | rrbsi-afstik |"))
    assert row.startswith("| payload | rrbsi-afstik | 0.8 [0.8, 0.8] | 100% | ")
    c = tool.curves(out)
    assert c["rrbsi-afstik"].shape == (2, 5) and c["mink"].shape == (2, 3)


def test_a_group_that_lacks_a_seed_is_refused(tool, tmp_path):
    dirs = [_group_folder(tmp_path / "low", s, ("cik",), 3, False) for s in (0, 1)]
    dirs += [_group_folder(tmp_path / "fuzzy", 0, ("rrbsi-afstik",), 5, True)]
    with pytest.raises(SystemExit, match=r"has seeds \[0\], another \[0, 1\]"):
        tool.collect(dirs, tmp_path / "out")
