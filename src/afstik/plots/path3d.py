"""3-D path figure of a spatial-robot run: desired and actual frame paths.

From a run folder written by ``afstik run`` (its ``timeseries.csv``):

    python -m afstik.plots.path3d runs/panda docs/img/panda_figure_eight.png

The left panel draws the desired and actual paths of the task frame in 3-D
(m); the right panel the position error norm against time (mm, log scale).
For a pose run (task axes rx, ry, rz, and the reference orientation ``R_ref``
that ``afstik run`` writes to ``metrics.json`` under ``settings``) the left panel also draws the
tool frames along the path (x red, y green, z blue: actual solid, desired
dashed) and the right panel adds the orientation error ``|e_R|`` (rad).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from afstik.plots.paper import save_figure

__all__ = ["plot_path3d", "read_timeseries", "read_reference", "frame_rotations", "main"]


def read_timeseries(run_dir) -> dict[str, np.ndarray]:
    """Columns of ``run_dir/timeseries.csv`` by header name."""
    from afstik.files.table import read_numeric_csv

    table = read_numeric_csv(Path(run_dir) / "timeseries.csv", "a run's timeseries.csv")
    return {h: table.data[:, i] for i, h in enumerate(table.header)}


def read_reference(run_dir) -> np.ndarray | None:
    """The reference orientation ``R_ref`` (3x3) from ``run_dir/metrics.json``, if it has one."""
    from afstik.errors import check_vector
    from afstik.files.jsondoc import read_json

    path = Path(run_dir) / "metrics.json"
    if not path.is_file():
        return None
    doc = read_json(path, "a run's metrics.json")
    settings = doc.get("settings", {}) if isinstance(doc, dict) else {}
    ref = doc.get("R_ref", settings.get("R_ref") if isinstance(settings, dict) else None)
    if ref is None:
        return None
    return check_vector(f"{path}: R_ref", np.ravel(np.asarray(ref, dtype=object)), 9).reshape(3, 3)


def frame_rotations(r: np.ndarray, R_ref: np.ndarray) -> np.ndarray:
    """World orientations ``exp(r) R_ref`` of rotation-vector rows ``r`` (N, 3), rad."""
    r = np.atleast_2d(np.asarray(r, dtype=float))
    th = np.linalg.norm(r, axis=1)
    k = np.where(th[:, None] > 1e-12, r / np.where(th > 1e-12, th, 1.0)[:, None], 0.0)
    K = np.zeros((r.shape[0], 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    K = K - K.transpose(0, 2, 1)
    s, c = np.sin(th)[:, None, None], (1 - np.cos(th))[:, None, None]
    R = np.eye(3) + s * K + c * (K @ K)  # Rodrigues
    return R @ R_ref


def _draw_frames(ax, p: np.ndarray, R: np.ndarray, length: float, style: str, lw: float) -> None:
    for i, colour in enumerate(("C3", "C2", "C0")):
        d = R[:, :, i] * length
        for pk, dk in zip(p, d, strict=True):
            ax.plot(*np.stack([pk, pk + dk], axis=1), style, color=colour, lw=lw)


def _view(points: np.ndarray, tilt: float = 35.0) -> tuple[float, float]:
    """Elevation and azimuth (deg) that look at a planar path ``tilt`` deg off its normal."""
    centred = points - points.mean(axis=0)
    _, sv, vt = np.linalg.svd(centred, full_matrices=False)
    if sv[1] < 0.2 * sv[0]:  # nearly straight: no plane to look at, a generic view
        return 25.0, -60.0
    n = vt[-1]
    if n[0] < 0:
        n = -n
    elev = np.degrees(np.arcsin(np.clip(n[2], -1.0, 1.0)))
    azim = np.degrees(np.arctan2(n[1], n[0]))
    return float(np.clip(0.5 * elev + 10.0, -40.0, 40.0)), float(azim - tilt)


def plot_path3d(cols: dict, title: str | None = None, R_ref=None, frames: int = 12):
    """Figure of a run's 3-D path and errors; ``cols`` as from
    [`read_timeseries`][afstik.plots.path3d.read_timeseries].

    With ``R_ref`` (the robot's reference orientation) and rotation columns,
    ``frames`` tool frames (evenly spaced in time) are drawn along the path.
    """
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
    rot = all(f"x_{a}" in cols for a in ("rx", "ry", "rz")) and R_ref is not None
    span0 = (xd.max(axis=0) - xd.min(axis=0)).max() or 0.1
    if rot and frames > 0:
        idx = np.linspace(0, t.size - 1, frames).round().astype(int)
        R_ref = np.asarray(R_ref, dtype=float)
        for key, style, lw in (("x", "-", 1.6), ("xd", ":", 1.0)):
            r = np.stack([cols[f"{key}_{a}"][idx] for a in ("rx", "ry", "rz")], axis=1)
            pts = x[idx] if key == "x" else xd[idx]
            _draw_frames(ax, pts, frame_rotations(r, R_ref), 0.12 * span0, style, lw)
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
    ax2.semilogy(t[pos], err[pos], label="|p_d - p| (mm)")
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("|p_d - p| (mm)")
    ax2.grid(True, which="both", alpha=0.3)
    ax2.set_title("Position error")
    if all(f"e_{a}" in cols for a in ("rx", "ry", "rz")):
        er = np.linalg.norm(np.stack([cols[f"e_{a}"] for a in ("rx", "ry", "rz")], axis=1), axis=1)
        ok = er > 1e-15
        ax2.semilogy(t[ok], er[ok], color="C1", label="|e_R| (rad)")
        ax2.set_ylabel("|p_d - p| (mm), |e_R| (rad)")
        ax2.set_title("Position and orientation error")
        ax2.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def main(argv=None) -> int:
    """``python -m afstik.plots.path3d RUN_DIR OUT.png [TITLE]``."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) not in (2, 3):
        print("usage: python -m afstik.plots.path3d RUN_DIR OUT.png [TITLE]", file=sys.stderr)
        return 2
    try:
        cols = read_timeseries(argv[0])
        fig = plot_path3d(cols, argv[2] if len(argv) == 3 else None, R_ref=read_reference(argv[0]))
    except (OSError, ValueError) as exc:
        print(f"afstik.plots.path3d: error: {exc}", file=sys.stderr)
        return 2
    save_figure(fig, argv[1])
    print(f"wrote {argv[1]}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
