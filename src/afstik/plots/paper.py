"""The paper's figures, drawn with matplotlib (Agg backend, PNG files).

* ``path``: end-effector paths of every method against the desired path
  (paper Figs. 11 and 18; with ``desired_only`` Figs. 8 and 15);
* ``errors``: the error on one task axis against time (Figs. 9-10, 16-17);
* ``kp`` / ``kd``: the gains against time (Figs. 12-13, 19-20).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from afstik.io import atomic_path  # noqa: E402

__all__ = ["plot_results", "save_figure", "KINDS"]

KINDS = ("path", "errors", "kp", "kd", "desired")

#: Samples drawn per line at most; longer series are thinned by a stride (the
#: files stay small and drawing fast; the data themselves are untouched).
MAX_POINTS = 5000


def _thin(n: int) -> slice:
    return slice(None, None, max(1, -(-n // MAX_POINTS)))


_UNITS = {"phi": "rad", "rx": "rad", "ry": "rad", "rz": "rad"}


def _unit(axis: str) -> str:
    return _UNITS.get(axis, "m")


def plot_results(results, kind: str = "errors", axis: str | None = None, ax=None, title=None):
    """Draw ``kind`` for a list of results on ``ax`` (a new figure if None).

    ``axis`` picks the task axis for ``errors``, ``kp`` and ``kd``; when it is
    None every axis gets its own subplot.
    """
    if kind not in KINDS:
        raise ValueError(f"kind: got {kind!r}; allowed: one of {', '.join(KINDS)}")
    first = results[0]
    if kind in ("path", "desired"):
        fig, ax = _figure(ax)
        sd = _thin(len(first.t))
        ax.plot(first.x_d[sd, 0], first.x_d[sd, 1], "k--", lw=1.2, label="desired")
        if kind == "path":
            for r in results:
                sr = _thin(len(r.t))
                ax.plot(r.x[sr, 0], r.x[sr, 1], lw=1.0, label=r.method)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(True, alpha=0.3)
        ax.set_title(title or ("Desired trajectory" if kind == "desired" else "End-effector paths"))
        return fig
    axes = [axis] if axis else list(first.axes)
    log = kind == "errors" and ax is None  # add a log-scale |e| panel per axis
    rows = len(axes) * (2 if log else 1)
    if ax is None:
        fig, grid = plt.subplots(rows, 1, figsize=(7, 2.4 * rows), sharex=True, squeeze=False)
        subs = list(grid[:, 0])
    else:
        fig, subs = ax.figure, [ax]
    units = {
        "errors": lambda a: f"e_{a} ({_unit(a)})",
        "kp": lambda a: f"Kp_{a} (1/s²)",
        "kd": lambda a: f"Kd_{a} (1/s)",
    }
    for n, a in enumerate(axes):
        i = first.axes.index(a)
        sub = subs[n * (2 if log else 1)]
        for r in results:
            y = {"errors": r.e, "kp": r.kp, "kd": r.kd}[kind][:, i]
            st = _thin(len(r.t))
            sub.plot(r.t[st], y[st], lw=1.0, label=r.method)
            if log:
                subs[2 * n + 1].semilogy(r.t[st], np.maximum(np.abs(y[st]), 1e-12), lw=0.8)
        sub.set_ylabel(units[kind](a))
        sub.ticklabel_format(axis="y", useOffset=False)
        sub.legend(loc="upper right", fontsize=8)
        if log:
            subs[2 * n + 1].set_ylabel(f"|e_{a}| ({_unit(a)})")
    for sub in subs:
        sub.grid(True, alpha=0.3)
    subs[-1].set_xlabel("t (s)")
    if title:
        subs[0].set_title(title)
    fig.tight_layout()
    return fig


def _figure(ax):
    if ax is None:
        fig, ax = plt.subplots(figsize=(6, 6))
        return fig, ax
    return ax.figure, ax


def save_figure(fig, path, dpi: int = 120) -> Path:
    """Save ``fig`` as PNG atomically and close it."""
    path = Path(path)
    with atomic_path(path, suffix=".tmp.png") as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
    plt.close(fig)
    return path
