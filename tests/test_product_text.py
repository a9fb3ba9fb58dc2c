"""The README is a front page with the two commands first; no page cites a tracker issue."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def _commands() -> list[str]:
    return re.findall(r"```\n(.*?)\n\s*```", README, flags=re.S)


def test_readme_is_a_front_page():
    assert len(README.splitlines()) <= 300


def test_the_readme_starts_with_the_two_commands():
    first, second = (c.strip() for c in _commands()[:2])
    assert first == "python -m pip install . && afstik reproduce --out results"
    install, run = (part.strip() for part in second.split("&&"))
    ci = (ROOT / ".ci" / "run").read_text()
    # .ci/run runs the README's test command: the same pytest call, and the same
    # install under the same lock (tests/test_requirement_locks.py checks the install)
    assert install.startswith("python -m pip install -c requirements/test.txt -e "), install
    assert re.search(rf"^{re.escape(run)}$", ci, flags=re.M), run


def _product_files() -> list:
    """What users read: the pages, and the code and results of src/, tools/ and benchmarks/."""
    return [
        ROOT / "README.md",
        ROOT / "CONTRIBUTING.md",
        *sorted((ROOT / "docs").glob("*.md")),
        *sorted((ROOT / "src" / "afstik").rglob("*.py")),
        *sorted((ROOT / "tools").glob("*.py")),
        *sorted(p for p in (ROOT / "benchmarks").rglob("*") if p.suffix in (".py", ".md", ".txt")),
        *sorted((ROOT / "benchmarks" / "results").glob("*.json")),
    ]


def test_no_page_cites_a_tracker_issue():
    found = [
        f"{p.relative_to(ROOT)}: {m.group(0)}"
        for p in _product_files()
        for m in re.finditer(r"\b[Ii]ssues? #?\d+", p.read_text())
    ]
    assert found == []


def test_no_file_names_a_folder_of_the_machine_it_was_made_on():
    found = [str(p.relative_to(ROOT)) for p in _product_files() if "/work/" in p.read_text()]
    assert found == []
