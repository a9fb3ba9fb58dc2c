"""Regenerate, check and compare the locks of ``requirements/``.

CI installs every environment it makes from a lock, so that a fresh machine
gets the versions main was last tested with and a new release of anything
cannot change main's colour without a commit. There is one lock per
environment ``.ci/run`` makes:

* ``requirements/test.txt``: the README's test command (afstik with the
  extras below, editable), runtime libraries included;
* ``requirements/release.txt``: the release tools' venv (build, twine,
  cffconvert, pre-commit; cffconvert pins jsonschema < 4, so it has a venv of
  its own);
* ``requirements/fuzzylite.txt``: pyfuzzylite's venv (it pins numpy < 2).

Each is made by installing its requirements into a fresh venv under the exact
pins of ``requirements/tools.txt`` and writing ``pip freeze``. The library's
own ranges in ``pyproject.toml`` stay ranges: the locks are for CI and
contributors, not for users.

Usage::

    python tools/lock.py            # regenerate every lock (a few minutes: real installs)
    python tools/lock.py --check    # exit 1, saying what, if a lock is stale against
                                    # pyproject.toml or requirements/tools.txt
    python tools/lock.py --diff     # what this environment has that differs from the test
                                    # lock (after `bash .ci/run --latest`: what an upgrade moves)

The locks are resolved for the Python and platform CI runs on (CPython 3.11,
Linux x86_64); on another, install without ``-c`` or regenerate them there.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import subprocess
import sys
import tempfile
import tomllib
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
REQ = ROOT / "requirements"
TOOLS = REQ / "tools.txt"
HEADER_MARK = "# installs: "


@dataclass(frozen=True)
class Target:
    """One environment of ``.ci/run``: its lock file and what it installs."""

    name: str
    purpose: str
    extras: tuple[str, ...] = ()  # afstik's extras (the test venv)
    packages: tuple[str, ...] = ()  # plain requirements (the other venvs)

    @property
    def path(self) -> Path:
        return REQ / f"{self.name}.txt"

    @property
    def installs(self) -> str:
        """What the lock covers, as the install line names it."""
        if self.extras:
            return f"-e .[{','.join(self.extras)}]"
        return " ".join(self.packages)


#: The README's test command installs these extras; tests/test_requirement_locks.py checks
#: that the README and .ci/run say the same.
TEST_EXTRAS = ("test", "robots", "mujoco", "distributed", "tune", "qp", "peers", "ros2")

TARGETS = (
    Target("test", "the README's test command", extras=TEST_EXTRAS),
    Target(
        "release",
        "the release tools' venv",
        packages=("build", "twine", "cffconvert", "pre-commit"),
    ),
    Target("fuzzylite", "the FuzzyLite cross-check's venv", packages=("pyfuzzylite",)),
)


def read_pins(path: Path) -> dict[str, str]:
    """``name -> version`` of a file of ``name==version`` lines (comments and blanks skipped).

    A line of another form is an error naming the file and the line.
    """
    pins: dict[str, str] = {}
    for k, raw in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        m = re.fullmatch(r"([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;]+)", line)
        if not m:
            raise SystemExit(f"{_rel(path)}:{k}: expected name==version, got {raw!r}")
        pins[canonicalize_name(m.group(1))] = m.group(2)
    return pins


def header_installs(path: Path) -> str | None:
    """The ``# installs:`` line a lock was generated for, or None."""
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith(HEADER_MARK):
            return line[len(HEADER_MARK) :].strip()
    return None


def project_requirements(extras: tuple[str, ...]) -> list[tuple[str, Requirement]]:
    """Pairs ``(where, requirement)`` of afstik's dependencies and of ``extras``."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    optional = project.get("optional-dependencies", {})
    out = [("dependencies", Requirement(r)) for r in project["dependencies"]]
    todo, seen = list(extras), set()
    while todo:
        extra = todo.pop()
        if extra in seen:
            continue
        seen.add(extra)
        if extra not in optional:
            out.append((f"[{extra}]", Requirement(f"afstik-missing-extra-{extra}")))
            continue
        for text in optional[extra]:
            req = Requirement(text)
            if canonicalize_name(req.name) == "afstik":
                todo.extend(sorted(req.extras))
            else:
                out.append((f"[{extra}]", req))
    return out


def _rel(path: Path) -> str:
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


def problems(target: Target, path: Path | None = None) -> list[str]:
    """Why ``target``'s lock (at ``path``, by default its own) is stale; empty when current."""
    path = path or target.path
    rel = _rel(path)
    if not path.exists():
        return [f"{rel}: missing (run python tools/lock.py)"]
    locked = read_pins(path)
    out = []
    if header_installs(path) != target.installs:
        out.append(
            f"{rel}: generated for {header_installs(path)!r}, "
            f"tools/lock.py installs {target.installs!r}"
        )
    wanted = project_requirements(target.extras) if target.extras else []
    wanted += [("the target", Requirement(p)) for p in target.packages]
    for where, req in wanted:
        if req.name.startswith("afstik-missing-extra-"):
            out.append(f"pyproject.toml has no extra {where}")
            continue
        if req.marker is not None and not req.marker.evaluate({"extra": ""}):
            continue
        name = canonicalize_name(req.name)
        if name not in locked:
            out.append(f"{rel}: {req.name} ({where}: {req}) is not in the lock")
        elif not req.specifier.contains(locked[name], prereleases=True):
            out.append(f"{rel}: {req.name} is locked at {locked[name]}, outside {where}'s {req}")
    for name, version in read_pins(TOOLS).items():
        if name in locked and locked[name] != version:
            out.append(
                f"{rel}: {name} is locked at {locked[name]}, requirements/tools.txt pins {version}"
            )
    return out


def _run(cmd: list[str]) -> str:
    print("+", " ".join(cmd), file=sys.stderr, flush=True)
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode:
        raise SystemExit(f"{cmd[0]} failed ({done.returncode}):\n{done.stderr[-4000:]}")
    return done.stdout


def generate(target: Target, python: str) -> None:
    """Install ``target`` into a fresh venv under the tool pins and write its lock."""
    with tempfile.TemporaryDirectory(prefix=f"afstik-lock-{target.name}-") as tmp:
        _run([python, "-m", "venv", tmp])
        py = str(Path(tmp) / "bin" / "python")
        # a fresh venv's pip predates --build-constraint: the pinned pip first
        _run([py, "-m", "pip", "install", "-q", "-c", str(TOOLS), "--upgrade", "pip", "setuptools"])
        pins = ["-c", str(TOOLS), "--build-constraint", str(TOOLS)]
        what = [f"-e{ROOT}[{','.join(target.extras)}]"] if target.extras else list(target.packages)
        _run([py, "-m", "pip", "install", "-q", *pins, *what])
        frozen = _run([py, "-m", "pip", "freeze", "--all", "--exclude-editable"])
    lines = sorted(
        (ln.strip() for ln in frozen.splitlines() if "==" in ln),
        key=lambda ln: canonicalize_name(ln.split("==")[0]),
    )
    lines = [ln for ln in lines if canonicalize_name(ln.split("==")[0]) != "afstik"]
    impl = f"{platform.python_implementation()} {platform.python_version()}"
    text = (
        f"# The lock of {target.purpose}: every package it installs, at the versions\n"
        "# main was last tested with. Generated by `python tools/lock.py`; do not edit\n"
        "# (tests/test_requirement_locks.py fails when it is stale;\n"
        '# CONTRIBUTING.md, "Pins and locks").\n'
        f"# resolved on: {impl}, {sys.platform} {platform.machine()}\n"
        f"{HEADER_MARK}{target.installs}\n" + "\n".join(lines) + "\n"
    )
    tmp_path = target.path.with_suffix(".txt.tmp")
    tmp_path.write_text(text, encoding="utf-8")
    os.replace(tmp_path, target.path)
    print(f"wrote {_rel(target.path)} ({len(lines)} packages)", file=sys.stderr)


def diff() -> list[str]:
    """``name: locked -> installed`` for this environment against the test lock."""
    locked = read_pins(TARGETS[0].path)
    installed = {
        canonicalize_name(d.metadata["Name"]): d.version
        for d in metadata.distributions()
        if d.metadata["Name"]
    }
    out = []
    for name in sorted(set(locked) | set(installed)):
        if name == "afstik" or locked.get(name) == installed.get(name):
            continue
        out.append(f"{name}: {locked.get(name, '-')} -> {installed.get(name, '-')}")
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true", help="say what is stale; exit 1 if any")
    mode.add_argument("--diff", action="store_true", help="this environment against the test lock")
    parser.add_argument("--target", choices=[t.name for t in TARGETS], action="append")
    parser.add_argument("--python", default=sys.executable, help="the Python that makes the venvs")
    args = parser.parse_args(argv)
    targets = [t for t in TARGETS if not args.target or t.name in args.target]
    if args.diff:
        moved = diff()
        print("\n".join(moved) if moved else "this environment matches requirements/test.txt")
        return 0
    if args.check:
        found = [p for t in targets for p in problems(t)]
        print("\n".join(found) if found else "every lock is current")
        return 1 if found else 0
    for target in targets:
        generate(target, args.python)
    found = [p for t in targets for p in problems(t)]
    if found:
        print("\n".join(found), file=sys.stderr)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
