"""CSOSM-AIK: continuous second-order sliding-mode IK, *as reconstructed here*.

The equations of Elawady, Bouteraa and Elmogy (Robotics 2020, 9(1), 4) are not
available to this project; only their gains for the three-link arm are
(``Kp = 450, Kd = 200, Ki = 400, K1 = 150``). afstik builds the standard
continuous (super-twisting) second-order sliding mode on a PD sliding
variable, per task axis:

    sigma = Kd e_dot + Kp e                                   sliding variable
    v     = (Kp e_dot + K1 |sigma|^(1/2) sign(sigma) + w) / Kd
    w'    = Ki sign(sigma),  w(0) = 0

and ``qdd = J^-1 (xdd_d + v - Jdot qd)`` as in eq. (11). With an exact model
``e'' = -v``, hence

    sigma' = -K1 |sigma|^(1/2) sign(sigma) - w,    w' = Ki sign(sigma),

the super-twisting algorithm: sigma and sigma' reach zero in finite time, and
a bounded, Lipschitz model error (in ``sigma'``) is rejected by ``w``. On the
surface ``sigma = 0`` the error decays as ``e_dot = -(Kp / Kd) e`` (time
constant 0.44 s for the published gains). The integrator ``w`` is advanced by
``Ki sign(sigma) dt`` after each step (explicit Euler, like the zero-order
hold). This is a reconstruction, labelled so everywhere; it is not the
original code.
"""

from __future__ import annotations

import numpy as np

from afstik.controllers.base import Controller
from afstik.controllers.cik import _per_axis
from afstik.spec.defaults import group

_CSOSM = group("csosm")

__all__ = ["CSOSMAIK"]


class CSOSMAIK(Controller):
    """Reconstructed CSOSM-AIK; gains per axis (scalars broadcast).

    Parameters
    ----------
    kp, kd : float
        Sliding-surface weights (1/s^2 and 1/s). Default 450 and 200.
    ki : float
        Super-twisting integral gain. Default 400.
    k1 : float
        Super-twisting root gain. Default 150.
    """

    method = "csosm-aik"

    def __init__(
        self,
        model,
        inverse="dls",
        kp=_CSOSM["kp"],
        kd=_CSOSM["kd"],
        ki=_CSOSM["ki"],
        k1=_CSOSM["k1"],
    ):
        m = model.n_axes
        self.kp_fixed = _per_axis("kp", kp, m)
        self.kd_fixed = _per_axis("kd", kd, m)
        self.ki = _per_axis("ki", ki, m)
        self.k1 = _per_axis("k1", k1, m)
        super().__init__(model, inverse)

    def reset(self):
        self.w = np.zeros(self.model.n_axes)

    def feedback(self, e, e_dot, dt):
        self.kp, self.kd = self.kp_fixed, self.kd_fixed
        sigma = self.kd_fixed * e_dot + self.kp_fixed * e
        sgn = np.sign(sigma)
        v = (
            self.kp_fixed * e_dot + self.k1 * np.sqrt(np.abs(sigma)) * sgn + self.w
        ) / self.kd_fixed
        self.w = self.w + self.ki * sgn * dt
        return v
