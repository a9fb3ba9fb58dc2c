"""Secondary tasks in the null space of a redundant robot's task Jacobian.

When the task has fewer axes than the robot has joints (the 7-joint Panda
on a 3- or 6-axis task), the joint acceleration of eq. (11) can take any
extra term in the null space of J without disturbing the task:

    qdd = J^# (xdd_d + v - Jdot qd) + N qdd_0,      N = I - J^# J

where ``J^#`` is the (damped) pseudo-inverse the main task uses, so with
damping ``lambda^2`` the projector is ``N = I - J^T (J J^T + lambda^2 I)^-1 J``
(exact at zero damping). ``qdd_0`` (rad/s^2) is the secondary task's
acceleration, a spring ``kp`` (1/s^2) towards the secondary goal plus a
damper ``kd`` (1/s) on the joint velocity. The damper also stops the
self-motion that a second-order scheme otherwise leaves undamped.

* [`JointCentring`][afstik.controllers.nullspace.JointCentring]: ``qdd_0 = kp (c - q) - kd qd``
  towards a centre posture ``c``, by default the middle of each joint's range.
* [`JointLimitAvoidance`][afstik.controllers.nullspace.JointLimitAvoidance]: no pull in the middle
  of the range; within a margin ``m = margin * (upper - lower)`` of a limit, a push away from it
  ``kp m (m / d - 1)`` (rad/s^2) that grows without bound as the distance
  ``d`` to the limit goes to 0, plus the damper.

Attach one to a controller: ``controller.secondary = JointCentring(...)``.
"""

from __future__ import annotations

import numpy as np

from afstik.errors import check_choice, check_positive, check_vector

__all__ = ["NullSpaceTask", "JointCentring", "JointLimitAvoidance", "SECONDARY", "make_secondary"]


class NullSpaceTask:
    """Base class: a joint acceleration ``qdd_0`` projected into the task's null space."""

    name = "nullspace"

    def __init__(self, kp: float, kd: float):
        self.kp = check_positive("nullspace kp", kp)
        self.kd = check_positive("nullspace kd", kd)

    def acceleration(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:  # pragma: no cover
        """The secondary task's joint acceleration ``qdd_0`` (rad/s^2)."""
        raise NotImplementedError

    def projected(self, J: np.ndarray, q, qd, damping: float = 0.0) -> np.ndarray:
        """``N qdd_0`` with ``N = I - J^T (J J^T + damping I)^-1 J``; zero if J is not wide."""
        m, n = J.shape
        if m >= n:
            return np.zeros(n)
        a = self.acceleration(q, qd)
        return a - J.T @ np.linalg.solve(J @ J.T + damping * np.eye(m), J @ a)

    def __repr__(self) -> str:
        extra = f", margin={self.margin}" if hasattr(self, "margin") else ""
        return f"{type(self).__name__}(kp={self.kp}, kd={self.kd}{extra})"


class JointCentring(NullSpaceTask):
    """Pull towards ``centre`` (rad or m), default mid-range of ``[lower, upper]``."""

    name = "centring"

    def __init__(self, lower, upper, centre=None, kp: float = 25.0, kd: float = 10.0):
        super().__init__(kp, kd)
        lo, hi = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
        if centre is None:  # mid-range; 0 on a joint without position limits (continuous)
            mid = np.where(np.isfinite(lo) & np.isfinite(hi), 0.5 * (lo + hi), 0.0)
            centre = np.nan_to_num(mid)
        self.centre = check_vector("centre", centre, lo.size)

    def acceleration(self, q, qd):
        return self.kp * (self.centre - q) - self.kd * qd


class JointLimitAvoidance(NullSpaceTask):
    """Push away from a limit once within ``margin`` (fraction of the range) of it."""

    name = "limits"

    def __init__(self, lower, upper, margin: float = 0.1, kp: float = 100.0, kd: float = 10.0):
        super().__init__(kp, kd)
        # -inf / inf bounds (continuous joints): m = inf and the push below stays 0
        self.lower, self.upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
        self.margin = check_positive("margin", margin)
        self.m = self.margin * (self.upper - self.lower)  # rad or m

    def acceleration(self, q, qd):
        m = self.m
        d_lo = np.maximum(q - self.lower, 1e-3 * m)
        d_hi = np.maximum(self.upper - q, 1e-3 * m)
        with np.errstate(invalid="ignore"):  # inf / inf on unlimited joints, not selected
            push = np.where(d_lo < m, m * (m / d_lo - 1.0), 0.0) - np.where(
                d_hi < m, m * (m / d_hi - 1.0), 0.0
            )
        return self.kp * push - self.kd * qd


SECONDARY = ("none", "centring", "limits")


def make_secondary(
    name: str, robot, kp: float | None = None, kd: float | None = None, margin: float | None = None
):
    """``None``, [`JointCentring`][afstik.controllers.nullspace.JointCentring] or
    [`JointLimitAvoidance`][afstik.controllers.nullspace.JointLimitAvoidance] for ``robot``'s
    limits.

    Defaults: centring ``kp = 25`` 1/s^2, ``kd = 10`` 1/s; limit avoidance
    ``kp = 100`` 1/s^2, ``kd = 10`` 1/s, ``margin = 0.1`` of each range.
    """
    check_choice("nullspace", name, SECONDARY)
    if name == "none":
        return None
    gains = {k: v for k, v in (("kp", kp), ("kd", kd)) if v is not None}
    if name == "centring":
        return JointCentring(robot.lower, robot.upper, **gains)
    if margin is not None:
        gains["margin"] = margin
    return JointLimitAvoidance(robot.lower, robot.upper, **gains)
