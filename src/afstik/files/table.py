"""The one strict reader of afstik's numeric CSV tables.

A header line of names, then rows of numbers separated by commas, every row
as long as the header, the file ending with a newline (as
[`afstik.io.write_csv`][afstik.io.write_csv] writes it, so a file cut short is
recognised). ``timeseries.csv`` of a run folder is read through it
([`afstik.files.run`][afstik.files.run]), and so is every table of numbers afstik reads back.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from afstik.errors import InputError
from afstik.files.text import read_text

__all__ = ["Table", "read_numeric_csv", "where"]

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.]*$")


def where(path: str | os.PathLike, line: int | None = None, column: str | None = None) -> str:
    """``PATH, line L, column C``: the field of a file's
    [`InputError`][afstik.errors.InputError]."""
    text = str(path)
    if line is not None:
        text += f", line {line}"
    if column is not None:
        text += f", column {column}"
    return text


@dataclass(frozen=True)
class Table:
    """A numeric CSV table: its ``header`` names and ``data`` (rows x columns, float).

    ``first_line`` is the file line (1-based) of data row 0 (0 without rows).
    """

    path: Path
    header: list[str]
    data: np.ndarray
    first_line: int = 2

    def column(self, name: str) -> np.ndarray:
        """One column by name."""
        return self.data[:, self.header.index(name)]


def read_numeric_csv(
    path: str | os.PathLike,
    what: str,
    *,
    finite: bool | Sequence[str] = True,
    min_rows: int = 0,
    names: Sequence[str] | None = None,
    written_by_hand: bool = False,
) -> Table:
    """Read and check a numeric CSV table; [`InputError`][afstik.errors.InputError] names the spot.

    Refused, with the file, line and column: an empty file, one not ending in a
    newline (cut short), a header name that is not a plain name or comes twice,
    a row of another length than the header, a cell that is not a number, a
    non-finite cell where ``finite`` asks for finite ones, too few rows.

    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "t.csv"
    >>> _ = p.write_text("t,q1\\n0,1\\n0.1,abc\\n")
    >>> try:
    ...     read_numeric_csv(p, "a table")
    ... except InputError as exc:
    ...     print(str(exc).split(", ", 1)[1])
    line 3, column q1: got 'abc'; allowed: a number

    Parameters
    ----------
    path : str or PathLike
        The file.
    what : str
        What the file should be, for the messages (``"a run's timeseries.csv"``).
    finite : bool or list of str
        True: every cell must be a finite number; a list of names: those columns
        only (the others may hold ``nan``/``inf``); False: none.
    min_rows : int
        The fewest data rows allowed.
    names : list of str, optional
        The column names of a file without a header line (its first line is data).
    written_by_hand : bool
        A file a person may have written (waypoints): blank lines are skipped and the
        last line needs no newline; afstik's own files are read strictly.
    """
    text = read_text(path, what)
    if not written_by_hand and not text.endswith("\n"):
        raise InputError(str(path), "a file that does not end in a newline (cut short?)", what)
    numbered = list(enumerate(text.removesuffix("\n").split("\n"), start=1))
    if written_by_hand:
        numbered = [(n, line) for n, line in numbered if line.strip()]
    if names is None:
        header = [c.strip() for c in numbered[0][1].split(",")]
        numbered = numbered[1:]
    else:
        header = list(names)
    seen: set[str] = set()
    for i, name in enumerate(header):
        if not _NAME.match(name):
            raise InputError(where(path, 1, str(i + 1)), name, f"a column name, in {what}")
        if name in seen:
            raise InputError(where(path, 1, str(i + 1)), name, "a name not used twice")
        seen.add(name)
    rows = [line for _, line in numbered]
    lineno = [n for n, _ in numbered]
    ncol = len(header)
    for n, row in numbered:
        cells = row.count(",") + 1
        if cells != ncol:
            raise InputError(where(path, n), f"{cells} cells", f"{ncol} numbers, one per column")
    if len(rows) < min_rows:
        raise InputError(str(path), f"{len(rows)} rows", f"at least {min_rows} rows of numbers")
    data = _parse(path, header, rows, lineno)
    must = header if finite is True else [] if finite is False else list(finite)
    idx = [header.index(c) for c in must if c in header]
    if idx and data.size:
        bad = ~np.isfinite(data[:, idx])
        if bad.any():
            r, c = (int(v) for v in np.argwhere(bad)[0])
            raise InputError(
                where(path, lineno[r], header[idx[c]]),
                rows[r].split(",")[idx[c]].strip(),
                "a finite number",
            )
    return Table(Path(path), header, data, lineno[0] if lineno else 0)


def _parse(path, header: list[str], rows: list[str], lineno: list[int]) -> np.ndarray:
    if not rows:
        return np.zeros((0, len(header)))
    try:
        data = np.loadtxt(rows, delimiter=",", comments=None, ndmin=2, dtype=float)
    except ValueError:
        data = None
    if data is not None and data.shape == (len(rows), len(header)):
        return data
    for k, row in enumerate(rows):  # find the first cell that is not a number
        for name, cell in zip(header, row.split(","), strict=True):
            try:
                float(cell)
            except ValueError:
                raise InputError(where(path, lineno[k], name), cell.strip(), "a number") from None
    raise InputError(str(path), "rows numpy cannot read", "rows of numbers")  # pragma: no cover
