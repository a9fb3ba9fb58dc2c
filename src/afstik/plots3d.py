"""3-D path figure of a spatial-robot run: desired and actual frame paths.

From a run folder written by ``afstik run`` (its ``timeseries.csv``):

    python -m afstik.plots3d runs/panda docs/img/panda_figure_eight.png

The left panel draws the desired and actual paths of the task frame in 3-D
(m); the right panel the position error norm against time (mm, log scale).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from afstik.plots import save_figure

__all__ = ["plot_path3d", "read_timeseries", "main"]


def read_timeseries(run_dir) -> dict[str, np.ndarray]:
    """Columns of ``run_dir/timeseries.csv`` by header name."""
    path = Path(run_dir) / "timeseries.csv"
    with open(path, encoding="utf-8") as fh:
        header = fh.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {h: data[:, i] for i, h in enumerate(header)}


def _view(points: np.ndarray, tilt: float = 35.0) -> tuple[float, float]:
    """Elevation and azimuth (deg) that look at a planar path ``tilt`` deg off its normal."""
    centred = points - points.mean(axis=0)
    n = np.linalg.svd(centred, full_matrices=False)[2][-1]
    if n[0] < 0:
        n = -n
    elev = np.degrees(np.arcsin(np.clip(n[2], -1.0, 1.0)))
    azim = np.degrees(np.arctan2(n[1], n[0]))
    return float(np.clip(0.5 * elev + 10.0, -40.0, 40.0)), float(azim - tilt)


def plot_path3d(cols: dict, title: str | None = None):
    """Figure of a run's 3-D path and position error; ``cols`` as from :func:`read_timeseries`."""
    import matplotlib.pyplot as plt

    if not all(f"x_{a}" in cols for a in ("x", "y", "z")):
        raise ValueError("the run has no x, y, z task axes to draw in 3-D")
    xd = np.stack([cols[f"xd_{a}"] for a in ("x", "y", "z")], axis=1)
    x = np.stack([cols[f"x_{a}"] for a in ("x", "y", "z")], axis=1)
    t = cols["t"]
    fig = plt.figure(figsize=(11, 4.8))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.plot(*xd.T, "k--", lw=1.2, label="desired")
    ax.plot(*x.T, lw=1.0, label="actual")
    ax.scatter(*x[0], color="C3", s=20, label="start")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    span = (xd.max(axis=0) - xd.min(axis=0)).max() / 2 or 0.1
    mid = (xd.max(axis=0) + xd.min(axis=0)) / 2
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), mid, strict=True):
        setter(c - span, c + span)
    ax.view_init(*_view(xd))
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(title or "Task-frame path")
    ax2 = fig.add_subplot(1, 2, 2)
    err = np.linalg.norm(xd - x, axis=1) * 1e3
    pos = err > 1e-9  # a log axis cannot show the zero error at t = 0
    ax2.semilogy(t[pos], err[pos])
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("|p_d - p| (mm)")
    ax2.grid(True, which="both", alpha=0.3)
    ax2.set_title("Position error")
    fig.tight_layout()
    return fig


def main(argv=None) -> int:
    """``python -m afstik.plots3d RUN_DIR OUT.png [TITLE]``."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) not in (2, 3):
        print("usage: python -m afstik.plots3d RUN_DIR OUT.png [TITLE]", file=sys.stderr)
        return 2
    try:
        cols = read_timeseries(argv[0])
        fig = plot_path3d(cols, argv[2] if len(argv) == 3 else None)
    except (OSError, ValueError) as exc:
        print(f"afstik.plots3d: error: {exc}", file=sys.stderr)
        return 2
    save_figure(fig, argv[1])
    print(f"wrote {argv[1]}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
