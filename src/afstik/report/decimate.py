"""Min/max-preserving downsampling of long time series, for display only.

A series of N samples is cut into ``max_points // 2`` buckets of consecutive
samples; from each bucket the sample with the smallest and the one with the
largest value are kept, in time order, and the first and last samples always
are. Every peak and every trough therefore survives, which plain striding
(keep every k-th sample) does not promise: micrometre spikes at a singular
crossing stay visible. The data files are never touched.
"""

from __future__ import annotations

import numpy as np

__all__ = ["minmax_indices", "decimate"]


def minmax_indices(y, max_points: int = 2000) -> np.ndarray:
    """Sorted sample indices that keep each bucket's minimum and maximum of ``y``.

    Parameters
    ----------
    y : array_like, shape (N,) or (N, m)
        Samples (any unit). With m columns, the extrema of every column are
        kept (the union of the indices), so several traces sharing one time
        axis can use one index set.
    max_points : int
        Upper bound on the number of indices per column (>= 4).

    Returns
    -------
    numpy.ndarray of int, sorted and unique; always contains 0 and N - 1.
    NaNs are ignored when locating extrema.

    >>> y = np.sin(np.linspace(0, 20, 10001)); y[5000] = 3.0
    >>> i = minmax_indices(y, 100)
    >>> bool(len(i) <= 100), bool(y[i].max() == y.max()), bool(y[i].min() == y.min())
    (True, True, True)
    """
    from afstik.errors import InputError

    y = np.asarray(y, dtype=float)
    if y.ndim == 1:
        y = y[:, None]
    if int(max_points) < 4:
        raise InputError("max_points", max_points, "an integer >= 4")
    n = y.shape[0]
    if n <= max_points:
        return np.arange(n)
    n_buckets = max(1, (int(max_points) - 2) // 2)
    edges = np.linspace(1, n - 1, n_buckets + 1).astype(int)  # interior samples 1..n-2
    keep = [np.array([0, n - 1])]
    for col in range(y.shape[1]):
        v = y[:, col]
        lo_v = np.where(np.isnan(v), np.inf, v)
        hi_v = np.where(np.isnan(v), -np.inf, v)
        for b in range(n_buckets):
            a, z = edges[b], max(edges[b + 1], edges[b] + 1)
            keep.append(np.array([a + int(np.argmin(lo_v[a:z])), a + int(np.argmax(hi_v[a:z]))]))
    return np.unique(np.concatenate(keep))


def decimate(t, y, max_points: int = 2000) -> tuple[np.ndarray, np.ndarray]:
    """``(t[i], y[i])`` for [`minmax_indices`][afstik.report.decimate.minmax_indices] ``i`` of
    ``y``.

    ``t`` in s, shape (N,); ``y`` shape (N,) or (N, m).

    >>> t = np.arange(100001) * 1e-3; y = np.cos(t)
    >>> td, yd = decimate(t, y, 500)
    >>> td.shape == yd.shape, float(td[0]), float(td[-1])
    (True, 0.0, 100.0)
    """
    i = minmax_indices(y, max_points)
    return np.asarray(t)[i], np.asarray(y)[i]
