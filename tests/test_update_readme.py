"""tools/update_readme.py fills every block and value it writes, in the README and docs pages."""

import json
import re
from pathlib import Path

import pytest
from repo_tools import load_tool

ROOT = Path(__file__).resolve().parents[1]
TOOL = load_tool("update_readme")


BLOCKS = ("tables", "crossing", "headline", "bench", "robustness")
VALUES = ("rule_product", "rule_min", "rule16_min", "pole_tau")
CSV_HEAD = "method,IAE_x,IAE_y,rms_after_transient_x,rms_after_transient_y\n"


def _results(tmp_path: Path) -> Path:
    res = tmp_path / "results"
    res.mkdir()
    (res / "tables.md").write_text(
        "# Tables\n\n### Table 4: planar2\n\n| a |\n|---|\n| 1 |\n\n"
        "see (README, interpretation 16)\n\n### The singular crossing (planar2)\n\n| b |\n"
    )
    for table, scale in (("table4", 1.0), ("table5", 2.0)):
        rows = "".join(f"{m},{scale * 0.1},{scale * 0.2},0.001,0.002\n" for m in TOOL.METHODS)
        (res / f"{table}.csv").write_text(CSV_HEAD + rows)
    rules = {"product": {"max_abs_diff_7_vs_49": 5.7e-13}}
    rules["min"] = {"max_abs_diff_7_vs_49": 28.61, "max_abs_diff_16_vs_49": 1e-13}
    (res / "rule_bases.json").write_text(json.dumps(rules))
    (res / "error_dynamics.json").write_text(
        json.dumps([{"K": 1000.0, "slow_time_constant_s": 0.9991}])
    )
    rob = tmp_path / "robustness"
    rob.mkdir()
    (rob / "robustness.md").write_text("## Who wins where (DLS)\n\n| s | w |\n|---|---|\n\nrest\n")
    return res


def _pages(root: Path, blocks=BLOCKS) -> None:
    (root / "docs").mkdir()
    marks = "".join(f"<!-- begin:{b} -->\nold\n<!-- end:{b} -->\n" for b in blocks)
    vals = " ".join(f"<!-- v:{v} -->old<!-- /v -->" for v in VALUES)
    (root / "README.md").write_text(f"# r\n\n{marks}\n{vals}\n")
    (root / "docs" / "paper.md").write_text("# p\n\n<!-- v:pole_tau -->x<!-- /v -->\n")
    bench = root / "benchmarks" / "results"
    bench.mkdir(parents=True)
    (bench / "results.md").write_text("# bench (today)\n\n## 3. Speed (issue 3)\n\n| x |\n")


def test_every_block_and_value_is_filled(tmp_path):
    _pages(tmp_path)
    res = _results(tmp_path)
    TOOL.main(str(res), str(tmp_path / "robustness"), root=tmp_path)
    readme = (tmp_path / "README.md").read_text()
    assert "old" not in readme
    assert "| cik | 0.1, 0.2 | 1, 2 | 0.2, 0.4 | 1, 2 |" in readme
    assert "(interpretation 16 above)" in readme and "issue 3" not in readme
    assert "<!-- v:rule_min -->28.6<!-- /v -->" in readme
    assert "<!-- v:pole_tau -->0.999<!-- /v -->" in (tmp_path / "docs" / "paper.md").read_text()


def test_a_block_no_page_carries_is_an_error(tmp_path):
    _pages(tmp_path, blocks=("tables", "crossing"))
    with pytest.raises(SystemExit, match="headline"):
        TOOL.main(str(_results(tmp_path)), root=tmp_path)


def test_the_repository_pages_carry_every_block_and_value():
    text = "".join(p.read_text() for p in TOOL.pages(ROOT) if p.is_file())
    for b in BLOCKS:
        assert re.search(rf"<!-- begin:{b} -->\n.*?<!-- end:{b} -->", text, re.S), b
    for v in VALUES:
        assert f"<!-- v:{v} -->" in text, v
