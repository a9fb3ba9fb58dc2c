"""A progress bar on stderr for long commands: runs done, rate and ETA.

One small object the long commands (``reproduce``, ``robustness``, ``batch``,
and studies built on them) share. It draws a `tqdm <https://tqdm.github.io>`_
bar only when it is enabled and the stream is a terminal; otherwise it draws
nothing, and text lines pass through unchanged, so a log or a pipe never sees
a carriage return or an escape sequence.

>>> import io
>>> log = io.StringIO()                      # not a terminal: no bar
>>> with Progress(3, "runs", stream=log) as bar:
...     for i in range(3):
...         bar.advance(note=f"run {i} done")
>>> print(log.getvalue(), end="")
run 0 done
run 1 done
run 2 done
"""

from __future__ import annotations

import io
import os
import sys
from typing import IO

__all__ = ["Progress", "bar_wanted"]


def bar_wanted(quiet: bool = False, stream: IO[str] | None = None) -> bool:
    """True when a bar should be drawn: not ``quiet`` and ``stream`` is a terminal.

    ``stream`` defaults to ``sys.stderr``.
    """
    stream = sys.stderr if stream is None else stream
    if quiet:
        return False
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty and isatty())
    except ValueError:  # a closed stream
        return False


def _columns(stream: IO[str]) -> int:
    try:
        return os.get_terminal_size(stream.fileno()).columns
    except (OSError, ValueError, AttributeError, io.UnsupportedOperation):
        return 0


class Progress:
    """A bar counting finished runs, with the rate (runs/s) and the ETA (s).

    Parameters
    ----------
    total : int or None
        Runs planned; None until known ([`set_total`][afstik.progress.Progress.set_total]).
    desc : str
        Label shown before the bar.
    quiet : bool
        No bar and no text lines at all.
    stream : file, optional
        Where to draw; default ``sys.stderr``. The bar is drawn only if it is
        a terminal ([`bar_wanted`][afstik.progress.bar_wanted]).
    unit : str
        What is counted (``run``, ``eval``), shown in the rate.
    lines : bool
        Also pass [`advance`][afstik.progress.Progress.advance] notes and
        [`write`][afstik.progress.Progress.write] messages through as text lines (above the bar on a
        terminal). ``quiet`` silences them.
    """

    def __init__(
        self,
        total: int | None = None,
        desc: str = "runs",
        *,
        quiet: bool = False,
        stream: IO[str] | None = None,
        lines: bool = True,
        unit: str = "run",
    ) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.quiet = quiet
        self.lines = lines and not quiet
        self.done = 0
        self.total = total
        self._bar = None
        if bar_wanted(quiet, self.stream):
            from tqdm import tqdm

            # A terminal that reports no width (a fresh pty) would get no bar at all.
            width: dict[str, object] = {"dynamic_ncols": True}
            if _columns(self.stream) <= 0:
                width = {"ncols": 80, "nrows": 24}
            self._bar = tqdm(
                total=total,
                desc=desc,
                unit=unit,
                file=self.stream,
                **width,
                leave=True,
                bar_format="{desc}: {n_fmt}/{total_fmt} |{bar}| {rate_fmt}, ETA {remaining}",
            )

    @property
    def drawing(self) -> bool:
        """True if a bar is being drawn."""
        return self._bar is not None

    def set_total(self, total: int) -> None:
        """Set (or correct) the number of runs planned."""
        self.total = int(total)
        if self._bar is not None:
            self._bar.total = self.total
            self._bar.refresh()

    def write(self, message: str) -> None:
        """Print one text line (above the bar if one is drawn)."""
        if not self.lines:
            return
        if self._bar is not None:
            self._bar.write(message, file=self.stream)
        else:
            print(message, file=self.stream, flush=True)

    def advance(self, n: int = 1, note: str | None = None) -> None:
        """Count ``n`` more finished runs; ``note`` is printed as a line first."""
        if note is not None:
            self.write(note)
        self.done += n
        if self._bar is not None:
            self._bar.update(n)

    def close(self) -> None:
        """Finish the bar (leaves it on screen at its last state)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
