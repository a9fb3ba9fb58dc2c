"""The locks of requirements/ are current, and the README and .ci/run install the same one.

A lock that misses a dependency of pyproject.toml, or whose versions fall
outside its ranges or the exact pins of requirements/tools.txt, is stale:
`python tools/lock.py` regenerates it (tools/lock.py, CONTRIBUTING.md).
"""

import re
import shlex

import pytest
from repo_tools import ROOT, load_tool

lock = load_tool("lock")


@pytest.mark.parametrize("target", lock.TARGETS, ids=lambda t: t.name)
def test_every_lock_is_current(target):
    assert lock.problems(target) == []


def test_the_checked_in_tool_pins_are_exact_and_cover_the_checking_tools():
    pins = lock.read_pins(lock.TOOLS)
    for tool in ("mypy", "ruff", "pytest", "pytest-xdist", "pytest-cov", "coverage", "build"):
        assert tool in pins, tool
    for tool in ("twine", "cffconvert", "mkdocs", "mkdocs-material", "pip", "setuptools"):
        assert tool in pins, tool


def _readme_test_command() -> list[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    command = re.findall(r"```\n(.*?)\n\s*```", text, flags=re.S)[1].strip()  # the second
    install, _, test = command.partition("&&")
    return shlex.split(install) + ["&&"] + shlex.split(test)


def test_the_readme_installs_the_test_lock_with_its_extras():
    words = _readme_test_command()
    assert words[:4] == ["python", "-m", "pip", "install"]
    assert words[words.index("-c") + 1] == "requirements/test.txt"
    assert words[words.index("-e") + 1] == f".[{','.join(lock.TEST_EXTRAS)}]"
    assert lock.header_installs(lock.TARGETS[0].path) == f"-e .[{','.join(lock.TEST_EXTRAS)}]"


def test_ci_installs_what_the_readme_installs_and_runs_its_test_command():
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    extras = ",".join(lock.TEST_EXTRAS)
    assert f'pip_install python "$REQ/test.txt" -e ".[{extras}]"' in ci
    readme_test = " ".join(_readme_test_command()).split("&& ", 1)[1]
    assert f"\n{readme_test}\n" in ci
    # every venv CI makes installs through new_pip and pip_install, under a lock
    # of requirements/ (or, with --latest, none): no other pip install
    bodies = re.findall(r"^(?:new_pip|pip_install)\(\) \{\n(.*?)\n\}", ci, flags=re.M | re.S)
    assert len(bodies) == 2
    assert all('-c "$' in body and "LATEST" in body for body in bodies)
    rest = ci
    for body in bodies:
        rest = rest.replace(body, "")
    code = [ln for ln in rest.splitlines() if not ln.lstrip().startswith("#")]
    assert not [ln for ln in code if "pip install" in ln]
    for name in ("test", "release", "fuzzylite"):
        assert f'"$REQ/{name}.txt"' in ci


def test_a_missing_dependency_makes_the_lock_stale(tmp_path):
    target = lock.TARGETS[0]
    kept = [
        ln
        for ln in target.path.read_text(encoding="utf-8").splitlines()
        if not ln.lower().startswith("numba==")
    ]
    stale = tmp_path / "test.txt"
    stale.write_text("\n".join(kept) + "\n", encoding="utf-8")
    found = lock.problems(target, stale)
    assert any("numba" in p and "not in the lock" in p for p in found), found


def test_a_moved_pin_or_a_missing_extra_makes_the_lock_stale(tmp_path):
    target = lock.TARGETS[0]
    moved = re.sub(r"^mypy==\S+$", "mypy==0.1", target.path.read_text(encoding="utf-8"), flags=re.M)
    (tmp_path / "test.txt").write_text(moved, encoding="utf-8")
    found = lock.problems(target, tmp_path / "test.txt")
    assert any("mypy is locked at 0.1" in p and "tools.txt pins" in p for p in found), found
    extra = lock.Target("test", "x", extras=(*lock.TEST_EXTRAS, "no-such-extra"))
    found = lock.problems(extra)
    assert any("no extra [no-such-extra]" in p for p in found), found
    assert any("generated for" in p for p in found), found
