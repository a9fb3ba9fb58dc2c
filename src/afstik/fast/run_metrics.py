"""A run's tracking and gain metrics in one compiled pass over its recorded arrays.

[`run_metrics`][afstik.fast.run_metrics.run_metrics] gives what
[`tracking_metrics`][afstik.sim.metrics.tracking_metrics] and
[`gain_metrics`][afstik.sim.metrics.gain_metrics] give (the document of
[`SimulationResult.metrics`][afstik.sim.result.SimulationResult.metrics]), from one call of
[`metrics_pass`][afstik.fast.run_metrics.metrics_pass] instead of some thirty numpy reductions
and temporaries (about 40 ms of an 80,001-sample run, more than its compiled loop).

It sums in numpy's order, so the values are those of the numpy functions (the tests
hold them to 1e-12; on ``(N, m)`` arrays with ``m >= 2`` they are the same floats):
numpy reduces an ``(N, m)`` array along axis 0 row after row. The trapezoidal sums, the
late squares and the gains' total variation are the terms of the batch kernel's
on-the-fly metrics (`afstik.fast.step.accumulate_metrics`,
`accumulate_gain_metrics`), in their order,
but kept in local sums, one axis at a time: calling those helpers row by row, whose sums
live in the metrics buffer, made the pass two to four times slower (2.5 to 4.9 ms against
about 1 ms on 80,001 samples, measured under load). Two differ from the batch's on
purpose: the settling time takes ``|e| > tol`` as numpy does (a nan is not above the
band), and the gains' standard deviation is numpy's two passes (the mean, then the
squared deviations) rather than the batch's shifted sums.
"""

from __future__ import annotations

import math

import numpy as np

from afstik.fast.jit import INLINE, JIT, compiled

__all__ = ["run_metrics", "metrics_pass", "OUT_NAMES"]

#: Rows of ``metrics_pass``'s output, in the order of the metrics document.
OUT_NAMES = (
    "IAE",
    "ISE",
    "ITAE",
    "max_abs_error",
    "rms_after_transient",
    "settling_time",
    "kp_sd",
    "kp_tv_per_s",
    "kd_sd",
    "kd_tv_per_s",
)


@compiled(JIT)
def metrics_pass(t, e, kp, kd, transient, settle_tol, out):  # noqa: PLR0913
    """Fill ``out`` (10, m) with the metrics (`OUT_NAMES`) of ``e``, ``kp``, ``kd`` (N, m) at
    ``t`` (N,) s, ``N >= 2``; ``transient`` (s) and ``settle_tol`` (m or rad) as in
    ``tracking_metrics``."""
    for i in range(e.shape[1]):
        _error_column(t, e, i, transient, settle_tol, out)
        for r, K in ((6, kp), (8, kd)):
            _gain_column(t, K, i, transient, r, out)


@compiled(INLINE)
def _error_column(t, e, i, transient, settle_tol, out):
    """Rows IAE .. settling_time of axis ``i``: `accumulate_metrics`'s sums, in its order."""
    N = t.shape[0]
    iae = ise = itae = big = late_sq = 0.0
    late = 0
    above = -1
    pa = pt = 0.0
    for k in range(N):
        x = e[k, i]
        ae = abs(x)
        tt = t[k]
        if k > 0:
            h = tt - pt
            iae += 0.5 * (ae + pa) * h
            ise += 0.5 * (ae * ae + pa * pa) * h
            itae += 0.5 * (tt * ae + pt * pa) * h
        if ae > big or ae != ae:
            big = ae
        if tt >= transient:
            late_sq += x * x
            late += 1
        if ae > settle_tol:  # numpy's test: a nan is not above the band
            above = k
        pa = ae
        pt = tt
    out[0, i], out[1, i], out[2, i], out[3, i] = iae, ise, itae, big
    out[4, i] = math.sqrt(late_sq / late) if late > 0 else math.nan
    out[5, i] = t[above + 1] if above + 1 < N else math.nan


@compiled(INLINE)
def _gain_column(t, K, i, transient, r, out):
    """Rows ``r`` (sd) and ``r + 1`` (variation per s) of axis ``i`` after ``transient``:
    numpy's mean, then its squared deviations; `accumulate_gain_metrics`'s variation."""
    n = 0
    s1 = tv = prev = 0.0
    t0 = t1 = 0.0
    for k in range(t.shape[0]):
        if t[k] >= transient:
            g = K[k, i]
            if n == 0:
                t0 = t[k]
            else:
                tv += abs(g - prev)
            s1 += g
            prev = g
            t1 = t[k]
            n += 1
    s2 = 0.0
    if n > 0:
        mean = s1 / n
        for k in range(t.shape[0]):
            if t[k] >= transient:
                d = K[k, i] - mean
                s2 += d * d
    out[r, i] = math.sqrt(s2 / n) if n > 0 else math.nan
    span = t1 - t0 if n > 1 else 0.0
    out[r + 1, i] = tv / span if span > 0 else math.nan


def run_metrics(
    t, e, kp, kd, axes, transient: float = 2.0, settle_tol: float = 1e-3
) -> dict[str, dict[str, float]]:
    """``tracking_metrics(t, e, ...) | gain_metrics(t, kp, kd, ...)``: ``{name: {axis: value}}``.

    ``t`` (N,) s; ``e``, ``kp``, ``kd`` (N, m); under two samples the numpy functions
    themselves answer.
    """
    t = np.ascontiguousarray(t, dtype=float)
    if len(t) < 2:
        from afstik.sim.metrics import gain_metrics, tracking_metrics

        out = tracking_metrics(t, e, axes, transient, settle_tol)
        return out | gain_metrics(t, kp, kd, axes, transient)
    m = len(axes)
    c = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    res = np.empty((len(OUT_NAMES), m))
    metrics_pass(t, c(e), c(kp), c(kd), float(transient), float(settle_tol), res)
    return {
        name: {a: float(res[r, i]) for i, a in enumerate(axes)} for r, name in enumerate(OUT_NAMES)
    }
