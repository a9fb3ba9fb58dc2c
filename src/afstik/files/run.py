"""The reader of a run folder: ``timeseries.csv`` and ``metrics.json``.

``afstik run`` (and every study's ``runs/...`` sub-folder) writes them through
[`SimulationResult.save`][afstik.sim.result.SimulationResult.save]; ``afstik report``,
``animate`` and ``export`` read them back through
[`read_run_folder`][afstik.files.run.read_run_folder], which checks, before anything
is drawn or written:

* ``timeseries.csv``: the header is the layout
  [`timeseries_header`][afstik.files.run.timeseries_header] gives for the run's joints
  and task axes (``t``, ``q1..qn``, ``qd1..qdn``, per axis ``xd_A, x_A, e_A, kp_A, kd_A``,
  then optionally ``tau1..taun`` and ``etrue_A``), every row has every column, every
  cell is a finite number, ``t`` rises, and the file ends with a newline;
* ``metrics.json``: an object with the keys ``SimulationResult.summary`` writes, of
  their types; its ``axes`` are the table's and its ``samples`` the table's row count
  (so a table cut at a line end is found too).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from afstik.errors import InputError
from afstik.files import jsondoc as J
from afstik.files.table import read_numeric_csv, where
from afstik.sim.metrics import GAIN_METRIC_NAMES

__all__ = ["RunFiles", "read_run_folder", "timeseries_header", "read_metrics", "METRICS_KEYS"]

#: The per-axis metric keys of ``metrics.json`` ({axis: number or null}).
PER_AXIS = ("IAE", "ISE", "ITAE", "max_abs_error", "rms_after_transient", "settling_time")


def _per_axis(v) -> bool:
    return isinstance(v, dict) and all(x is None or J.number(x) for x in v.values())


#: The keys of ``metrics.json`` and their types (torque keys of a dynamic plant unchecked).
METRICS_KEYS = J.Keys(
    required={
        "robot": J.optional(J.text),
        "trajectory": J.optional(J.text),
        "method": J.optional(J.text),
        "dt": J.optional(J.number),
        "duration": J.optional(J.number),
        "axes": lambda v: J.text_list(v) and len(v) > 0,
        **dict.fromkeys(PER_AXIS, _per_axis),
        "status": J.text,
        "reason": J.text,
        "samples": J.count,
        "settings": J.mapping,
    },
    optional={
        # the gains' chatter; folders written before it was measured lack it
        **dict.fromkeys(GAIN_METRIC_NAMES, _per_axis),
        "measured": J.mapping,
        "joint_limits": J.mapping,
        "actuators": J.mapping,
        "constraints": J.mapping,
    },
    extra=r"^(torque_|max_abs_tau)",
    allowed={
        "axes": "a non-empty list of axis names",
        **dict.fromkeys((*PER_AXIS, *GAIN_METRIC_NAMES), "{axis: number}"),
    },
)


def timeseries_header(
    n_joints: int, axes: list[str] | tuple[str, ...], *, tau: bool = False, e_true: bool = False
) -> list[str]:
    """The column names of ``timeseries.csv`` for ``n_joints`` joints and task ``axes``.

    >>> timeseries_header(2, ["x"])
    ['t', 'q1', 'q2', 'qd1', 'qd2', 'xd_x', 'x_x', 'e_x', 'kp_x', 'kd_x']
    """
    n = range(1, n_joints + 1)
    header = ["t", *(f"q{i}" for i in n), *(f"qd{i}" for i in n)]
    for a in axes:
        header += [f"xd_{a}", f"x_{a}", f"e_{a}", f"kp_{a}", f"kd_{a}"]
    if tau:
        header += [f"tau{i}" for i in n]
    if e_true:
        header += [f"etrue_{a}" for a in axes]
    return header


@dataclass(frozen=True)
class RunFiles:
    """A checked run folder: the table's ``header`` and ``data`` and ``metrics.json``.

    ``metrics`` is ``{}`` when the folder has no ``metrics.json``.
    """

    path: Path
    header: list[str]
    data: np.ndarray
    metrics: dict


def read_metrics(path: str | os.PathLike) -> dict:
    """A run's ``metrics.json``, checked against `METRICS_KEYS`."""
    doc = J.read_json(path, "a run's metrics.json (afstik run --out)")
    METRICS_KEYS.check(doc, path, "a run's metrics.json")
    for key in PER_AXIS:
        if sorted(doc[key]) != sorted(doc["axes"]):
            raise InputError(f"{path}: key {key}", doc[key], f"one value per axis {doc['axes']}")
    return doc


def read_run_folder(path: str | os.PathLike, *, need_metrics: bool = True) -> RunFiles:
    """Read and check the run in folder ``path``; one-line
    [`InputError`][afstik.errors.InputError] otherwise.

    ``need_metrics=False`` reads a folder without ``metrics.json`` too (the task
    axes then come from the ``e_A`` columns); one that has it is checked all the same.
    """
    folder = Path(path)
    if not folder.is_dir():
        raise InputError("RUN_DIR", str(folder), "a run folder (afstik run --out)")
    csv = folder / "timeseries.csv"
    mpath = folder / "metrics.json"
    metrics: dict = {}
    if mpath.is_file() or need_metrics:
        metrics = read_metrics(mpath)
    table = read_numeric_csv(csv, "a run's timeseries.csv (afstik run --out)")
    header = table.header
    if metrics:
        axes = list(metrics["axes"])
    else:
        axes = [c[2:] for c in header if c.startswith("e_")]
    n = sum(1 for c in header if re.fullmatch(r"q\d+", c))
    expected = timeseries_header(
        n, axes, tau="tau1" in header, e_true=any(c.startswith("etrue_") for c in header)
    )
    if n == 0 or not axes or header != expected:
        first = next(
            (i for i, (a, b) in enumerate(zip(header, expected, strict=False)) if a != b), None
        )
        if first is None:
            first = min(len(header), len(expected))
        got = header[first] if first < len(header) else "(no column)"
        want = expected[first] if first < len(expected) else "no further column"
        raise InputError(
            where(csv, 1, str(first + 1)),
            got,
            f"{want}: the columns of a run with {n} joints and axes {', '.join(axes) or '?'}",
        )
    t = table.data[:, 0]
    if len(t) > 1 and np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0)) + 1
        raise InputError(
            where(csv, table.first_line + k, "t"), float(t[k]), f"a time after {t[k - 1]:g} s"
        )
    if metrics and metrics["samples"] != len(t):
        raise InputError(
            str(csv),
            f"{len(t)} rows",
            f"{metrics['samples']} rows, as metrics.json says (a file cut short?)",
        )
    return RunFiles(folder, header, table.data, metrics)
