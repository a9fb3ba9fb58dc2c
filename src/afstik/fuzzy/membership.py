"""Triangular fuzzy partitions (the paper's Figs. 3 and 4).

A partition is a sorted list of peaks ``p_0 < ... < p_{n-1}`` with one
triangle per peak; triangle k rises from ``p_{k-1}`` to 1 at ``p_k`` and
falls to 0 at ``p_{k+1}``. Neighbouring triangles cross at 1/2, so the
memberships of any point sum to 1 and at most two are non-zero. Inputs
outside ``[p_0, p_{n-1}]`` are clipped to it (NOTES.md).

Example: the paper's input partition for ``e`` and ``e_dot``

>>> import numpy as np
>>> P = TriangularPartition.uniform(-0.1, 0.1, ("NL", "NM", "NS", "Z", "PS", "PM", "PL"))
>>> np.round(P.membership(np.array(0.05)), 3)
array([0. , 0. , 0. , 0. , 0.5, 0.5, 0. ])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from afstik.errors import InputError

__all__ = ["TriangularPartition", "INPUT_LABELS", "MAGNITUDE_LABELS", "GAIN_LABELS"]

#: Labels of the signed inputs e, e_dot and d (Fig. 3).
INPUT_LABELS = ("NL", "NM", "NS", "Z", "PS", "PM", "PL")
#: Labels of the magnitude inputs |e|, |e_dot| of Table 2.
MAGNITUDE_LABELS = ("Z", "PS", "PM", "PL")
#: Labels of the gains Kp and Kd (Fig. 4).
GAIN_LABELS = ("VVL", "VL", "L", "M", "H", "VH", "VVH")


@dataclass(frozen=True)
class TriangularPartition:
    """Triangles peaked at ``peaks`` (strictly increasing), one per label."""

    peaks: tuple[float, ...]
    labels: tuple[str, ...]

    def __post_init__(self):
        p = np.asarray(self.peaks, dtype=float)
        if p.ndim != 1 or p.size < 2 or not np.all(np.isfinite(p)):
            raise InputError("peaks", self.peaks, "two or more finite numbers")
        if np.any(np.diff(p) <= 0):
            raise InputError("peaks", self.peaks, "strictly increasing numbers")
        if len(self.labels) != p.size:
            raise InputError("labels", self.labels, f"{p.size} labels, one per peak")

    @classmethod
    def uniform(cls, lo: float, hi: float, labels) -> TriangularPartition:
        """Evenly spaced peaks from ``lo`` to ``hi`` inclusive."""
        if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
            raise InputError("universe", (lo, hi), "finite bounds with lo < hi")
        labels = tuple(labels)
        return cls(tuple(np.linspace(lo, hi, len(labels)).tolist()), labels)

    @property
    def lo(self) -> float:
        return self.peaks[0]

    @property
    def hi(self) -> float:
        return self.peaks[-1]

    @property
    def size(self) -> int:
        return len(self.peaks)

    def locate(self, x):
        """Return ``(k, f)``: the cell index and the fraction within it.

        For clipped ``x``, ``p_k <= x <= p_{k+1}`` and ``f = (x - p_k) /
        (p_{k+1} - p_k)``; triangle k has membership ``1 - f`` and triangle
        ``k + 1`` has ``f``. Works on arrays of any shape.
        """
        p = np.asarray(self.peaks)
        x = np.clip(np.asarray(x, dtype=float), p[0], p[-1])
        k = np.clip(np.searchsorted(p, x, side="right") - 1, 0, p.size - 2)
        f = (x - p[k]) / (p[k + 1] - p[k])
        return k, f

    def membership(self, x) -> np.ndarray:
        """Memberships of ``x`` in every triangle, shape ``x.shape + (n,)``."""
        p = np.asarray(self.peaks)
        x = np.minimum(np.maximum(np.asarray(x, dtype=float), p[0]), p[-1])[..., None]
        w = np.diff(p)
        inv_left = np.concatenate(([0.0], 1.0 / w))  # slope of the rising side; 0 at the edge
        inv_right = np.concatenate((1.0 / w, [0.0]))  # slope of the falling side
        d = x - p
        return np.maximum(np.minimum(1.0 + d * inv_left, 1.0 - d * inv_right), 0.0)
