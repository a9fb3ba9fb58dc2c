"""Joint position bounds with a braking-distance (viability) term.

Bounding only the next sample's position lets a joint arrive at its limit
at full speed, where no admissible deceleration can stop it. The step
therefore also asks that, after this period, the joint could still brake to
rest inside its range at the deceleration ``a`` (rad/s^2) it is allowed
(the acceleration limit): a viability constraint in the sense of Del Prete,
"Joint position and velocity bounds in discrete-time acceleration/torque
control of robot manipulators" (IEEE RA-L, 2018).

With ``x = qdd`` held over ``dt`` (s) from ``(q, qd)``, the next sample is

    qd_1 = qd + dt x,        q_1 = q + dt qd + c dt^2 x

(``c = 1/2`` for the exact zero-order hold of the kinematic plant, ``c = 1``
for MuJoCo's semi-implicit Euler, which moves ``q`` by ``dt qd_1``). Braking
at ``a`` from ``qd_1 > 0`` then travels ``d(qd_1) = qd_1^2 / (2 a) + beta dt qd_1``
(``beta = 0`` for the exact hold; ``-1/2`` for semi-implicit Euler, whose
steps ``q += dt qd_(k+1)`` after ``q_1`` sum to ``qd_1^2 / (2 a) - qd_1 dt / 2``).
Per joint, towards the upper limit ``u`` (``m`` a margin, rad):

1. position: ``q_1 <= u - m``, i.e. ``x <= (u - m - q - dt qd) / (c dt^2)``;
2. viability: ``q_1 + d(qd_1) <= u - m``. With ``q_1 = q + (1 - c) dt qd + c dt qd_1``
   this is a quadratic in ``qd_1`` whose root gives

       qd_1 <= -a k dt + sqrt(a^2 k^2 dt^2 + 2 a D),    k = c + beta,
       D = u - m - q - (1 - c) dt qd - a dt^2 / 8,

   i.e. ``x <= (qd_1,max - qd) / dt`` (``D < 0`` is taken as 0: move back).
   The ``a dt^2 / 8`` covers the last, partial braking sample, which the
   continuous distance underestimates by ``a dt^2 f (1 - f) / 2`` at most
   (``f`` its fraction of a full one).

3. a state that is no longer viable (a start too fast, a disturbance the
   model does not know) asks for full braking, ``x <= -a`` (times
   ``1 - 1e-6``, so that it stays compatible with an acceleration bound ``a``),
   never for more: the rows stay feasible and the joint stops as soon as it can.

The bound towards the lower limit mirrors it (``q -> -q``). Braking at ``a``
keeps a viable state viable, so as long as ``a`` does not exceed what the
other limits allow, the rows never become infeasible from a viable start.

Example: 2 rad/s towards a limit 0.3 rad away, braking at 10 rad/s^2, stops
inside it

>>> import numpy as np
>>> lim = PositionLimit([-1.0], [0.3], braking=10.0)
>>> q, qd, dt = np.zeros(1), np.array([2.0]), 1e-3
>>> for _ in range(1000):
...     qdd = min(50.0, lim.rows(q, qd, dt).upper[0])     # push on, within the rows
...     q, qd = q + dt * qd + 0.5 * dt**2 * qdd, qd + dt * qdd
>>> bool(q[0] <= 0.3 + 1e-12), bool(abs(qd[0]) < 1e-4)
(True, True)
"""

from __future__ import annotations

import numpy as np

from afstik.constraints.limit import Limit, Rows, _listed, positive_bounds
from afstik.errors import InputError, check_choice, check_vector

__all__ = ["PositionLimit", "INTEGRATORS"]

#: A state that is no longer viable asks for this fraction of the braking deceleration.
_FULL = 1.0 - 1e-6

#: How the plant integrates a held acceleration: ``(c, beta)`` of the module docstring.
INTEGRATORS = {"zoh": (0.5, 0.0), "euler": (1.0, -0.5)}


class PositionLimit(Limit):
    """``lower <= q <= upper`` at the next sample and after braking (viability).

    Parameters
    ----------
    lower, upper : array_like (n,)
        Joint limits (rad or m); ``-inf`` / ``inf`` for none.
    braking : float or array_like (n,)
        Deceleration (rad/s^2) the viability term assumes, > 0; at most the
        acceleration limit.
    margin : float
        Distance (rad or m, >= 0) kept from each limit.
    integrator : {"zoh", "euler"}
        The plant's position update (see the module docstring).
    """

    kind = "position"
    box = True

    def __init__(self, lower, upper, braking=10.0, margin: float = 0.0, integrator="zoh"):
        self.lower = check_vector("lower", lower)
        n = self.lower.size
        self.upper = check_vector("upper", upper, n)
        if np.any(self.upper < self.lower):
            raise InputError("upper", self.upper.tolist(), "upper limits >= lower limits")
        self.braking = positive_bounds("braking", braking, n)
        if not np.all(np.isfinite(self.braking)):
            raise InputError("braking", self.braking.tolist(), "finite decelerations > 0 rad/s^2")
        self.margin = float(margin)
        if not np.isfinite(self.margin) or self.margin < 0:
            raise InputError("margin", margin, "a distance >= 0 (rad or m)")
        self.integrator = check_choice("integrator", integrator, tuple(INTEGRATORS))
        self.n_joints = n
        # limits less the margin, finite stand-ins (1e9 rad) where a joint has none
        self._hi = np.where(np.isfinite(self.upper), self.upper - self.margin, 1e9)
        self._lo = np.where(np.isfinite(self.lower), self.lower + self.margin, -1e9)
        self._free_hi, self._free_lo = ~np.isfinite(self.upper), ~np.isfinite(self.lower)
        self._eye = np.eye(n)

    def _towards(self, q, qd, limit, dt, free):
        """Upper bound on ``qdd`` towards ``limit`` (> q); ``inf`` where there is no limit."""
        c, beta = INTEGRATORS[self.integrator]
        a, k = self.braking, c + beta
        room = limit - q  # the margin is in limit already; a huge finite number where none
        step = (room - dt * qd) / (c * dt * dt)
        D = np.maximum(room - (1.0 - c) * dt * qd - a * dt * dt / 8.0, 0.0)
        v1 = np.sqrt((a * k * dt) ** 2 + 2.0 * a * D) - a * k * dt
        bound = np.maximum(np.minimum(step, (v1 - qd) / dt), -_FULL * a)
        return np.where(free, np.inf, bound) if free.any() else bound

    def rows(self, q, qd, dt):
        upper = self._towards(q, qd, self._hi, dt, self._free_hi)
        lower = -self._towards(-q, -qd, -self._lo, dt, self._free_lo)
        return Rows(self._eye, lower, upper)

    def describe(self):
        return {
            "kind": self.kind,
            "lower": _listed(self.lower),
            "upper": _listed(self.upper),
            "braking": self.braking.tolist(),
            "margin": self.margin,
            "integrator": self.integrator,
        }

    def __repr__(self):
        return f"PositionLimit({self.n_joints} joints, braking={self.braking.tolist()})"
