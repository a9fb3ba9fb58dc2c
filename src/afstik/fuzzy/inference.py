"""Fuzzy inference with centre-average defuzzification.

For rules ``r`` with firing strengths ``w_r`` and consequent centres ``c_r``
the crisp output is

    y = sum_r w_r c_r / sum_r w_r                       (centre average)

and the strength of a two-input rule ``IF a is A_i AND b is B_j`` is
``w = mu_Ai(a) * mu_Bj(b)`` (product t-norm, the default) or
``min(mu_Ai(a), mu_Bj(b))``. Everything is vectorised: inputs may have any
shape (task axes, a batch of runs, ...) and the output has the same shape.

Hand-written rather than taken from a fuzzy library so that one evaluation is
a handful of array operations; ``tests/fuzzy/test_inference.py`` checks it
against simpful and scikit-fuzzy on the same rule bases.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from afstik.errors import check_choice
from afstik.fuzzy.membership import TriangularPartition
from afstik.spec.defaults import TNORMS

__all__ = ["FuzzySystem", "TNORMS"]

#: Points per block when [`FuzzySystem.outputs`][afstik.fuzzy.inference.FuzzySystem.outputs]
#: evaluates a large input.
BLOCK = 8192


@dataclass(frozen=True)
class FuzzySystem:
    """A one- or two-input rule base with crisp (singleton) consequents.

    Parameters
    ----------
    partitions : tuple of TriangularPartition
        One partition per input, in the order of the axes of ``consequents``.
    consequents : ndarray of int
        Consequent label index per rule, shape ``(n_0,)`` or ``(n_0, n_1)``.
    centres : ndarray of float
        Centre of each consequent label.
    tnorm : {"product", "min"}
        Conjunction of the two antecedents.
    """

    partitions: tuple[TriangularPartition, ...]
    consequents: np.ndarray
    centres: np.ndarray
    tnorm: str = "product"

    def __post_init__(self):
        check_choice("tnorm", self.tnorm, TNORMS)
        shape = tuple(p.size for p in self.partitions)
        if np.shape(self.consequents) != shape:
            raise ValueError(f"consequents shape {np.shape(self.consequents)} != {shape}")

    @property
    def n_rules(self) -> int:
        return int(np.size(self.consequents))

    def rule_centres(self) -> np.ndarray:
        """Centre of each rule's consequent, same shape as ``consequents``."""
        return np.asarray(self.centres, dtype=float)[np.asarray(self.consequents)]

    def strengths(self, *inputs) -> np.ndarray:
        """Rule strengths ``w``, shape ``inputs.shape + consequents.shape``."""
        if len(inputs) != len(self.partitions):
            raise TypeError(f"expected {len(self.partitions)} inputs, got {len(inputs)}")
        if len(inputs) == 1:
            return self.partitions[0].membership(inputs[0])
        a, b = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in inputs))
        mu_a = self.partitions[0].membership(a)[..., :, None]
        mu_b = self.partitions[1].membership(b)[..., None, :]
        return mu_a * mu_b if self.tnorm == "product" else np.minimum(mu_a, mu_b)

    def outputs(self, inputs, centre_sets) -> tuple[np.ndarray, ...]:
        """Centre averages for several sets of label centres, sharing one set of strengths.

        Large inputs are evaluated `BLOCK` points at a time: the strengths
        of a block (points x rules) stay in cache, where those of a whole
        801 x 801 grid (250 MB for 49 rules) made the evaluation memory-bound
        and ~2x slower. Every point's arithmetic is the same either way, so the
        results are bit-identical.
        """
        if np.broadcast(*inputs).size <= BLOCK:  # every per-step call: as it always was
            return self._outputs(inputs, centre_sets)
        arrays = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in inputs))
        shape = arrays[0].shape
        flat = [a.ravel() for a in arrays]
        out = [np.empty(flat[0].size) for _ in centre_sets]
        for start in range(0, flat[0].size, BLOCK):
            part = self._outputs([a[start : start + BLOCK] for a in flat], centre_sets)
            for o, p in zip(out, part, strict=True):
                o[start : start + BLOCK] = p
        return tuple(o.reshape(shape) for o in out)

    def _outputs(self, inputs, centre_sets) -> tuple[np.ndarray, ...]:
        w = self.strengths(*inputs)
        idx = np.asarray(self.consequents)
        axes = tuple(range(-idx.ndim, 0))
        den = np.sum(w, axis=axes)
        return tuple(
            np.sum(w * np.asarray(c, dtype=float)[idx], axis=axes) / den for c in centre_sets
        )

    def __call__(self, *inputs) -> np.ndarray:
        """Crisp output for inputs of a common (broadcast) shape."""
        return self.outputs(inputs, (self.centres,))[0]
