"""One run as a file animation: GIF (pillow) or MP4 (imageio-ffmpeg), via matplotlib.

The arm is drawn as in the page ([`afstik.report.arm`][afstik.report.arm]): planar arms in
2-D, URDF arms as a 3-D stick figure, with the desired path dashed and the
tip's trace. Frame ``k`` shows the sample nearest to ``t = k * speed / fps``
(s), so ``speed`` 2 plays twice as fast as real time; the last frame is the
last sample. MP4 uses the ffmpeg binary shipped in the imageio-ffmpeg wheel.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

# The file animations draw off screen; force=False keeps a backend pyplot already uses.
matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import animation  # noqa: E402

from afstik._extras import require_extra  # noqa: E402
from afstik.errors import InputError, check_positive  # noqa: E402
from afstik.io import atomic_path  # noqa: E402
from afstik.report.arm import joint_points  # noqa: E402
from afstik.report.folder import read_run  # noqa: E402

__all__ = ["animate", "movie_samples", "FORMATS"]

FORMATS = (".gif", ".mp4")


def movie_samples(t, fps: float, speed: float) -> np.ndarray:
    """Sample indices of the frames: nearest sample to ``k * speed / fps`` (s), and the last.

    >>> movie_samples(np.arange(11) * 0.1, fps=10, speed=2).tolist()
    [0, 2, 4, 6, 8, 10]
    """
    t = np.asarray(t, dtype=float)
    if t.size == 0:
        return np.zeros(0, dtype=int)
    step = speed / fps
    times = np.arange(0.0, t[-1] - t[0] + 1e-9 * step, step) + t[0]
    idx = np.clip(np.searchsorted(t, times - 1e-12), 0, t.size - 1)
    idx = np.unique(np.append(idx, t.size - 1))
    return idx


def animate(run_dir, out, fps: float = 20.0, speed: float = 1.0) -> Path:
    """Write the run in ``run_dir`` as ``out`` (``.gif`` or ``.mp4``); returns ``out``.

    ``fps`` frames per second of the file; ``speed`` seconds of simulated
    time per second of film. Written atomically (a temporary file, then
    renamed).
    """
    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise InputError("OUT", str(out), "a file name ending in .gif or .mp4")
    fps = check_positive("--fps", fps)
    speed = check_positive("--speed", speed)
    run_dir = Path(run_dir)
    if not (run_dir / "timeseries.csv").is_file():
        raise InputError("RUN_DIR", str(run_dir), "a folder with timeseries.csv (afstik run --out)")
    run = read_run(run_dir)
    if run.data.shape[0] == 0:
        raise InputError("RUN_DIR", str(run_dir), "a run with at least one sample")
    idx = movie_samples(run.t, fps, speed)
    kind, pts = joint_points(run, idx)
    dim = 2 if kind == "planar" else 3
    cols = [str(c) for c in ("xd_x", "xd_y", "xd_z") if c in run.columns][:dim]
    desired = run.block(cols)[idx] if len(cols) == dim else None
    allp = pts.reshape(-1, 3)[:, :dim]
    if desired is not None:
        allp = np.vstack([allp, desired])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    c, half = 0.5 * (lo + hi), 0.55 * float(np.max(hi - lo)) + 1e-3

    fig = plt.figure(figsize=(5, 5), dpi=80)
    if dim == 2:
        ax = fig.add_subplot()
        ax.set_aspect("equal")
        ax.set_xlim(c[0] - half, c[0] + half)
        ax.set_ylim(c[1] - half, c[1] + half)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    else:
        ax = fig.add_subplot(projection="3d")
        for setter, ci in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), c, strict=True):
            setter(ci - half, ci + half)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_zlabel("z (m)")
    if desired is not None:
        ax.plot(*desired.T, "--", color="gray", lw=1, label="desired")
    (trace,) = ax.plot(*pts[:1, -1, :dim].T, color="tab:red", lw=1.5, label="tip")
    (arm,) = ax.plot(*pts[0, :, :dim].T, "-o", color="tab:blue", lw=3, ms=5, label="arm")
    title = ax.set_title("")
    ax.legend(loc="upper right", fontsize=8)

    def draw(k: int):
        p = pts[k]
        tip = pts[: k + 1, -1]
        if dim == 2:
            arm.set_data(p[:, 0], p[:, 1])
            trace.set_data(tip[:, 0], tip[:, 1])
        else:
            arm.set_data_3d(p[:, 0], p[:, 1], p[:, 2])  # type: ignore[attr-defined]
            trace.set_data_3d(tip[:, 0], tip[:, 1], tip[:, 2])  # type: ignore[attr-defined]
        title.set_text(
            f"{run.metrics.get('robot', '')} {run.metrics.get('method', '')}  "
            f"t = {run.t[idx[k]]:.2f} s"
        )
        return arm, trace, title

    anim = animation.FuncAnimation(fig, draw, frames=len(idx), blit=False)
    writer = _writer(suffix, fps)
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        with atomic_path(out, suffix=".tmp" + suffix) as tmp:  # ffmpeg reads the format from it
            anim.save(str(tmp), writer=writer)
    finally:
        plt.close(fig)
    return out


def _writer(suffix: str, fps: float) -> animation.AbstractMovieWriter:
    """The GIF writer (pillow) or the MP4 writer (H.264 through imageio-ffmpeg's ffmpeg)."""
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)  # type: ignore[arg-type]
    ffmpeg = require_extra("imageio_ffmpeg", "report", "MP4 files need imageio-ffmpeg")
    matplotlib.rcParams["animation.ffmpeg_path"] = ffmpeg.get_ffmpeg_exe()
    return animation.FFMpegWriter(
        fps=fps,  # type: ignore[arg-type]
        codec="libx264",
        extra_args=["-pix_fmt", "yuv420p"],
    )
