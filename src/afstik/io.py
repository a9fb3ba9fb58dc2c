"""Atomic file output: write to a temporary file beside the target, then rename.

A reader (or a run killed part-way) sees either the old file or the whole new
one, never half of it.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

__all__ = ["atomic_path", "write_text", "write_json", "write_csv"]


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path in the target's folder; rename it over ``path`` on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(
        prefix=f".{path.name}.", suffix=suffix or (path.suffix + ".tmp"), dir=path.parent
    )
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not np.isfinite(obj):
        return None  # JSON has no nan/inf
    return obj


def write_json(path, obj) -> Path:
    """Write ``obj`` as pretty JSON atomically; non-finite floats become ``null``."""
    return write_text(path, json.dumps(_jsonable(obj), indent=2) + "\n")


def write_csv(path, header, columns: np.ndarray, fmt: str = "%.10g") -> Path:
    """Write a numeric table (rows x columns) with a header line, atomically."""
    with atomic_path(path) as tmp:
        np.savetxt(tmp, columns, delimiter=",", header=",".join(header), comments="", fmt=fmt)
    return Path(path)
