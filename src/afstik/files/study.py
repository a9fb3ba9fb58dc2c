"""The reader of the tuning study's committed files (``study/tuning/ROBOT``).

``tools/tuning_stats.py collect`` writes them from ``afstik tune`` folders and every
table and figure of the study is computed from them alone, so a damaged file must
be refused, not read as a smaller or different study:

* ``heldout.csv.gz``: gzip-compressed CSV, the columns ``seed`` and those of a tune's
  ``heldout.csv`` (a whole number ``seed``, labels, a status, metrics that are numbers,
  ``nan``/``inf`` allowed as a diverged run writes them), one row per seed, set,
  scenario, method and tuned;
* ``curves.csv.gz``: ``arm,seed,evaluation,objective``, whole numbers and a finite
  objective, the evaluations of each arm and seed numbered 0, 1, 2, ... in order;
* ``settings.json``: the tune's settings without the seed, and the ``seeds`` (``robot``,
  ``metric``, ``seeds``, ``budget`` and ``objective`` required; no unknown key).

Each reader returns the rows as dicts of the file's strings (checked), and raises
[`InputError`][afstik.errors.InputError] naming the file, line and column otherwise.
"""

from __future__ import annotations

import csv
import math
import os
import re
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from afstik.errors import InputError
from afstik.files.jsondoc import Keys, count, mapping, number, optional, read_json, text
from afstik.files.table import where

__all__ = [
    "HELDOUT_COLUMNS",
    "CURVES_COLUMNS",
    "read_gzip_text",
    "read_study_csv",
    "read_study_heldout",
    "read_study_curves",
    "read_study_settings",
]

#: The columns of ``heldout.csv.gz``: the seed, then those of a tune's ``heldout.csv``.
HELDOUT_COLUMNS = ("seed", "set", "scenario", "method", "tuned", "status", "IAE", "ISE",
                   "ITAE", "rms_after_transient")  # fmt: skip
#: The columns of ``curves.csv.gz``.
CURVES_COLUMNS = ("arm", "seed", "evaluation", "objective")
#: The most bytes a study file may decompress to (the largest is ~8 MB).
MAX_BYTES = 512 * 1024 * 1024

_LABEL = re.compile(r"^[A-Za-z0-9_.+-]+$")
_WHOLE = re.compile(r"^[0-9]+$")
_STATUSES = ("ok", "degraded", "diverged", "unreachable", "refused", "error", "interrupted")


def read_gzip_text(path: str | os.PathLike, what: str) -> str:
    """The UTF-8 text of a gzip file, or one line of [`InputError`][afstik.errors.InputError].

    A missing, empty, cut-short or damaged file (bad header, CRC or length), one that is
    not UTF-8 once decompressed or decompresses to nothing is refused.
    """
    name, p = str(path), Path(path)
    if not p.is_file():
        raise InputError(name, "no such file", what)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise InputError(name, f"unreadable ({exc.strerror or exc})", what) from None
    if not raw:
        raise InputError(name, "an empty file", what)
    try:
        d = zlib.decompressobj(16 + zlib.MAX_WBITS)  # one gzip member, bounded output
        data = d.decompress(raw, MAX_BYTES)
        if d.unconsumed_tail:
            raise InputError(name, f"more than {MAX_BYTES} bytes decompressed", what)
        if not d.eof:
            raise InputError(name, "a gzip stream cut short", what)
        if d.unused_data:
            raise InputError(name, "data after the gzip stream", what)
    except zlib.error as exc:
        raise InputError(name, f"not gzip data ({exc})", what) from None
    if not data.strip():
        raise InputError(name, "an empty table", what)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(name, "not UTF-8 text", what) from None


def label(v: str) -> bool:
    """A plain label (a set, scenario, method name)."""
    return bool(_LABEL.match(v))


def whole(v: str) -> bool:
    """A whole number >= 0 written as digits."""
    return bool(_WHOLE.match(v))


def a_number(v: str) -> bool:
    """A number, ``nan`` and ``inf`` included."""
    try:
        float(v)
    except ValueError:
        return False
    return v.strip() == v and v != ""


def finite(v: str) -> bool:
    """A finite number."""
    return a_number(v) and math.isfinite(float(v))


def one_of(*values: str) -> Callable[[str], bool]:
    """One of ``values``."""
    return lambda v: v in values


_ALLOWED: dict[Callable[[str], bool], str] = {
    label: "a name of letters, digits, '_', '.', '+', '-'",
    whole: "a whole number >= 0",
    a_number: "a number (nan and inf allowed)",
    finite: "a finite number",
}


def read_study_csv(
    path: str | os.PathLike,
    what: str,
    columns: dict[str, Callable[[str], bool]],
    *,
    allowed: dict[str, str] | None = None,
) -> list[dict[str, str]]:
    """The rows of a gzip-compressed CSV with exactly ``columns`` (name: check of a cell).

    Refused, with the file, line and column: not gzip, not ending in a newline, another
    header, a row of another length, a cell its column's check refuses, no rows.
    """
    return csv_rows(read_gzip_text(path, what), path, what, columns, allowed=allowed)


def csv_rows(
    text_: str,
    path: str | os.PathLike,
    what: str,
    columns: dict[str, Callable[[str], bool]],
    *,
    allowed: dict[str, str] | None = None,
) -> list[dict[str, str]]:
    """The rows of the CSV ``text_`` (of ``path``) with exactly ``columns``, checked as
    [`read_study_csv`][afstik.files.study.read_study_csv] checks them (lines may end in
    CRLF, as Python's ``csv.writer`` ends them by default)."""
    text_ = text_.replace("\r\n", "\n")
    if not text_.endswith("\n"):
        raise InputError(str(path), "a table that does not end in a newline (cut short?)", what)
    lines = text_[:-1].split("\n")
    names = list(columns)
    header = lines[0].split(",")
    if header != names:
        raise InputError(where(path, 1), lines[0][:80], f"the header {','.join(names)}")
    if len(lines) < 2:
        raise InputError(str(path), "0 rows", f"at least one row of {what}")
    checks = list(columns.values())
    allowed = allowed or {}
    rows = []
    for n, row in enumerate(csv.reader(lines[1:]), start=2):
        if len(row) != len(names):
            raise InputError(
                where(path, n), f"{len(row)} cells", f"{len(names)} cells, one per column"
            )
        for name, cell, ok in zip(names, row, checks, strict=True):
            if not ok(cell):
                raise InputError(
                    where(path, n, name),
                    cell[:80],
                    allowed.get(name) or _ALLOWED.get(ok, "the values afstik writes"),
                )
        rows.append(dict(zip(names, row, strict=True)))
    return rows


def read_study_heldout(path: str | os.PathLike) -> list[dict[str, str]]:
    """The rows of a study's ``heldout.csv.gz`` (module docstring)."""
    columns: dict[str, Callable[[str], bool]] = {
        "seed": whole, "set": label, "scenario": label, "method": label,
        "tuned": one_of("yes", "no", "frozen"), "status": one_of(*_STATUSES),
        **{m: a_number for m in HELDOUT_COLUMNS[6:]},
    }  # fmt: skip
    allowed = {"tuned": "yes, no or frozen", "status": ", ".join(_STATUSES)}
    rows = read_study_csv(path, "a tuning study's heldout.csv.gz", columns, allowed=allowed)
    seen: set[tuple[str, ...]] = set()
    for n, r in enumerate(rows, start=2):
        key = tuple(r[c] for c in HELDOUT_COLUMNS[:5])
        if key in seen:
            raise InputError(where(path, n), ",".join(key), "one row per seed, set, scenario, "
                             "method and tuned (a line repeated?)")  # fmt: skip
        seen.add(key)
    return rows


def read_study_curves(path: str | os.PathLike) -> list[dict[str, str]]:
    """The rows of a study's ``curves.csv.gz`` (module docstring)."""
    columns: dict[str, Callable[[str], bool]] = {
        "arm": label,
        "seed": whole,
        "evaluation": whole,
        "objective": finite,
    }
    rows = read_study_csv(path, "a tuning study's curves.csv.gz", columns)
    last: dict[tuple[str, str], int] = {}
    for n, r in enumerate(rows, start=2):
        run = (r["arm"], r["seed"])
        want = last.get(run, -1) + 1
        if int(r["evaluation"]) != want:
            raise InputError(where(path, n, "evaluation"), r["evaluation"],
                             f"{want}: the evaluations of {run[0]}, seed {run[1]} "
                             "in order from 0 (a line dropped or repeated?)")  # fmt: skip
        last[run] = want
    return rows


def _seeds(v: Any) -> bool:
    return isinstance(v, list) and len(v) > 0 and all(count(x) for x in v) and len(set(v)) == len(v)


def _flag(v: Any) -> bool:
    return isinstance(v, bool)


def _texts(v: Any) -> bool:
    return isinstance(v, list) and all(isinstance(x, str) and x for x in v)


#: The keys a tune's settings may hold besides the required ones, and their checks.
SETTINGS_OPTIONAL: dict[str, Callable[[Any], bool]] = {
    "aggregate": text, "quick": _flag, "optimizer": text, "popsize": count, "sigma0": number,
    "penalty": number, "train_transient_s": number, "classes": _texts, "methods": _texts,
    "frozen": _flag, "task": optional(text), "plant": optional(text), "inverse": text,
    "supervisor": optional(mapping), "command": text, "nullspace": optional(text),
    "budgets": mapping, "groups": lambda v: isinstance(v, list),
}  # fmt: skip
SETTINGS_ALLOWED = {
    "metric": f"one of {', '.join(HELDOUT_COLUMNS[6:])}",
    "seeds": "a list of distinct whole numbers >= 0, not empty",
    "quick": "true or false", "frozen": "true or false",
    "classes": "a list of names", "methods": "a list of names",
}  # fmt: skip

_SETTINGS = Keys(
    required={"robot": text, "metric": lambda v: v in HELDOUT_COLUMNS[6:], "seeds": _seeds,
              "budget": count, "objective": text},
    optional={k: v for k, v in SETTINGS_OPTIONAL.items() if k != "command"},
    allowed=SETTINGS_ALLOWED,
)  # fmt: skip


def read_study_settings(path: str | os.PathLike) -> dict:
    """A study's ``settings.json``: its keys and their types checked."""
    what = "a tuning study's settings.json"
    return _SETTINGS.check(read_json(path, what, max_bytes=10_000_000), path, what)
