"""Actuator limits and measurement delay: what the plant does that the controller does not know.

Two pieces a simulation loop (or a plant) calls around each step; the
controller never sees either of them.

[`ActuatorLimits`][afstik.sim.actuators.ActuatorLimits] saturates the commanded joint acceleration
before it is integrated. Per joint ``j``, with the zero-order hold of step ``dt``:

1. acceleration limit: ``a_j = clip(qdd_j, -qdd_max_j, qdd_max_j)``;
2. velocity limit: ``a_j`` is further limited so that the velocity at the
   end of the step stays within the limit,
   ``a_j = clip(a_j, (-qd_max_j - qd_j) / dt, (qd_max_j - qd_j) / dt)``;
3. the state is integrated exactly with the applied ``a`` held over the step,
   ``q += dt qd + dt^2/2 a``, ``qd += dt a`` (the position update uses the
   same applied ``a``, so ``q`` and ``qd`` stay consistent); finally ``qd`` is
   clipped to ``+-qd_max`` to remove rounding (a change of a few ulps at most).

Because ``qd`` is linear in time within a step and both its ends lie within
``+-qd_max``, the velocity limit holds during the whole step, not only at the
samples. If ``|qd_k| <= qd_max`` the interval of step 2 contains 0, so both
limits hold together: ``|a| <= qdd_max`` and ``|qd| <= qd_max`` always. A run
is therefore refused when ``|qd0| > qd_max``. ``inf`` means no limit on that
joint. Each step on which step 1 changed ``a_j`` counts as one
``qdd_saturations[j]``; each on which step 2 changed it (after step 1), one
``qd_saturations[j]``.

[`MeasurementDelay`][afstik.sim.actuators.MeasurementDelay] of ``k`` samples: at sample ``t_i`` the
controller sees ``q, qd`` of sample ``t_(i-k)`` (and ``x_e`` measured from that ``q``,
plus the noise of sample ``i``), with the current desired path. For the first
``k`` samples (``i < k``) it sees the initial state ``(q0, qd0)``, as if the
robot had rested in it before ``t = 0``. ``k = 0`` is no delay.

Examples
--------
>>> import numpy as np
>>> lim = ActuatorLimits.from_values(qd_max=1.0, qdd_max=10.0, n_joints=2)
>>> q, qd = lim.step(np.zeros(2), np.array([0.0, 0.995]), np.array([50.0, 20.0]), 1e-3)
>>> qd.tolist(), lim.qdd_saturations.tolist(), lim.qd_saturations.tolist()
([0.01, 1.0], [1, 1], [0, 1])
>>> delay = MeasurementDelay(2)
>>> delay.reset(np.zeros(1), np.zeros(1))
>>> [float(delay.measure(np.array([v]), np.zeros(1))[0][0]) for v in (1.0, 2.0, 3.0)]
[0.0, 0.0, 1.0]
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from afstik.errors import InputError

__all__ = ["ActuatorLimits", "MeasurementDelay", "check_delay_steps", "joint_limit_vector"]

#: Largest accepted measurement delay (samples).
MAX_DELAY_STEPS = 1_000_000


def joint_limit_vector(field: str, value, n_joints: int, unit: str = "") -> np.ndarray:
    """``value`` (a number or one per joint) as an ``(n_joints,)`` array of limits > 0.

    ``None`` gives no limit (``inf``); ``inf`` entries mean no limit on that joint.
    """
    if value is None:
        return np.full(n_joints, np.inf)
    unit = f" ({unit})" if unit else ""
    allowed = f"a number > 0{unit} or {n_joints} of them, one per joint"
    if isinstance(value, bool | str):
        raise InputError(field, value, allowed)
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(field, value, allowed) from None
    if arr.ndim == 0:
        arr = np.full(n_joints, float(arr))
    elif arr.shape == (1,):
        arr = np.full(n_joints, float(arr[0]))
    if arr.shape != (n_joints,) or np.any(np.isnan(arr)) or np.any(arr <= 0):
        raise InputError(field, value, allowed)
    return arr


def check_delay_steps(field: str, value) -> int:
    """``value`` as a delay in samples: an integer from 0 to `MAX_DELAY_STEPS`."""
    allowed = f"an integer from 0 to {MAX_DELAY_STEPS} (samples)"
    if isinstance(value, bool):
        raise InputError(field, value, allowed)
    if isinstance(value, float | np.floating) and float(value).is_integer():
        value = int(value)
    if not isinstance(value, int | np.integer) or not 0 <= value <= MAX_DELAY_STEPS:
        raise InputError(field, value, allowed)
    return int(value)


class ActuatorLimits:
    """Per-joint ``|qd| <= qd_max`` (rad/s) and ``|qdd| <= qdd_max`` (rad/s^2).

    Applied to the commanded acceleration within each zero-order-hold step, as
    the module docstring states; [`step`][afstik.sim.actuators.ActuatorLimits.step] saturates and
    integrates.

    Parameters
    ----------
    qd_max, qdd_max : (n,) array_like
        Limits > 0 per joint, in rad/s and rad/s^2 (m/s, m/s^2 for prismatic
        joints); ``inf`` means none.
    names : joint names, for reports (default ``q1 .. qn``).
    """

    def __init__(
        self, qd_max: ArrayLike, qdd_max: ArrayLike, names: Sequence[str] | None = None
    ) -> None:
        qd_max = np.asarray(qd_max, dtype=float)
        n = qd_max.size
        self.qd_max = joint_limit_vector("qd_max", qd_max, n, "rad/s")
        self.qdd_max = joint_limit_vector("qdd_max", qdd_max, n, "rad/s^2")
        self.names = tuple(names) if names is not None else tuple(f"q{i + 1}" for i in range(n))
        self.qd_saturations = np.zeros(n, dtype=np.int64)
        self.qdd_saturations = np.zeros(n, dtype=np.int64)

    @classmethod
    def from_values(
        cls,
        qd_max: ArrayLike | None = None,
        qdd_max: ArrayLike | None = None,
        *,
        n_joints: int,
        names: Sequence[str] | None = None,
    ) -> ActuatorLimits:
        """Limits from a number or one value per joint each (None: no limit)."""
        return cls(
            joint_limit_vector("qd_max", qd_max, n_joints, "rad/s"),
            joint_limit_vector("qdd_max", qdd_max, n_joints, "rad/s^2"),
            names,
        )

    @property
    def n_joints(self) -> int:
        return self.qd_max.size

    @property
    def active(self) -> bool:
        """True when some joint has a finite limit."""
        return bool(np.isfinite(self.qd_max).any() or np.isfinite(self.qdd_max).any())

    def reset(self) -> None:
        """Zero the saturation counts before a new run."""
        self.qd_saturations[:] = 0
        self.qdd_saturations[:] = 0

    def check_start(self, qd0: np.ndarray) -> None:
        """Refuse an initial velocity beyond the limit (the limits could not both hold)."""
        if np.any(np.abs(qd0) > self.qd_max):
            raise InputError("qd0", np.asarray(qd0).tolist(), "|qd0| <= qd_max on every joint")

    def saturate(self, qd: np.ndarray, qdd: np.ndarray, dt: float) -> np.ndarray:
        """The applied acceleration (rad/s^2) for commanded ``qdd`` at velocity ``qd``; counts."""
        a = np.minimum(np.maximum(qdd, -self.qdd_max), self.qdd_max)
        self.qdd_saturations += a != qdd
        lo = (-self.qd_max - qd) / dt
        hi = (self.qd_max - qd) / dt
        b = np.minimum(np.maximum(a, lo), hi)
        self.qd_saturations += b != a
        return b

    def step(
        self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, dt: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Saturate ``qdd`` and integrate one zero-order-hold step; returns ``(q, qd)``.

        ``q += dt qd + dt^2/2 a``, ``qd = clip(qd + dt a, -qd_max, qd_max)``
        with ``a`` from [`saturate`][afstik.sim.actuators.ActuatorLimits.saturate] (rad, rad/s, s).
        """
        a = self.saturate(qd, qdd, dt)
        q_next = q + dt * qd + 0.5 * dt * dt * a
        qd_next = np.minimum(np.maximum(qd + dt * a, -self.qd_max), self.qd_max)
        return q_next, qd_next

    def report(self) -> dict:
        """The limits (``null`` = none) and the saturation counts per joint."""
        return {
            "qd_max": [float(v) if np.isfinite(v) else None for v in self.qd_max],
            "qdd_max": [float(v) if np.isfinite(v) else None for v in self.qdd_max],
            "qd_saturations": dict(zip(self.names, self.qd_saturations.tolist(), strict=True)),
            "qdd_saturations": dict(zip(self.names, self.qdd_saturations.tolist(), strict=True)),
        }

    def __repr__(self) -> str:
        return f"ActuatorLimits(qd_max={self.qd_max.tolist()}, qdd_max={self.qdd_max.tolist()})"


class MeasurementDelay:
    """The controller sees the joint state ``steps`` samples late (see the module docstring).

    Parameters
    ----------
    steps : int
        Delay in samples, >= 0 (the delay in seconds is ``steps * dt``).
    """

    def __init__(self, steps: int = 0):
        self.steps = check_delay_steps("delay_steps", steps)
        self._buf: deque = deque()

    def reset(self, q0: np.ndarray, qd0: np.ndarray) -> None:
        """Start a run: until ``steps`` samples have passed, the initial state is seen."""
        first = (np.array(q0, dtype=float), np.array(qd0, dtype=float))
        self._buf = deque([first] * self.steps)

    def measure(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Record this sample's true ``(q, qd)``; return the one ``steps`` samples ago."""
        if self.steps == 0:
            return q, qd
        self._buf.append((np.array(q, dtype=float), np.array(qd, dtype=float)))
        return self._buf.popleft()

    def __repr__(self) -> str:
        return f"MeasurementDelay({self.steps})"
