"""Joint velocity bounds over the next sample: ``|qd + dt qdd| <= qd_max``.

With ``qdd`` (rad/s^2) held over the period ``dt`` (s) the velocity moves
linearly from ``qd`` to ``qd + dt qdd``, so bounding its end bounds it over
the whole period (from a start inside the bound):

    (-qd_max - qd) / dt  <=  qdd  <=  (qd_max - qd) / dt        (rad/s^2)

with ``qd_max`` in rad/s (m/s for prismatic joints), from the URDF's
``velocity`` or the plant's ``--qd-max``.

Example
-------
>>> import numpy as np
>>> rows = VelocityLimit([1.0]).rows(np.zeros(1), np.array([0.999]), 1e-3)
>>> [round(float(v), 6) for v in (rows.lower[0], rows.upper[0])]
[-1999.0, 1.0]
"""

from __future__ import annotations

import numpy as np

from afstik.constraints.limit import Limit, Rows, _listed, positive_bounds

__all__ = ["VelocityLimit"]


class VelocityLimit(Limit):
    """``|qd_j(t_k + dt)| <= qd_max_j`` (rad/s).

    Parameters
    ----------
    qd_max : float or array_like (n,)
        Bound per joint (rad/s), > 0; ``inf`` for none.
    n_joints : int, optional
        Needed when ``qd_max`` is one number.
    """

    kind = "velocity"
    box = True

    def __init__(self, qd_max, n_joints: int | None = None):
        self.qd_max = positive_bounds("qd_max", qd_max, n_joints)
        self.n_joints = self.qd_max.size

    def rows(self, q, qd, dt):
        return Rows(np.eye(self.n_joints), (-self.qd_max - qd) / dt, (self.qd_max - qd) / dt)

    def describe(self):
        return {"kind": self.kind, "qd_max": _listed(self.qd_max)}

    def __repr__(self):
        return f"VelocityLimit({self.qd_max.tolist()})"
