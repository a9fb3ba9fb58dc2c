"""A run's tracking and gain metrics in one compiled pass over its recorded arrays.

[`run_metrics`][afstik.fast.run_metrics.run_metrics] gives what
[`tracking_metrics`][afstik.sim.metrics.tracking_metrics] and
[`gain_metrics`][afstik.sim.metrics.gain_metrics] give (the document of
[`SimulationResult.metrics`][afstik.sim.result.SimulationResult.metrics]), from one call of
[`metrics_pass`][afstik.fast.run_metrics.metrics_pass] instead of some thirty numpy reductions
and temporaries (about 40 ms of an 80,001-sample run, more than its compiled loop).

It sums in numpy's order, so the values are those of the numpy functions (the tests
hold them to 1e-12; on ``(N, m)`` arrays with ``m >= 2`` they are the same floats):
numpy reduces an ``(N, m)`` array along axis 0 row after row, and the trapezoidal sums,
the late squares, the total variations and the counts are those of the batch kernel's
on-the-fly metrics ([`accumulate_metrics`][afstik.fast.step.accumulate_metrics],
[`accumulate_gain_metrics`][afstik.fast.step.accumulate_gain_metrics]), called here row
by row. Two differ from the batch's on purpose: the settling time takes ``|e| > tol`` as
numpy does (a nan is not above the band), and the gains' standard deviation is numpy's
two passes (the mean, then the squared deviations) rather than the batch's shifted sums.
"""

from __future__ import annotations

import math

import numpy as np

from afstik.fast.jit import JIT, compiled
from afstik.fast.records import (
    G_KD,
    G_KP,
    G_TV,
    M_GN,
    M_GT0,
    M_GT1,
    M_IAE,
    M_ISE,
    M_ITAE,
    M_LATE_N,
    M_LATE_SQ,
    M_MAX,
    N_METRIC_ROWS,
    T_E,
    T_KD,
    T_KP,
    T_ROWS,
    Dims,
)
from afstik.fast.step import accumulate_gain_metrics, accumulate_metrics, reset_metrics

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
def metrics_pass(t, e, kp, kd, transient, settle_tol, out, dims):  # noqa: PLR0913
    """Fill ``out`` (10, m) with the metrics (`OUT_NAMES`) of ``e``, ``kp``, ``kd`` (N, m) at
    ``t`` (N,) s, ``N >= 2``; ``transient`` (s) and ``settle_tol`` (m or rad) as in
    ``tracking_metrics``. ``dims``: a `Dims` whose ``m`` has one entry per axis."""
    N = t.shape[0]
    m = len(dims.m)
    M = np.zeros((N_METRIC_ROWS, m))
    reset_metrics(M, m)
    tk = np.zeros((T_ROWS, m))
    above = np.full(m, -1)
    s1 = np.zeros((2, m))
    prev_t = 0.0
    for k in range(N):
        tt = t[k]
        for i in range(m):
            tk[T_E, i] = e[k, i]
            tk[T_KP, i] = kp[k, i]
            tk[T_KD, i] = kd[k, i]
            if abs(e[k, i]) > settle_tol:
                above[i] = k
        accumulate_metrics(M, transient, settle_tol, tk, k, tt, prev_t, dims)
        accumulate_gain_metrics(M, transient, tk, tt, dims)
        if tt >= transient:
            for i in range(m):
                s1[0, i] += kp[k, i]
                s1[1, i] += kd[k, i]
        prev_t = tt
    for i in range(m):
        out[0, i] = M[M_IAE, i]
        out[1, i] = M[M_ISE, i]
        out[2, i] = M[M_ITAE, i]
        out[3, i] = M[M_MAX, i]
        late = M[M_LATE_N, i]
        out[4, i] = math.sqrt(M[M_LATE_SQ, i] / late) if late > 0 else math.nan
        j = above[i] + 1
        out[5, i] = t[j] if j < N else math.nan
        n = M[M_GN, i]
        span = M[M_GT1, i] - M[M_GT0, i] if n > 1 else 0.0
        for r, g in ((6, G_KP), (8, G_KD)):
            out[r, i] = s1[(r - 6) // 2, i] / n if n > 0 else math.nan  # the mean, for now
            out[r + 1, i] = M[g + G_TV, i] / span if span > 0 else math.nan
    _deviations(t, kp, kd, transient, out, m)


@compiled(JIT)
def _deviations(t, kp, kd, transient, out, m):
    """Replace the means in rows ``kp_sd``, ``kd_sd`` of ``out`` by the population standard
    deviations after ``transient`` (numpy's second pass: the squared deviations)."""
    s2 = np.zeros((2, m))
    n = 0
    for k in range(t.shape[0]):
        if t[k] >= transient:
            n += 1
            for i in range(m):
                d = kp[k, i] - out[6, i]
                s2[0, i] += d * d
                d = kd[k, i] - out[8, i]
                s2[1, i] += d * d
    for i in range(m):
        out[6, i] = math.sqrt(s2[0, i] / n) if n > 0 else math.nan
        out[8, i] = math.sqrt(s2[1, i] / n) if n > 0 else math.nan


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
    dims = Dims((), (0,) * m, (0,))  # m a compile-time length: the loops unroll
    metrics_pass(t, c(e), c(kp), c(kd), float(transient), float(settle_tol), res, dims)
    return {
        name: {a: float(res[r, i]) for i, a in enumerate(axes)} for r, name in enumerate(OUT_NAMES)
    }
