"""3-D path figures: tool frames from the rotation-vector columns."""

from __future__ import annotations

import json

import numpy as np
import pytest

from afstik.plots.path3d import frame_rotations, main, plot_path3d, read_reference


def test_frame_rotations_match_pinocchio():
    pin = pytest.importorskip("pinocchio")
    rng = np.random.default_rng(3)
    r = np.vstack([np.zeros(3), 1e-14 * np.ones(3), rng.normal(size=(5, 3))])
    R_ref = pin.exp3(rng.normal(size=3))
    R = frame_rotations(r, R_ref)
    for rk, Rk in zip(r, R, strict=True):
        np.testing.assert_allclose(Rk, pin.exp3(rk) @ R_ref, atol=1e-12)


def _pose_run(tmp_path):
    t = np.linspace(0, 2, 201)
    cols = {"t": t}
    path = np.stack([0.4 + 0.1 * np.cos(t), 0.1 * np.sin(t), 0.3 + 0 * t], axis=1)
    rot = np.stack([0 * t, 0 * t, t], axis=1)
    for i, a in enumerate(("x", "y", "z")):
        cols[f"xd_{a}"], cols[f"x_{a}"] = path[:, i], path[:, i] + 1e-4 * np.exp(-t)
        cols[f"e_{a}"] = cols[f"xd_{a}"] - cols[f"x_{a}"]
    for i, a in enumerate(("rx", "ry", "rz")):
        cols[f"xd_{a}"], cols[f"x_{a}"] = rot[:, i], rot[:, i] + 1e-3 * np.exp(-t)
        cols[f"e_{a}"] = cols[f"xd_{a}"] - cols[f"x_{a}"]
    header = list(cols)
    np.savetxt(
        tmp_path / "timeseries.csv",
        np.stack([cols[h] for h in header], axis=1),
        delimiter=",",
        header=",".join(header),
        comments="",
    )
    settings = {"settings": {"R_ref": np.eye(3).tolist()}}  # as afstik run writes it
    (tmp_path / "metrics.json").write_text(json.dumps(settings))
    return cols


def test_pose_figure_draws_frames(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    cols = _pose_run(tmp_path)
    fig = plot_path3d(cols, "pose", R_ref=np.eye(3), frames=5)
    ax3d, ax2 = fig.axes
    # desired + actual paths, plus 2 x 5 frames of 3 axes each
    assert len(ax3d.lines) == 2 + 2 * 5 * 3
    assert len(ax2.lines) == 2  # position and orientation error
    np.testing.assert_allclose(read_reference(tmp_path), np.eye(3))
    assert main([str(tmp_path), str(tmp_path / "fig.png")]) == 0
    assert (tmp_path / "fig.png").stat().st_size > 1000
