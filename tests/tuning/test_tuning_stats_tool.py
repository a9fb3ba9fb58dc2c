"""tools/tuning_stats.py: paired statistics, divergences, and the docs equal the committed files."""

import csv
import json
import math
from pathlib import Path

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
    return d


def test_collect_then_write_gives_paired_statistics_and_divergences(tool, tmp_path):
    def iae(seed, i, m):
        if m == "cik":
            return math.inf if (seed, i) == (0, 0) else 1.0 + 0.1 * i + seed
        return 0.5 * (1.0 + 0.1 * i + seed)

    dirs = [_tune_folder(tmp_path / "tunes", s, iae) for s in range(3)]
    tool.collect(dirs, tmp_path / "study" / "planar2")
    text = tool.section(tmp_path / "study")
    assert "| test | 1/18 | 0/18 |" in text  # cik diverged once in test (seed 0, scenario 0)
    row = next(ln for ln in text.splitlines() if ln.startswith("| delay |"))
    assert row.startswith("| delay | 0.5 [0.5, 0.5], win 100%, p ")
    assert row.endswith("n 18: better |")
    settings = json.loads((tmp_path / "study" / "planar2" / "settings.json").read_text())
    assert settings["seeds"] == [0, 1, 2] and settings["aggregate"] == "cvar:0.2"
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


def test_check_fails_when_a_number_in_the_doc_differs(tool, tmp_path):
    dirs = [_tune_folder(tmp_path / "t", s, lambda s, i, m: 1.0 + i + (m == "cik"))
            for s in range(2)]  # fmt: skip
    tool.collect(dirs, tmp_path / "study" / "planar2")
    doc = tmp_path / "doc.md"
    doc.write_text(f"head\n{tool.BEGIN}\n{tool.END}\ntail\n")
    (tmp_path / "img").mkdir()
    assert tool.main(["write", str(tmp_path / "study"), "--doc", str(doc),
                      "--img", str(tmp_path / "img")]) == 0  # fmt: skip
    assert (tmp_path / "img" / "tuning_curves_planar2.png").stat().st_size > 0
    assert tool.main(["check", str(tmp_path / "study"), "--doc", str(doc)]) == 0
    doc.write_text(doc.read_text().replace("0/12", "1/12", 1))
    assert tool.main(["check", str(tmp_path / "study"), "--doc", str(doc)]) == 1


def test_the_docs_tables_equal_the_committed_result_files(tool):
    args = ["check", str(ROOT / "study" / "tuning"), "--doc", str(ROOT / "docs" / "tuning.md")]
    assert tool.main(args) == 0
