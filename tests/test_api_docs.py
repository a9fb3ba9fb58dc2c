"""Every public name has a docstring, every public module an API page (as the docs build checks)."""

from pathlib import Path

from repo_tools import load_tool

ROOT = Path(__file__).resolve().parents[1]
CHECK = load_tool("check_api_docs")


def test_public_api_is_documented():
    assert CHECK.problems(ROOT / "docs" / "api") == []


def test_the_check_notices_a_missing_page(tmp_path):
    (tmp_path / "only.md").write_text("::: afstik\n")
    found = CHECK.problems(tmp_path)
    assert any("afstik.report: no API page" in p for p in found)
