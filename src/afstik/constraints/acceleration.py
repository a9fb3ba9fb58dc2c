"""Joint acceleration bounds: ``-qdd_max <= qdd <= qdd_max``.

The actuator's acceleration limit (rad/s^2, m/s^2 for prismatic joints), the
``--qdd-max`` of the plant, honoured by the step instead of clipped after it.
One row per joint with ``G = I``; ``inf`` leaves a joint free.

Example
-------
>>> import numpy as np
>>> rows = AccelerationLimit(3.0, n_joints=2).rows(np.zeros(2), np.ones(2), 1e-3)
>>> rows.lower.tolist(), rows.upper.tolist()
([-3.0, -3.0], [3.0, 3.0])
"""

from __future__ import annotations

import numpy as np

from afstik.constraints.limit import Limit, Rows, _listed, positive_bounds

__all__ = ["AccelerationLimit"]


class AccelerationLimit(Limit):
    """``|qdd_j| <= qdd_max_j`` (rad/s^2).

    Parameters
    ----------
    qdd_max : float or array_like (n,)
        Bound per joint (rad/s^2), > 0; ``inf`` for none.
    n_joints : int, optional
        Needed when ``qdd_max`` is one number.
    """

    kind = "acceleration"
    box = True

    def __init__(self, qdd_max, n_joints: int | None = None):
        self.qdd_max = positive_bounds("qdd_max", qdd_max, n_joints)
        self.n_joints = self.qdd_max.size

    def rows(self, q, qd, dt):
        return Rows(np.eye(self.n_joints), -self.qdd_max, self.qdd_max.copy())

    def describe(self):
        return {"kind": self.kind, "qdd_max": _listed(self.qdd_max)}

    def __repr__(self):
        return f"AccelerationLimit({self.qdd_max.tolist()})"
