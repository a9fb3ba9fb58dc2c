"""The arm animation on the page: links moving along the path, play/pause, a time slider.

Planar arms are drawn in 2-D, URDF arms as a 3-D stick figure through their
joint frames ([`afstik.report.arm`][afstik.report.arm]); the tip leaves its trace and the
desired path is drawn dashed. The joint positions are computed here, in
Python, at up to ``max_frames`` samples spread evenly over the run, and
embedded in the page as JSON; the page's script only moves the figure to
the sample the slider names (``Plotly.restyle``). A run selector switches
between the runs of a group.
"""

from __future__ import annotations

import html
import json
from typing import NamedTuple

import numpy as np

from afstik._extras import require_extra
from afstik.report.arm import joint_points
from afstik.report.folder import RunData

__all__ = ["frame_samples", "arm_animation", "ANIMATION_JS"]


def frame_samples(n_samples: int, max_frames: int = 300) -> np.ndarray:
    """Sample indices of the animation frames: evenly spread, first and last included.

    >>> frame_samples(11, 3).tolist()
    [0, 5, 10]
    """
    if n_samples <= 0:
        return np.zeros(0, dtype=int)
    f = min(int(max_frames), n_samples)
    return np.unique(np.linspace(0, n_samples - 1, f).round().astype(int))


def _bounds(arrays: list[np.ndarray], dim: int) -> list[list[float]]:
    pts = np.concatenate([a.reshape(-1, 3)[:, :dim] for a in arrays if a.size])
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)) * 1.08 + 1e-3
    return [[float(c - half), float(c + half)] for c in centre]


class Frames(NamedTuple):
    """The animation's data: one entry per drawable run, their points and the desired path.

    ``entries`` holds each run's name, status, frame times (s), sample
    indices and joint points (m); ``arrays`` the same points as arrays (for
    the axis ranges); ``desired`` the desired path at the first run's frames
    (shape ``(F, 3)``, m) or None; ``kind`` is ``"planar"`` or ``"spatial"``.
    """

    entries: list[dict]
    arrays: list[np.ndarray]
    desired: np.ndarray | None
    kind: str | None


def arm_animation(runs: list[RunData], div_id: str, max_frames: int = 300) -> str | None:
    """HTML for the animation of the runs of one group, or None if none can be drawn.

    The fragment holds the controls, the plotly figure (``div_id``) and the
    JSON data; `ANIMATION_JS` (once per page) makes it move.
    """
    go = require_extra("plotly.graph_objects", "report", "the report needs plotly")
    entries, arrays, desired, kind = _frames(runs, max_frames)
    if not entries:
        return None
    dim = 2 if kind == "planar" else 3
    if desired is not None:
        arrays.append(desired[None])
    rng = _bounds(arrays, dim)
    p0 = np.asarray(entries[0]["points"][0])
    dx = desired if desired is not None else np.zeros((0, 3))
    traces, layout = (_planar_figure if dim == 2 else _spatial_figure)(go, dx, p0, rng)
    layout.update(
        {
            "height": 480,
            "margin": {"l": 50, "r": 20, "t": 30, "b": 40},
            "title": {"text": "arm"},
            "uirevision": "keep",
        }
    )
    fig = go.Figure(traces, layout)
    plot = fig.to_html(
        full_html=False,
        include_plotlyjs=False,
        div_id=div_id,
        config={"displaylogo": False, "responsive": True},
    )
    return _fragment(entries, dim, div_id, plot)


def _frames(runs: list[RunData], max_frames: int) -> Frames:
    """The frames of every run that has joint columns and is drawn like the first such run."""
    entries, arrays, desired = [], [], None
    kind = None
    for r in runs:
        if r.data.shape[0] == 0 or not r.joint_columns("q"):
            continue
        samples = frame_samples(r.data.shape[0], max_frames)
        k, pts = joint_points(r, samples)
        if kind is None:
            kind = k
        elif k != kind:
            continue
        arrays.append(pts)
        entries.append(
            {
                "name": r.name,
                "status": r.status,
                "t": [float(v) for v in r.t[samples]],
                "samples": [int(s) for s in samples],
                "points": np.round(pts, 12).tolist(),
            }
        )
        if desired is None and {"xd_x", "xd_y"} <= set(r.columns):
            cols = ["xd_x", "xd_y"] + (["xd_z"] if "xd_z" in r.columns else [])
            d = r.block(cols)[samples]
            desired = np.zeros((d.shape[0], 3))
            desired[:, : d.shape[1]] = d
    return Frames(entries, arrays, desired, kind)


def _planar_figure(go, dx: np.ndarray, p0: np.ndarray, rng) -> tuple[list, dict]:
    """2-D traces (desired path, tip trace, arm at frame 0) and axes, equal scales (m)."""
    traces = [
        go.Scatter(
            x=dx[:, 0],
            y=dx[:, 1],
            mode="lines",
            name="desired path",
            line={"dash": "dash", "color": "gray"},
        ),
        go.Scatter(
            x=[p0[-1, 0]],
            y=[p0[-1, 1]],
            mode="lines",
            name="tip trace",
            line={"color": "#d62728"},
        ),
        go.Scatter(
            x=p0[:, 0],
            y=p0[:, 1],
            mode="lines+markers",
            name="arm",
            line={"width": 6, "color": "#1f77b4"},
            marker={"size": 10},
        ),
    ]
    layout: dict[str, object] = {
        "xaxis": {"range": rng[0], "title": {"text": "x (m)"}},
        "yaxis": {"range": rng[1], "title": {"text": "y (m)"}, "scaleanchor": "x"},
    }
    return traces, layout


def _spatial_figure(go, dx: np.ndarray, p0: np.ndarray, rng) -> tuple[list, dict]:
    """3-D traces (desired path, tip trace, arm at frame 0) in a cube scene (m)."""
    traces = [
        go.Scatter3d(
            x=dx[:, 0],
            y=dx[:, 1],
            z=dx[:, 2],
            mode="lines",
            name="desired path",
            line={"dash": "dash", "color": "gray"},
        ),
        go.Scatter3d(
            x=[p0[-1, 0]],
            y=[p0[-1, 1]],
            z=[p0[-1, 2]],
            mode="lines",
            name="tip trace",
            line={"color": "#d62728", "width": 4},
        ),
        go.Scatter3d(
            x=p0[:, 0],
            y=p0[:, 1],
            z=p0[:, 2],
            mode="lines+markers",
            name="arm",
            line={"width": 8, "color": "#1f77b4"},
            marker={"size": 4},
        ),
    ]
    axes = [{"range": r, "title": {"text": f"{a} (m)"}} for r, a in zip(rng, "xyz", strict=True)]
    layout: dict[str, object] = {
        "scene": {"xaxis": axes[0], "yaxis": axes[1], "zaxis": axes[2], "aspectmode": "cube"},
    }
    return traces, layout


def _fragment(entries: list[dict], dim: int, div_id: str, plot: str) -> str:
    """The controls (run selector, play, slider, time), the figure and the JSON data."""
    options = "".join(
        f'<option value="{i}">{html.escape(e["name"])} ({html.escape(e["status"])})</option>'
        for i, e in enumerate(entries)
    )
    n = len(entries[0]["samples"])
    data = json.dumps({"dim": dim, "runs": entries}, separators=(",", ":"))
    return (
        f'<div class="anim" data-plot="{div_id}">'
        f'<div class="controls"><label>run <select class="anim-run">{options}</select></label> '
        '<button type="button" class="anim-play">play</button> '
        f'<input type="range" class="anim-slider" min="0" max="{n - 1}" value="0" step="1"> '
        '<span class="anim-time">t = 0 s</span></div>'
        f"{plot}"
        f'<script type="application/json" class="anim-data">{data}</script></div>'
    )


#: The page script that drives every ``.anim`` block (once per page).
ANIMATION_JS = r"""
(function () {
  window.afstikAnimations = {};
  function setup(root) {
    var data = JSON.parse(root.querySelector('.anim-data').textContent);
    var gd = document.getElementById(root.dataset.plot);
    var slider = root.querySelector('.anim-slider');
    var play = root.querySelector('.anim-play');
    var runSel = root.querySelector('.anim-run');
    var label = root.querySelector('.anim-time');
    var state = {run: 0, frame: 0, timer: null};
    function run() { return data.runs[state.run]; }
    function show(k) {
      var r = run();
      k = Math.max(0, Math.min(r.samples.length - 1, k | 0));
      state.frame = k;
      slider.value = k;
      var p = r.points[k];
      var tip = r.points.slice(0, k + 1).map(function (f) { return f[f.length - 1]; });
      var upd = {x: [tip.map(function (v) { return v[0]; }), p.map(function (v) { return v[0]; })],
                 y: [tip.map(function (v) { return v[1]; }), p.map(function (v) { return v[1]; })]};
      if (data.dim === 3) {
        upd.z = [tip.map(function (v) { return v[2]; }), p.map(function (v) { return v[2]; })];
      }
      Plotly.restyle(gd, upd, [1, 2]);
      label.textContent = 't = ' + r.t[k].toFixed(3) + ' s';
      root.dataset.frame = k;
      root.dataset.sample = r.samples[k];
    }
    function stop() {
      if (state.timer) { clearInterval(state.timer); state.timer = null; }
      play.textContent = 'play';
    }
    play.addEventListener('click', function () {
      if (state.timer) { stop(); return; }
      if (state.frame >= run().samples.length - 1) { show(0); }
      play.textContent = 'pause';
      state.timer = setInterval(function () {
        if (state.frame >= run().samples.length - 1) { stop(); return; }
        show(state.frame + 1);
      }, 50);
    });
    slider.addEventListener('input', function () { stop(); show(+slider.value); });
    runSel.addEventListener('change', function () {
      stop();
      state.run = +runSel.value;
      slider.max = run().samples.length - 1;
      root.dataset.run = state.run;
      show(0);
    });
    root.dataset.run = 0;
    show(0);
    window.afstikAnimations[root.dataset.plot] = {data: data, show: show, state: state};
  }
  window.addEventListener('load', function () {
    document.querySelectorAll('.anim').forEach(setup);
    document.body.dataset.ready = '1';
  });
})();
"""
