"""Conventional closed-loop IK (CIK): fixed diagonal gains.

    v = Kd e_dot + Kp e

With an exact model the error obeys ``e'' + Kd e' + Kp e = 0`` (eq. 12). The
paper does not give its CIK gains; afstik defaults to ``Kp = Kd = 450`` per
axis, the TIK baseline of the CSOSM-AIK paper (Elawady et al., 2020).
"""

from __future__ import annotations

import numpy as np

from afstik.controllers.base import Controller
from afstik.errors import InputError, check_positive
from afstik.spec.defaults import DEFAULTS

__all__ = ["ConventionalCIK"]


def _per_axis(field: str, value, m: int) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.size == 1:
        arr = np.full(m, float(arr[0]))
    if arr.shape != (m,):
        raise InputError(field, value, f"one number or {m} numbers, one per task axis")
    for v in arr:
        check_positive(field, v)
    return arr


class ConventionalCIK(Controller):
    """CIK with fixed gains ``kp`` (1/s^2) and ``kd`` (1/s), scalar or per axis."""

    method = "cik"

    def __init__(self, model, inverse="dls", kp=DEFAULTS["cik.kp"], kd=DEFAULTS["cik.kd"]):
        self.kp_fixed = _per_axis("kp", kp, model.n_axes)
        self.kd_fixed = _per_axis("kd", kd, model.n_axes)
        super().__init__(model, inverse)

    def feedback(self, e, e_dot, dt):
        self.kp, self.kd = self.kp_fixed, self.kd_fixed
        return self.kd_fixed * e_dot + self.kp_fixed * e
