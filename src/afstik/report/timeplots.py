"""Interactive time plots and the path plot of a group of runs (plotly figures).

Each figure overlays the runs of one group (the methods of one experiment or
one scenario). Series are decimated for display by
[`minmax_indices`][afstik.report.decimate.minmax_indices]; zoom and pan come with
plotly's toolbar. The error plot has two buttons, ``linear e`` and
``log |e|``, that switch between the signed errors on a linear axis and their
magnitudes on a logarithmic one (micrometre errors stay readable).
"""

from __future__ import annotations

import numpy as np

from afstik.report.decimate import minmax_indices
from afstik.report.folder import RunData

__all__ = ["time_figures", "path_figure", "fitted_scene", "SERIES", "PATH_FILL"]

#: Share of the 3-D scene's cube that the path's largest extent spans.
PATH_FILL = 0.95
#: Distance of the 3-D camera from the cube's centre (plotly's scene units).
CAMERA_DISTANCE = 2.1
#: Elevation (rad) of the camera above the path's plane, and its turn (rad) to the side.
CAMERA_TILT = 0.35
CAMERA_TURN = 0.45

#: Figure title, y-axis label and how to pick the columns of a run.
SERIES = (
    ("errors", "task error e (m or rad)", lambda r: [f"e_{a}" for a in r.axes]),
    ("gains kp", "kp (1/s²)", lambda r: [f"kp_{a}" for a in r.axes]),
    ("gains kd", "kd (1/s)", lambda r: [f"kd_{a}" for a in r.axes]),
    ("joint angles q", "q (rad or m)", lambda r: r.joint_columns("q")),
    ("torques", "τ (N·m or N)", lambda r: r.joint_columns("tau")),
    # a run with a scene: the smallest distance per obstacle over time (report.folder)
    ("distances to obstacles", "d (m)", lambda r: [c for c in r.columns if c.startswith("dist_")]),
)


def _layout(title: str, ylabel: str) -> dict:
    return {
        "title": {"text": title},
        "xaxis": {"title": {"text": "t (s)"}},
        "yaxis": {"title": {"text": ylabel}, "exponentformat": "e"},
        "height": 340,
        "margin": {"l": 70, "r": 20, "t": 50, "b": 45},
        "legend": {"font": {"size": 10}},
        "hovermode": "closest",
    }


def time_figures(runs: list[RunData], max_points: int = 1500) -> list:
    """Plotly figures of errors, gains, joint angles and (if present) torques.

    A figure is made only for series some run has; ``max_points`` bounds the
    displayed samples per trace (extrema kept).
    """
    import plotly.graph_objects as go

    figs = []
    for title, ylabel, pick in SERIES:
        traces, magnitudes = [], []
        for r in runs:
            cols = [c for c in pick(r) if c in r.columns]
            if not cols or r.data.shape[0] == 0:
                continue
            block = r.block(cols)
            idx = minmax_indices(block, max_points)
            t = r.t[idx].astype(np.float32)  # display precision: 7 digits, half the bytes
            for c, y in zip(cols, block[idx].T.astype(np.float32), strict=True):
                name = f"{r.name} {c}" if len(runs) > 1 else c
                traces.append(go.Scatter(x=t, y=y, mode="lines", name=name))
                magnitudes.append(
                    go.Scatter(x=t, y=np.abs(y), mode="lines", name=f"|{name}|", visible=False)
                )
        if not traces:
            continue
        if title != "errors":
            magnitudes = []
        fig = go.Figure(traces + magnitudes, _layout(title, ylabel))
        if magnitudes:
            # The toggle shows either the signed errors (linear axis) or their
            # magnitudes (log axis); both sets of traces are in the figure.
            n = len(traces)
            fig.update_layout(
                updatemenus=[
                    {
                        "type": "buttons",
                        "direction": "right",
                        "x": 1.0,
                        "xanchor": "right",
                        "y": 1.18,
                        "buttons": [
                            {
                                "label": "linear e",
                                "method": "update",
                                "args": [
                                    {"visible": [True] * n + [False] * n},
                                    {"yaxis.type": "linear"},
                                ],
                            },
                            {
                                "label": "log |e|",
                                "method": "update",
                                "args": [
                                    {"visible": [False] * n + [True] * n},
                                    {"yaxis.type": "log"},
                                ],
                            },
                        ],
                    }
                ]
            )
        figs.append(fig)
    return figs


def path_figure(runs: list[RunData], max_points: int = 1500):
    """The path, desired against actual: x-y (2-D) or x-y-z (3-D), or None.

    The desired path is drawn once (from the first run); every run's actual
    end-effector path is drawn over it.
    """
    import plotly.graph_objects as go

    runs = [r for r in runs if {"x_x", "x_y", "xd_x", "xd_y"} <= set(r.columns)]
    if not runs:
        return None
    three = all("x_z" in r.columns for r in runs)
    names = ("x", "y", "z") if three else ("x", "y")
    traces, drawn = [], []
    for k, r in enumerate(runs):
        for prefix, label in (("xd_", "desired"), ("x_", "actual")):
            if prefix == "xd_" and k > 0:
                continue
            block = r.block([prefix + a for a in names])
            idx = minmax_indices(block, max_points)
            p = block[idx].astype(np.float32)  # display precision
            drawn.append(block[idx])
            name = label if prefix == "xd_" else (f"{r.name}" if len(runs) > 1 else "actual")
            line = {"dash": "dash", "color": "black"} if prefix == "xd_" else {}
            if three:
                xyz = {"x": p[:, 0], "y": p[:, 1], "z": p[:, 2]}
                traces.append(go.Scatter3d(**xyz, mode="lines", name=name, line=line))
            else:
                traces.append(go.Scatter(x=p[:, 0], y=p[:, 1], mode="lines", name=name, line=line))
    layout = {
        "title": {"text": "path: desired and actual"},
        "height": 420,
        "margin": {"l": 60, "r": 20, "t": 50, "b": 45},
    }
    if three:
        layout["height"] = 520
        layout["scene"] = fitted_scene(np.vstack(drawn))
    else:
        layout["xaxis"] = {"title": {"text": "x (m)"}}
        layout["yaxis"] = {"title": {"text": "y (m)"}, "scaleanchor": "x"}
    return go.Figure(traces, layout)


def fitted_scene(points) -> dict:
    """A plotly 3-D scene with equal axis scales and a camera facing the path.

    ``points`` (N, 3) m: every drawn point. The three axes get the same
    range, a cube centred on the points' bounding box whose side is the
    largest extent over `PATH_FILL`, so a metre is as long on every
    axis and the figure-eight looks like one. The camera looks at the centre
    along the normal of the points' best-fit plane (their least principal
    axis, turned away from the world origin, where the robot stands), raised
    by `CAMERA_TILT` towards world z (or x for a horizontal path) and
    turned by `CAMERA_TURN` about it, so that depth stays readable.

    >>> import numpy as np
    >>> t = np.linspace(0, 2 * np.pi, 50)
    >>> sc = fitted_scene(np.c_[np.full(50, 0.5), 0.2 * np.sin(t), 0.4 + 0.1 * np.sin(2 * t)])
    >>> sc["aspectmode"], [round(float(v), 3) for v in sc["xaxis"]["range"]]
    ('cube', [0.29, 0.71])
    """
    P = np.asarray(points, dtype=float)
    lo, hi = P.min(axis=0), P.max(axis=0)
    centre = (lo + hi) / 2
    half = max(float((hi - lo).max()), 1e-6) / 2 / PATH_FILL
    _, _, Vt = np.linalg.svd(P - P.mean(axis=0), full_matrices=False)
    n = Vt[-1] if Vt.shape[0] == 3 else np.array([1.0, 0.0, 0.0])
    if n @ centre < 0:
        n = -n
    up = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    side = np.cross(up, n)
    side /= np.linalg.norm(side)
    flat = np.cos(CAMERA_TURN) * n + np.sin(CAMERA_TURN) * side
    d = np.cos(CAMERA_TILT) * flat + np.sin(CAMERA_TILT) * up
    eye = CAMERA_DISTANCE * d / np.linalg.norm(d)
    axis = {a: {"title": {"text": f"{a} (m)"}, "range": [float(c - half), float(c + half)]}
            for a, c in zip("xyz", centre, strict=True)}  # fmt: skip
    return {
        "aspectmode": "cube",
        **{f"{a}axis": v for a, v in axis.items()},
        "camera": {
            "eye": dict(zip("xyz", (float(v) for v in eye), strict=True)),
            "center": {"x": 0.0, "y": 0.0, "z": 0.0},
            "up": {"x": 0.0, "y": 0.0, "z": 1.0},
        },
    }
