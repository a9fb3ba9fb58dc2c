"""The text of a file afstik reads back: present, readable, UTF-8, not empty."""

from __future__ import annotations

import os
from pathlib import Path

from afstik.errors import InputError

__all__ = ["read_text"]


def read_text(path: str | os.PathLike, what: str, *, max_bytes: int | None = None) -> str:
    """The UTF-8 text of ``path``, or [`InputError`][afstik.errors.InputError] naming it.

    ``what`` says what the file should be (``"a run's time series"``); it ends
    the message of a missing file. An empty file, one larger than
    ``max_bytes``, an unreadable one and one that is not UTF-8 are refused.

    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "a.csv"
    >>> _ = p.write_bytes(b"\\xff\\xfe")
    >>> try:
    ...     read_text(p, "a table")
    ... except InputError as exc:
    ...     print(str(exc).split(": ", 1)[1])
    got 'not UTF-8 text'; allowed: a table
    """
    name = str(path)
    p = Path(path)
    if not p.is_file():
        raise InputError(name, "no such file", what)
    try:
        size = p.stat().st_size
        if max_bytes is not None and size > max_bytes:
            raise InputError(name, f"{size} bytes", f"{what} of at most {max_bytes} bytes")
        raw = p.read_bytes()
    except OSError as exc:
        raise InputError(name, f"unreadable ({exc.strerror or exc})", what) from None
    if not raw.strip():
        raise InputError(name, "an empty file", what)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(name, "not UTF-8 text", what) from None
