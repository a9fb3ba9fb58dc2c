"""What a run report leads with, and the settings it folds away at the end.

[`headline_html`][afstik.report.summary.headline_html] is the first thing a reader sees: the run's
status, its length, and per task axis the integral of absolute error (IAE), the largest
and the RMS error after the initial transient (`TRANSIENT` s, the
default of [`tracking_metrics`][afstik.sim.metrics.tracking_metrics]), in the axis' unit
(m or rad), plus the torque clips and joint-limit clamps the run recorded.
The errors after the transient are computed from ``timeseries.csv``.

[`settings_html`][afstik.report.summary.settings_html] writes ``metrics.json``'s description of the
run as a two-column table a person can read: nested records as ``key value`` lists
(no JSON), numbers to four significant digits, per-joint lists next to the
joint names, and rotation matrices such as ``R_ref`` as a matrix with the
equivalent angle and axis.

Example
-------
>>> readable([[1.0, 0.0], [0.0, 1.0]])
'[1, 0; 0, 1]'
>>> readable({"lower": 0, "upper": 2})
'lower 0 · upper 2'
"""

from __future__ import annotations

import html

import numpy as np

from afstik.report.folder import BAD_STATUSES, RunData
from afstik.report.tables import table_html
from afstik.sim.metrics import GAIN_METRIC_NAMES, gain_metrics

__all__ = ["TRANSIENT", "headline_metrics", "headline_html", "settings_html", "readable"]

#: Initial transient (s) left out of the "after the transient" errors.
TRANSIENT = 2.0
#: metrics.json keys shown in the headline, not among the settings.
_RESULT_KEYS = {
    "IAE", "ISE", "ITAE", "max_abs_error", "rms_after_transient", "settling_time",
    "status", "reason", "samples", "axes", "max_abs_tau", "max_abs_tau_commanded",
    *GAIN_METRIC_NAMES,
}  # fmt: skip


def _num(v) -> str:
    if isinstance(v, bool) or v is None:
        return {True: "yes", False: "no", None: "—"}[v]
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if v != v else f"{v:.4g}"
    return str(v)


def _rotation_text(R: np.ndarray) -> str:
    angle = float(np.arccos(np.clip((np.trace(R) - 1) / 2, -1.0, 1.0)))
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if np.linalg.norm(w) < 1e-9:  # 0 or 180 degrees: the axis is the eigenvector of 1
        vals, vecs = np.linalg.eigh((R + R.T) / 2)
        w = vecs[:, int(np.argmax(vals))]
    axis = w / (np.linalg.norm(w) or 1.0)
    rows = "; ".join(", ".join(f"{x:.4f}" for x in r) for r in R)
    about = ", ".join(f"{a:.3f}" for a in axis)
    return f"[{rows}] (rotation of {np.degrees(angle):.2f}° about ({about}))"


def readable(v, names=None) -> str:
    """A settings value as one line of text: lists compact, records as ``key value`` pairs.

    ``names`` (the joint names) label a list with one number per joint.
    """
    if isinstance(v, dict):
        if not v:
            return "none"
        parts = []
        for k, x in v.items():
            text = readable(x, names)
            parts.append(f"{k} ({text})" if isinstance(x, dict) and x else f"{k} {text}")
        return " · ".join(parts)
    if isinstance(v, list | tuple):
        if not v:
            return "none"
        if all(isinstance(r, list) and all(isinstance(x, int | float) for x in r) for r in v):
            R = np.array(v, dtype=float)
            if R.shape == (3, 3) and np.allclose(R @ R.T, np.eye(3), atol=1e-6):
                return _rotation_text(R)
            return "[" + "; ".join(", ".join(_num(x) for x in r) for r in v) + "]"
        numbers = all(isinstance(x, int | float) and not isinstance(x, bool) for x in v)
        if numbers and names is not None and len(v) == len(names) and len(v) > 1:
            return ", ".join(f"{n} {_num(x)}" for n, x in zip(names, v, strict=True))
        return "[" + ", ".join(readable(x, names) for x in v) + "]"
    return _num(v)


def headline_metrics(run: RunData, transient: float = TRANSIENT) -> list[list[str]]:
    """Rows ``axis, unit, IAE, max |e|, RMS e`` (after ``transient`` s), header first; then,
    when the run recorded its gains, their chatter after the same transient: the standard
    deviation and the total variation per second of kp and kd
    ([`gain_metrics`][afstik.sim.metrics.gain_metrics])."""
    late = run.t >= transient
    iae = run.metrics.get("IAE") or {}
    rows = [["axis", "unit", "IAE (unit·s)", f"max |e| after {transient:g} s",
             f"RMS e after {transient:g} s"]]  # fmt: skip
    gains = all(f"kp_{a}" in run.columns and f"kd_{a}" in run.columns for a in run.axes)
    if gains:
        rows[0] += ["kp sd (1/s²)", "kp TV/s", "kd sd (1/s)", "kd TV/s"]
        kp, kd = run.block([f"kp_{a}" for a in run.axes]), run.block([f"kd_{a}" for a in run.axes])
        g = gain_metrics(run.t, kp, kd, run.axes, transient)
    for a in run.axes:
        e = run.column(f"e_{a}")
        unit = "rad" if a.startswith("r") or a == "phi" else "m"
        mx = _num(float(np.abs(e[late]).max())) if np.any(late) else "—"
        rms = _num(float(np.sqrt(np.mean(e[late] ** 2)))) if np.any(late) else "—"
        rows.append([a, unit, _num(iae.get(a)), mx, rms])
        if gains:
            vals = (g[name][a] for name in ("kp_sd", "kp_tv_per_s", "kd_sd", "kd_tv_per_s"))
            rows[-1] += ["—" if np.isnan(v) else _num(v) for v in vals]
    return rows


def _counts(m: dict) -> list[str]:
    out = [f"{m.get('samples', '?')} samples of {_num(m.get('dt'))} s"]
    if "torque_clips" in m:
        out.append(f"torque clips {m['torque_clips']}")
    lim = m.get("joint_limits")
    if isinstance(lim, dict) and "clamps" in lim:
        out.append(f"joint-limit clamps {lim['clamps']} ({lim.get('handling', '?')})")
    return out


def headline_html(run: RunData, transient: float = TRANSIENT) -> str:
    """The status line and the per-axis metrics table of one run."""
    m = run.metrics
    cls = "status-bad" if run.status in BAD_STATUSES else "status-ok"
    reason = f" ({html.escape(str(m['reason']))})" if m.get("reason") else ""
    desc = " · ".join(html.escape(str(m.get(k))) for k in ("robot", "trajectory", "method"))
    line = (
        f'<p class="headline">Status: <span class="{cls}">{html.escape(run.status)}</span>'
        f"{reason} · {desc} · " + " · ".join(html.escape(c) for c in _counts(m)) + "</p>"
    )
    note = ""
    if not np.any(run.t >= transient):
        note = f'<p class="note">The run is shorter than the {transient:g} s transient.</p>'
    return line + table_html(headline_metrics(run, transient), "metrics") + note


def settings_html(m: dict) -> str:
    """The run's description (metrics.json less its results), folded: a ``<details>`` block."""
    settings = m.get("settings") or {}
    names = settings.get("joint_names")
    flat = {k: v for k, v in m.items() if k not in _RESULT_KEYS and k != "settings"}
    # the joint-limit record (top level) already says how limits were handled
    flat.update({k: v for k, v in settings.items() if k not in flat})
    rows = [["setting", "value"]]
    rows += [[k.replace("_", " "), readable(v, names)] for k, v in flat.items()]
    return (
        '<details class="settings"><summary>Settings</summary>'
        + table_html(rows, "settings")
        + "</details>"
    )
