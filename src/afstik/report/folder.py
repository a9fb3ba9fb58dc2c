"""What an afstik output folder holds: its kind, its runs, its tables.

Every command writes a folder of known files; [`read_folder`][afstik.report.folder.read_folder]
recognises them and loads what a report shows:

========== ==========================================================
kind       recognised by
========== ==========================================================
tune       ``tuning.json`` (with ``heldout.csv`` / ``heldout.md``)
reproduce  ``tables.md`` and ``table4.csv``
robustness ``robustness.csv``
batch      ``runs.json`` or ``runs.csv``
run        ``timeseries.csv`` and ``metrics.json`` in the folder itself
========== ==========================================================

Runs are the sub-folders holding ``timeseries.csv`` and ``metrics.json``
(``runs/<group>/<name>/`` for studies); their columns are read generically:
``q1..qn``, ``qd1..qdn``, ``tau1..taun`` (N·m or N, when a dynamics plant
wrote them) and per task axis ``xd_A, x_A, e_A, kp_A, kd_A``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from afstik.errors import InputError
from afstik.files.jsondoc import read_json
from afstik.files.run import read_run_folder
from afstik.files.text import read_text

__all__ = ["RunData", "Folder", "read_folder", "read_run", "KINDS"]

KINDS = ("tune", "reproduce", "robustness", "batch", "run")
#: Statuses that mark a run as not having finished normally.
BAD_STATUSES = ("diverged", "unreachable", "refused", "error", "interrupted")


@dataclass
class RunData:
    """One run's ``timeseries.csv`` and ``metrics.json``.

    ``data`` has one row per sample and one column per name in ``columns``;
    ``t`` is in s.
    """

    path: Path
    name: str
    group: str
    metrics: dict
    columns: list[str]
    data: np.ndarray

    @property
    def t(self) -> np.ndarray:
        """Sample times (s)."""
        return self.data[:, self.columns.index("t")]

    @property
    def status(self) -> str:
        """``ok``, ``diverged``, ... as ``metrics.json`` says."""
        return str(self.metrics.get("status", "ok"))

    @property
    def axes(self) -> list[str]:
        """Task axis names, in column order."""
        return [c[2:] for c in self.columns if c.startswith("e_")]

    def joint_columns(self, prefix: str) -> list[str]:
        """``prefix1 .. prefixn`` columns present (``q``, ``qd``, ``tau``), in order."""
        pat = re.compile(rf"^{re.escape(prefix)}(\d+)$")
        found = [(int(m.group(1)), c) for c in self.columns if (m := pat.match(c))]
        return [c for _, c in sorted(found)]

    def column(self, name: str) -> np.ndarray:
        """One column by name."""
        return self.data[:, self.columns.index(name)]

    def block(self, names: list[str]) -> np.ndarray:
        """Several columns, shape (N, len(names))."""
        return self.data[:, [self.columns.index(c) for c in names]]

    @property
    def q(self) -> np.ndarray:
        """Joint positions (rad or m), shape (N, n)."""
        return self.block(self.joint_columns("q"))


def read_run(path, name: str | None = None, group: str = "") -> RunData:
    """Load the run in folder ``path`` (``timeseries.csv`` + ``metrics.json``), checked.

    Through [`read_run_folder`][afstik.files.run.read_run_folder]: a damaged file is one
    [`InputError`][afstik.errors.InputError] naming it. A folder without ``metrics.json``
    is read with empty metrics.
    """
    path = Path(path)
    run = read_run_folder(path, need_metrics=False)
    header, data = run.header, run.data
    extra = _scene_distances(path, header, data)
    if extra is not None:
        header, data = header + extra[0], np.hstack([data, extra[1]])
    return RunData(path, name or path.name, group, run.metrics, header, data)


def _scene_distances(path: Path, header: list[str], data: np.ndarray):
    """``(names, columns)`` of the smallest distance per obstacle (and ``self``) over time for a
    run whose ``run.toml`` has a scene or self-collision: ``dist_<name>`` (m), from the
    recorded joint positions. None for other runs, and where the robots extra is missing."""
    toml = path / "run.toml"
    if not toml.is_file() or not (header and data.size):
        return None
    from afstik.spec.run import RunSpec

    spec = RunSpec.from_toml(toml.read_text(encoding="utf-8"))
    if spec.scene is None and spec.self_collision != "on":
        return None
    from afstik.errors import AfstikError

    try:
        from afstik.constraints.distance import DistanceLimit
        from afstik.spec.build import build_run

        extra = getattr(build_run(spec).controller.inverse, "extra", ())
    except (ImportError, AfstikError):  # no robots extra, or a robot file not found here
        return None
    limits = [lim for lim in extra if isinstance(lim, DistanceLimit)]
    qcols = sorted((int(c[1:]), i) for i, c in enumerate(header) if re.fullmatch(r"q\d+", c))
    if len(limits) != 1 or len(qcols) != limits[0].n_joints:
        return None
    Q = data[:, [i for _, i in qcols]]
    return [f"dist_{n}" for n in limits[0].names], limits[0].distances_along(Q)


@dataclass
class Folder:
    """An output folder: its kind, its documents and the runs found in it."""

    path: Path
    kind: str
    runs: list[Path] = field(default_factory=list)
    summary: dict = field(default_factory=dict)

    def text(self, name: str) -> str | None:
        """The text of ``name`` in the folder, or None."""
        p = self.path / name
        return read_text(p, f"{name} as afstik writes it") if p.is_file() else None

    def json(self, name: str):
        """The parsed JSON file ``name``, or None."""
        p = self.path / name
        return read_json(p, f"{name} as afstik writes it") if p.is_file() else None


def _is_run(p: Path) -> bool:
    return (p / "timeseries.csv").is_file() and (p / "metrics.json").is_file()


def read_folder(path) -> Folder:
    """Recognise the folder ``path`` (see the module docstring).

    Raises [`InputError`][afstik.errors.InputError] naming the folder if it is none of `KINDS`.
    """
    path = Path(path)
    if not path.is_dir():
        raise InputError("DIR", str(path), "an existing afstik output folder")

    def has(n: str) -> bool:
        return (path / n).is_file()

    if has("tuning.json"):
        kind = "tune"
    elif has("tables.md") and has("table4.csv"):
        kind = "reproduce"
    elif has("robustness.csv"):
        kind = "robustness"
    elif has("runs.json") or has("runs.csv"):
        kind = "batch"
    elif _is_run(path):
        kind = "run"
    else:
        raise InputError(
            "DIR",
            str(path),
            "a folder written by afstik run, reproduce, robustness, batch or tune "
            "(timeseries.csv, tables.md, robustness.csv, runs.json or tuning.json)",
        )
    if kind == "run":
        runs = [path]
    else:
        runs = sorted(p.parent for p in path.rglob("timeseries.csv") if _is_run(p.parent))
    summary = {}
    if has("summary.json"):
        summary = read_json(path / "summary.json", "a study's summary.json")
        if not isinstance(summary, dict):
            raise InputError(str(path / "summary.json"), type(summary).__name__, "a JSON object")
    return Folder(path, kind, runs, summary)
