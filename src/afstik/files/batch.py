"""The reader of a batch folder's ``runs.csv`` (``afstik batch --out DIR``), as
``afstik report`` reads it back to show it.

One row per run: ``index``, ``status`` and ``samples`` first, then the varied
settings (a list or table of values quoted) and the metrics. Checked: the file ends in a
newline (not cut short), the header's names are plain and not repeated, every row has
the header's length, ``index`` and ``samples`` are whole numbers, ``status`` a name, and
the CSV itself parses. Damage is refused with one line of
[`InputError`][afstik.errors.InputError] naming the file, line and column.
"""

from __future__ import annotations

import csv
import os
import re

from afstik.errors import InputError
from afstik.files.table import where
from afstik.files.text import read_text

__all__ = ["read_runs_csv"]

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.-]*$")
_WHOLE = re.compile(r"^[0-9]+$")
_FIRST = ("index", "status", "samples")


def read_runs_csv(path: str | os.PathLike) -> list[list[str]]:
    """The rows of a batch's ``runs.csv``, the header first (module docstring)."""
    what = "a batch's runs.csv"
    text = read_text(path, what)
    if not text.endswith("\n"):
        raise InputError(str(path), "a file that does not end in a newline (cut short?)", what)
    lines = text[:-1].split("\n")
    try:
        rows = list(csv.reader(lines, strict=True))
    except csv.Error as exc:
        raise InputError(str(path), f"not CSV ({exc})", what) from None
    header = rows[0]
    if tuple(header[:3]) != _FIRST:
        raise InputError(where(path, 1), ",".join(header[:3])[:80], "index,status,samples first")
    seen: set[str] = set()
    for i, name in enumerate(header):
        if not _NAME.match(name):
            raise InputError(where(path, 1, str(i + 1)), name[:80], f"a column name, in {what}")
        if name in seen:
            raise InputError(where(path, 1, str(i + 1)), name, "a name not used twice")
        seen.add(name)
    if len(rows) < 2:
        raise InputError(str(path), "0 rows", f"at least one run in {what}")
    for n, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise InputError(where(path, n), f"{len(row)} cells", f"{len(header)}, one per column")
        for name, ok, allowed in (("index", _WHOLE, "a whole number >= 0"),
                                  ("samples", _WHOLE, "a whole number >= 0"),
                                  ("status", _NAME, "a status name")):  # fmt: skip
            cell = row[header.index(name)]
            if not ok.match(cell):
                raise InputError(where(path, n, name), cell[:80], allowed)
    return rows
