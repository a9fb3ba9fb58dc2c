"""One writer per folder: the lock every afstik command that writes a folder takes.

``afstik run``, ``batch``, ``reproduce``, ``robustness`` and ``tune`` lock their
``--out`` folder before they touch it (through
[`check_out_dir`][afstik.cli.options.check_out_dir]); ``afstik export`` locks the
bag folder it creates, by a lock file beside it. The lock is the file
``.afstik.lock`` in the folder, held with ``fcntl.flock`` for as long as the
command runs, and holding one line of JSON: the holder's ``pid``, ``host``,
``command`` and ``started`` time (UTC).

* A second command into the same folder finds the lock held and stops before
  it changes anything, with one line naming the holder (exit 2).
* The kernel releases a ``flock`` when its process ends, however it ends: a
  lock left by a process killed with SIGKILL is free, and the next command
  takes it over (saying whose it was) and resumes or cleans what the killed one
  left, as it always did.
* The lock is held by the command's own process; Dask workers that write a
  study's chunks take no lock. The file is removed when the command ends, so
  finished folders hold only their results.

``flock`` works between processes of one machine (and on local file systems);
two machines writing one folder over NFS are not guarded.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import sys
import time
from pathlib import Path

from afstik.errors import InputError

__all__ = ["LOCK_NAME", "FolderLock", "hold_folder", "release_folders", "set_command"]

#: The lock file's name inside a locked folder.
LOCK_NAME = ".afstik.lock"

_COMMAND = ["afstik"]
_HELD: dict[Path, FolderLock] = {}


def set_command(argv: list[str]) -> None:
    """Name the running command (``afstik tune --out T``) in the locks it takes."""
    _COMMAND[:] = ["afstik", *argv]


class FolderLock:
    """The lock of one folder: ``lock_file`` held with ``flock`` while acquired.

    Parameters
    ----------
    lock_file : path of the lock file (``FOLDER/.afstik.lock``)
    field : the flag or argument that named the folder (``--out``), for the message
    folder : the folder guarded, as the user gave it
    """

    def __init__(self, lock_file: str | os.PathLike, field: str, folder: str):
        self.path = Path(lock_file)
        self.field = field
        self.folder = folder
        self.fd: int | None = None
        #: The holder record of a killed process whose lock this one took over, or None.
        self.took_over: dict | None = None

    def acquire(self) -> FolderLock:
        """Take the lock, or raise [`InputError`][afstik.errors.InputError] naming its holder."""
        import fcntl

        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                holder = _describe(_read(fd))
                os.close(fd)
                raise InputError(
                    self.field,
                    self.folder,
                    f"a folder no other afstik command is writing; {holder} writes it now",
                ) from None
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:  # not a file its last holder removed while we opened it
                break
            os.close(fd)
        left = _read(fd)
        self.took_over = left or None
        record = {
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "command": " ".join(_COMMAND),
            "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        }
        os.ftruncate(fd, 0)
        os.pwrite(fd, (json.dumps(record) + "\n").encode(), 0)
        self.fd = fd
        return self

    def release(self) -> None:
        """Remove the lock file and let go of the lock (a no-op if not held)."""
        if self.fd is None:
            return
        with contextlib.suppress(OSError):
            if os.stat(self.path).st_ino == os.fstat(self.fd).st_ino:
                self.path.unlink()
        os.close(self.fd)
        self.fd = None


def _read(fd: int) -> dict:
    try:
        doc = json.loads(os.pread(fd, 4096, 0).decode("utf-8", "replace") or "{}")
    except ValueError:
        return {"command": "an unknown writer"}
    return doc if isinstance(doc, dict) else {"command": "an unknown writer"}


def _describe(rec: dict) -> str:
    if not rec:
        return "another afstik command"
    started = f" since {rec['started']}" if rec.get("started") else ""
    return (
        f"pid {rec.get('pid', '?')} on {rec.get('host', '?')} ({rec.get('command', '?')}){started}"
    )


def hold_folder(
    folder: str | os.PathLike, field: str, lock_file: str | os.PathLike | None = None
) -> FolderLock:
    """Lock ``folder`` for this process, until
    [`release_folders`][afstik.files.lock.release_folders].

    ``lock_file`` defaults to ``folder/.afstik.lock`` (the folder must exist).
    Taking a folder this process already holds returns the same lock. A lock
    taken over from a killed process is said on stderr.
    """
    path = Path(lock_file) if lock_file is not None else Path(folder) / LOCK_NAME
    key = path.resolve()
    if key in _HELD:
        return _HELD[key]
    lock = FolderLock(path, field, str(folder)).acquire()
    _HELD[key] = lock
    if lock.took_over:
        print(
            f"afstik: note: {folder}: took over the lock of {_describe(lock.took_over)}, "
            "which has ended",
            file=sys.stderr,
        )
    return lock


def release_folders() -> None:
    """Release every folder lock this process holds (the CLI does, when a command ends)."""
    while _HELD:
        _, lock = _HELD.popitem()
        lock.release()
