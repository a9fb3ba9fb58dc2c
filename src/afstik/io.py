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

__all__ = [
    "atomic_path",
    "write_text",
    "write_bytes",
    "write_json",
    "write_csv",
    "is_temp_file",
    "clean_stale_temps",
    "remove_stale_temp_files",
]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_FILE_MODE = 0o666 & ~_umask()


def is_temp_file(path: str | os.PathLike) -> bool:
    """True for the temporary names [`atomic_path`][afstik.io.atomic_path] uses
    (``.NAME.XXXX.tmp``)."""
    name = Path(path).name
    return name.startswith(".") and ".tmp" in name


def clean_stale_temps(folder: str | os.PathLike) -> list[Path]:
    """Delete temporary files left under ``folder`` by a killed writer; return them.

    Only names of the form [`atomic_path`][afstik.io.atomic_path] creates (``.NAME.XXXX.EXT.tmp``
    or ``.NAME.XXXX.tmp.EXT``, see [`is_temp_file`][afstik.io.is_temp_file]) are touched, in
    ``folder`` and its subfolders. Every afstik command that writes a folder
    calls this when it starts, so a run killed with SIGKILL leaves nothing
    behind once the next one begins. A missing folder is not an error.

    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / ".runs.csv.k2x9.csv.tmp").write_text("half")
    >>> [p.name for p in clean_stale_temps(d)]
    ['.runs.csv.k2x9.csv.tmp']
    """
    folder = Path(folder)
    if not folder.is_dir():
        return []
    gone = []
    for p in folder.rglob(".*"):
        if p.is_file() and is_temp_file(p):
            with contextlib.suppress(OSError):
                p.unlink()
                gone.append(p)
    return gone


#: The earlier name of [`clean_stale_temps`][afstik.io.clean_stale_temps].
remove_stale_temp_files = clean_stale_temps


def _fsync_dir(folder: Path) -> None:
    # Make the rename itself durable; not every platform can open a folder.
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path in the target's folder; rename it over ``path`` on success.

    If the body raises (including ``KeyboardInterrupt``), the temporary file
    is removed and ``path`` is left as it was. A process killed outright
    (SIGKILL) may leave the hidden temporary file, never a half-written
    ``path``; [`clean_stale_temps`][afstik.io.clean_stale_temps] clears such leftovers.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(
        prefix=f".{path.name}.", suffix=suffix or (path.suffix + ".tmp"), dir=path.parent
    )
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, _FILE_MODE)  # mkstemp creates 0600; final files follow the umask
        os.replace(tmp, path)
        _fsync_dir(path.parent)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def write_bytes(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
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


#: Largest input file afstik reads (experiment and supervisor files), bytes.
MAX_INPUT_BYTES = 1_000_000


def read_input_text(path, missing: Exception, error: type[Exception] = ValueError) -> str:
    """The UTF-8 text of a small input file (at most `MAX_INPUT_BYTES`).

    Raises ``missing`` when ``path`` is not a file, and ``error`` (one line
    naming the file) when it is too large, unreadable or not UTF-8 text.
    """
    name = str(path)
    p = Path(path)
    try:
        if not p.is_file():
            raise missing
        size = p.stat().st_size
        if size > MAX_INPUT_BYTES:
            raise error(f"{name}: {size} bytes; allowed: at most {MAX_INPUT_BYTES} bytes")
        raw = p.read_bytes()
    except OSError as exc:
        raise error(f"{name}: cannot be read ({exc.strerror or exc})") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise error(f"{name}: not UTF-8 text") from None
