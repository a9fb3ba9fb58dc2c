"""Joint position and velocity limits: enforced by clamping, avoided, or ignored.

The limits come from the URDF (``lower``/``upper`` in rad or m,
``velocity`` in rad/s or m/s). Three ways to handle them, named in every
result as ``joint_limits.handling``:

* ``"enforce"``: after each integration step the simulator clamps the state:
  a joint past a position limit is put back on it and its velocity towards
  the limit is zeroed; a joint faster than its velocity limit is slowed to
  it. Every clamp is recorded (sample, joint, kind, value before, bound).
* ``"avoid"``: no clamping; a null-space joint-limit avoidance task
  ([`JointLimitAvoidance`][afstik.controllers.nullspace.JointLimitAvoidance]) keeps the joints away
  from their limits as far as the main task allows. Remaining violations are
  counted.
* ``"off"``: nothing is done; violations are only counted.

Examples
--------
>>> import numpy as np
>>> lim = JointLimits([-1.0], [1.0], [2.0], handling="enforce")
>>> q, qd = lim.clamp(np.array([1.2]), np.array([3.0]), k=5)
>>> q.tolist(), qd.tolist(), lim.events[0][:3]
([1.0], [0.0], (5, 0, 'upper'))
"""

from __future__ import annotations

import numpy as np

from afstik.errors import InputError, check_choice, check_vector

__all__ = ["JointLimits", "HANDLINGS", "CLAMP_KINDS"]

HANDLINGS = ("enforce", "avoid", "off")
#: Kinds of clamp events: below the lower or above the upper position limit,
#: or faster than the velocity limit.
CLAMP_KINDS = ("lower", "upper", "velocity")
_NONE = 1e300  # stands in for an infinite position bound while the bounds are checked


class JointLimits:
    """Position limits ``[lower, upper]`` and speed limits ``|qd| <= velocity``.

    Parameters
    ----------
    lower, upper : (n,) rad or m; ``-inf`` / ``inf`` for no position limit.
    velocity : (n,) rad/s or m/s; ``inf`` or <= 0 means no velocity limit.
    handling : {"enforce", "avoid", "off"}
    names : joint names, for reports.
    """

    def __init__(self, lower, upper, velocity=None, handling="enforce", names=None):
        # lower -inf and upper inf mean no position limit (a URDF continuous joint)
        self.lower = check_vector("lower", np.nan_to_num(lower, neginf=-_NONE)).clip(min=-_NONE)
        n = self.lower.size
        self.upper = check_vector("upper", np.nan_to_num(upper, posinf=_NONE), n).clip(max=_NONE)
        self.lower[self.lower <= -_NONE] = -np.inf
        self.upper[self.upper >= _NONE] = np.inf
        if np.any(self.upper < self.lower):
            raise InputError("upper", self.upper.tolist(), "upper limits >= lower limits")
        v = np.full(n, np.inf) if velocity is None else np.asarray(velocity, dtype=float)
        if v.shape != (n,):
            raise InputError("velocity", velocity, f"{n} velocity limits")
        self.velocity = np.where(v > 0, v, np.inf)
        self.handling = check_choice("joint limits", handling, HANDLINGS)
        self.names = tuple(names) if names is not None else tuple(f"q{i + 1}" for i in range(n))
        self.events: list[tuple[int, int, str, float, float]] = []

    @classmethod
    def from_robot(cls, robot, handling="enforce") -> JointLimits:
        """The limits of a [`URDFRobot`][afstik.kinematics.urdf.URDFRobot]."""
        return cls(robot.lower, robot.upper, robot.velocity_limit, handling, robot.joint_names)

    @property
    def enforce(self) -> bool:
        return self.handling == "enforce"

    def reset(self) -> None:
        """Forget the recorded clamp events (before a new run)."""
        self.events = []

    def clamp(self, q: np.ndarray, qd: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Clamp the state of sample ``k``; record and return the corrected ``(q, qd)``."""
        lo, hi, vm = self.lower, self.upper, self.velocity
        below, above, fast = q < lo, q > hi, np.abs(qd) > vm
        if not (below.any() or above.any() or fast.any()):
            return q, qd
        q, qd = q.copy(), qd.copy()
        for i in np.flatnonzero(below):
            self.events.append((k, int(i), "lower", float(q[i]), float(lo[i])))
            q[i] = lo[i]
            qd[i] = max(qd[i], 0.0)
        for i in np.flatnonzero(above):
            self.events.append((k, int(i), "upper", float(q[i]), float(hi[i])))
            q[i] = hi[i]
            qd[i] = min(qd[i], 0.0)
        for i in np.flatnonzero(np.abs(qd) > vm):
            self.events.append((k, int(i), "velocity", float(qd[i]), float(vm[i])))
            qd[i] = np.copysign(vm[i], qd[i])
        return q, qd

    def report(self, t: np.ndarray, q: np.ndarray, qd: np.ndarray, max_events: int = 100) -> dict:
        """The ``joint_limits`` entry of ``metrics.json`` for a run's samples."""
        over = np.maximum(self.lower - q, q - self.upper).clip(min=0.0)
        fast = (np.abs(qd) - self.velocity).clip(min=0.0)
        counts = {kind: 0 for kind in CLAMP_KINDS}
        per_joint = {name: 0 for name in self.names}
        for _, i, kind, _, _ in self.events:
            counts[kind] += 1
            per_joint[self.names[i]] += 1
        n = len(t)
        return {
            "handling": self.handling,
            "clamps": len(self.events),
            "clamps_by_kind": counts,
            "clamps_by_joint": per_joint,
            "first_clamps": [
                {
                    "t": float(t[k]) if k < n else None,
                    "joint": self.names[i],
                    "kind": kind,
                    "value": value,
                    "bound": bound,
                }
                for k, i, kind, value, bound in self.events[:max_events]
            ],
            "position_violation_samples": int(np.count_nonzero(over.max(axis=1) > 0)),
            "max_position_violation": float(over.max()) if over.size else 0.0,
            "velocity_violation_samples": int(np.count_nonzero(fast.max(axis=1) > 0)),
            "max_velocity_violation": float(fast.max()) if fast.size else 0.0,
            "min_margin": float(np.minimum(q - self.lower, self.upper - q).min()),
        }

    def events_array(self) -> np.ndarray:
        """Every clamp as rows ``(sample k, joint index, kind index, value, bound)``."""
        if not self.events:
            return np.empty((0, 5))
        return np.array(
            [(k, i, CLAMP_KINDS.index(kind), v, b) for k, i, kind, v, b in self.events],
            dtype=float,
        )

    def __repr__(self) -> str:
        return f"JointLimits({self.lower.size} joints, handling={self.handling!r})"
