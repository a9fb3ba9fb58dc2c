"""Work that goes on beside the main one: a forked child process per call, joined at the end.

``afstik reproduce`` draws each experiment's figures (matplotlib, about half of its
time) while the next experiment simulates, on the machine's second core.
[`Beside.run`][afstik.studies.beside.Beside.run] forks a child that calls the function
with the parent's objects as they are (nothing is pickled) and exits;
[`Beside.join`][afstik.studies.beside.Beside.join] waits for every child (at most `TIMEOUT`
seconds each, then it is stopped) and [`Beside.check`][afstik.studies.beside.Beside.check]
raises [`AfstikError`][afstik.errors.AfstikError] if one failed (its traceback is on
stderr), so the caller can first write what the main work computed. Files the children
write are atomic, so a failed child leaves none half-written.

A child dies with its parent: it ignores Ctrl-C and takes SIGTERM's default (the
parent stops its children itself when it is interrupted), and on Linux it asks the
kernel for SIGKILL when the parent dies (``prctl(PR_SET_PDEATHSIG)``), so a parent
killed outright leaves no child holding its folder's lock.

Where ``fork`` is not the platform's (Windows), or on one core, or with
``AFSTIK_SERIAL=1``, the call runs in this process at once: the same files, in the
same order. The children do no numba work, so forking after numba's threads have
started is safe for them.

Example
-------
>>> out = []
>>> with Beside(serial=True) as beside:
...     beside.run(out.append, 1)
>>> beside.check()
>>> out
[1]
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
from collections.abc import Callable

from afstik.errors import AfstikError

__all__ = ["Beside", "TIMEOUT"]

#: Seconds a child may take (reproduce's figures take a few): a child that hangs (a lock
#: another thread held at the fork, say) is stopped and counted as failed.
TIMEOUT = 600.0


class Beside:
    """Calls that run in forked children (see the module docstring); a context manager that
    joins them on exit.

    Parameters
    ----------
    serial : bool, optional
        Run every call here, at once (default: when ``fork`` is missing, the machine has
        one core, or ``AFSTIK_SERIAL=1``).
    """

    def __init__(self, serial: bool | None = None):
        if serial is None:
            serial = (
                "fork" not in multiprocessing.get_all_start_methods()
                or (os.cpu_count() or 1) < 2
                or os.environ.get("AFSTIK_SERIAL") == "1"
            )
        self.serial = bool(serial)
        self._children: list = []
        #: what failed so far (name and why), filled by `join`
        self.failed: list[str] = []

    def run(self, fn: Callable, *args) -> None:
        """``fn(*args)`` in a forked child (or here, when serial)."""
        if self.serial:
            fn(*args)
            return
        ctx = multiprocessing.get_context("fork")
        child = ctx.Process(target=_child, args=(os.getpid(), fn, args), daemon=True)
        child.start()
        self._children.append((getattr(fn, "__name__", "work"), child))

    def join(self) -> None:
        """Wait for every child (at most `TIMEOUT` s each); record the failed ones."""
        for name, child in self._children:
            child.join(TIMEOUT)
            if child.is_alive():
                child.terminate()
                child.join()
                self.failed.append(f"{name} (not done in {TIMEOUT:g} s)")
            elif child.exitcode != 0:
                self.failed.append(f"{name} (exit code {child.exitcode})")
        self._children = []

    def check(self) -> None:
        """Raise [`AfstikError`][afstik.errors.AfstikError] if a child failed."""
        if self.failed:
            raise AfstikError(f"work beside the run failed: {', '.join(self.failed)}; see stderr")

    def __enter__(self) -> Beside:
        return self

    def __exit__(self, kind, exc, tb) -> None:
        if kind is None:  # the failures are for `check`, once the caller has saved its work
            self.join()
            return
        for _, child in self._children:  # the main work failed: do not wait for the rest
            child.terminate()
            child.join()
        self._children = []


#: ``prctl``'s option that sends the child a signal when its parent dies (Linux).
_PR_SET_PDEATHSIG = 1


def _child(parent: int, fn: Callable, args: tuple) -> None:
    """In the forked child: die with the parent (module docstring), then ``fn(*args)``."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if sys.platform.startswith("linux"):
        import ctypes

        try:
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
        except (OSError, AttributeError):  # pragma: no cover - a libc without prctl
            pass
    if os.getppid() != parent:  # the parent died before the request: nothing to draw for
        os._exit(1)
    fn(*args)
