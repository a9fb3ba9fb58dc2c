"""Tracking metrics per task axis (eq. 19 and a few more).

All integrals are trapezoidal over the samples ``t_0 = 0 .. t_N = T`` (s), in
SI units of the axis (m or rad):

    IAE  = int |e| dt        ISE = int e^2 dt        ITAE = int t |e| dt

plus the largest ``|e|``, the RMS error after an initial transient, and the
settling time: the first instant after which ``|e|`` stays below a tolerance.

[`gain_metrics`][afstik.sim.metrics.gain_metrics] measures how much the gains
themselves move after the same transient (the chatter of a fuzzy supervisor
under noise): the standard deviation of ``kp`` and ``kd`` and their total
variation per second, ``sum_k |K_k - K_{k-1}| / (t_last - t_first)``.

Examples
--------
>>> import numpy as np
>>> t = np.linspace(0.0, 1.0, 1001)
>>> m = tracking_metrics(t, np.stack([np.exp(-t)], axis=1), ("x",))
>>> round(m["IAE"]["x"], 6)   # 1 - 1/e
0.632121
>>> kp = np.stack([450 + np.sin(40 * t)], axis=1)
>>> g = gain_metrics(t, kp, kp, ("x",), transient=0.5)
>>> round(g["kp_sd"]["x"], 2), round(g["kp_tv_per_s"]["x"], 1)  # whole periods: 0.71, 25.5
(0.72, 24.7)
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "tracking_metrics",
    "gain_metrics",
    "trapezoid",
    "settling_time",
    "METRIC_NAMES",
    "GAIN_METRIC_NAMES",
]

METRIC_NAMES = ("IAE", "ISE", "ITAE", "max_abs_error", "rms_after_transient", "settling_time")
#: The gains' own statistics after the transient (1/s^2 and 1/s; per s for the variations).
GAIN_METRIC_NAMES = ("kp_sd", "kp_tv_per_s", "kd_sd", "kd_tv_per_s")


def trapezoid(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Trapezoidal integral of ``y`` (shape ``(N, ...)``) over ``t`` (shape ``(N,)``)."""
    if len(t) < 2:
        return np.zeros(np.shape(y)[1:])
    dt = np.diff(t).reshape((-1,) + (1,) * (np.ndim(y) - 1))
    return np.sum(0.5 * (y[1:] + y[:-1]) * dt, axis=0)


def settling_time(t: np.ndarray, abs_e: np.ndarray, tol: float) -> float:
    """First ``t_k`` after which ``abs_e`` stays ``<= tol``; nan if it never does."""
    if len(t) == 0:
        return float("nan")
    above = np.nonzero(abs_e > tol)[0]
    if above.size == 0:
        return float(t[0])
    k = above[-1] + 1
    return float(t[k]) if k < len(t) else float("nan")


def tracking_metrics(
    t: np.ndarray,
    e: np.ndarray,
    axes,
    transient: float = 2.0,
    settle_tol: float = 1e-3,
) -> dict[str, dict[str, float]]:
    """Metrics per axis: ``{metric: {axis: value}}``.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Sample times (s).
    e : ndarray, shape (N, m)
        Task errors (m or rad).
    axes : sequence of str
        Axis names, ``m`` of them.
    transient : float
        Seconds excluded from ``rms_after_transient``.
    settle_tol : float
        Tolerance (m or rad) that defines ``settling_time``.
    """
    t = np.asarray(t, dtype=float)
    e = np.asarray(e, dtype=float)
    ae = np.abs(e)
    out = {
        "IAE": trapezoid(ae, t),
        "ISE": trapezoid(e**2, t),
        "ITAE": trapezoid(t[:, None] * ae, t),
        "max_abs_error": ae.max(axis=0) if len(t) else np.full(len(axes), np.nan),
    }
    late = t >= transient
    out["rms_after_transient"] = (
        np.sqrt(np.mean(e[late] ** 2, axis=0)) if np.any(late) else np.full(len(axes), np.nan)
    )
    out["settling_time"] = np.array(
        [settling_time(t, ae[:, i], settle_tol) for i in range(len(axes))]
    )
    return {k: {a: float(v[i]) for i, a in enumerate(axes)} for k, v in out.items()}


def gain_metrics(
    t: np.ndarray, kp: np.ndarray, kd: np.ndarray, axes, transient: float = 2.0
) -> dict[str, dict[str, float]]:
    """The gains' chatter per axis, after ``transient`` s: ``{name: {axis: value}}``.

    ``kp_sd``, ``kd_sd``: the (population) standard deviation of the gain over
    the samples ``t_k >= transient`` (1/s^2, 1/s); ``kp_tv_per_s``,
    ``kd_tv_per_s``: its total variation over those samples per second,
    ``sum |K_k - K_{k-1}| / (t_last - t_first)`` (1/s^3, 1/s^2). The same cut
    as ``rms_after_transient`` of [`tracking_metrics`][afstik.sim.metrics.tracking_metrics]; nan
    without a sample (standard deviation) or two (variation) after it. Fixed
    gains give 0 and 0.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Sample times (s).
    kp, kd : ndarray, shape (N, m)
        The gains of every sample.
    axes : sequence of str
        Axis names, ``m`` of them.
    transient : float
        Seconds left out.
    """
    t = np.asarray(t, dtype=float)
    late = t >= transient
    tl = t[late]
    out: dict[str, dict[str, float]] = {name: {} for name in GAIN_METRIC_NAMES}
    for key, k in (("kp", kp), ("kd", kd)):
        kl = np.asarray(k, dtype=float)[late]
        sd = kl.std(axis=0) if len(tl) else np.full(len(axes), np.nan)
        span = tl[-1] - tl[0] if len(tl) > 1 else 0.0
        tv = (
            np.abs(np.diff(kl, axis=0)).sum(axis=0) / span
            if span > 0
            else np.full(len(axes), np.nan)
        )
        for i, a in enumerate(axes):
            out[f"{key}_sd"][a] = float(sd[i])
            out[f"{key}_tv_per_s"][a] = float(tv[i])
    return out
