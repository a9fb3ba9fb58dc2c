"""What a limit is: linear rows on the joint acceleration that the step must honour.

Every limit of [`afstik.constraints`][afstik.constraints] turns the state ``(q, qd)`` (rad,
rad/s; m, m/s for prismatic joints) and the control period ``dt`` (s) into
rows on the acceleration ``qdd`` (rad/s^2) the step is about to command:

    lower <= G qdd <= upper

``G`` is ``(r, n)``; ``lower`` and ``upper`` are ``(r,)`` in the rows' units
(rad/s^2 for joint rows, N m for torque rows), ``-inf`` / ``inf`` where a
row has no bound on that side. The acceleration is held over the period
``[t_k, t_k + dt)``, so bounds on the next sample's velocity or position are
linear in ``qdd`` too. A limit knows nothing about the robot beyond the
numbers it was built with (the controller never knows which robot it
drives): the joint limits, an acceleration bound, a nominal dynamics model.

Example
-------
>>> import numpy as np
>>> from afstik.constraints import AccelerationLimit
>>> rows = AccelerationLimit([10.0, 5.0]).rows(np.zeros(2), np.zeros(2), 1e-3)
>>> rows.G.tolist(), rows.upper.tolist()
([[1.0, 0.0], [0.0, 1.0]], [10.0, 5.0])
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import NamedTuple

import numpy as np

from afstik.errors import InputError

__all__ = ["Limit", "Rows", "positive_bounds"]


class Rows(NamedTuple):
    """``lower <= G qdd <= upper``: ``G`` (r, n), ``lower`` and ``upper`` (r,)."""

    G: np.ndarray
    lower: np.ndarray
    upper: np.ndarray


class Limit(ABC):
    """A limit the constrained step honours; subclasses give
    [`rows`][afstik.constraints.limit.Limit.rows].

    Attributes
    ----------
    kind : str
        ``"acceleration"``, ``"velocity"``, ``"position"`` or ``"torque"``:
        the key its active rows are counted under in ``metrics.json``.
    n_joints : int
        Joints ``n`` of the robot it limits.
    """

    kind: str = "limit"
    n_joints: int
    #: True when ``G`` is the identity (one bound per joint): the step merges
    #: such limits into the solver's simple bounds.
    box: bool = False

    @abstractmethod
    def rows(self, q: np.ndarray, qd: np.ndarray, dt: float) -> Rows:
        """The rows ``lower <= G qdd <= upper`` at state ``(q, qd)`` for a period ``dt``.

        Parameters
        ----------
        q, qd : ndarray, shape (n,)
            Joint positions (rad or m) and velocities (rad/s or m/s) the
            command starts from.
        dt : float
            Control period (s) over which ``qdd`` (rad/s^2) is held.
        """

    def describe(self) -> dict:
        """What ``metrics.json`` says about this limit (its kind and bounds)."""
        return {"kind": self.kind}

    def reset(self) -> None:  # noqa: B027 - most limits record nothing
        """Before a run: forget what the limit recorded over the last one."""

    def breach(self) -> str:
        """After a run: why it did not keep this limit (the run is then ``degraded``), or ``""``.

        Most limits are kept by the step by construction, or their misses show
        as clamps; a [`DistanceLimit`][afstik.constraints.distance.DistanceLimit] names the
        pair that came too close.
        """
        return ""


def positive_bounds(field: str, value, n: int | None = None) -> np.ndarray:
    """One bound > 0 per joint (``inf`` for none) from a number or a sequence."""
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if n is not None and arr.size == 1:
        arr = np.full(n, float(arr[0]))
    if arr.ndim != 1 or (n is not None and arr.size != n) or arr.size == 0:
        raise InputError(field, np.asarray(value).tolist(), f"one number or {n} numbers > 0")
    if np.any(np.isnan(arr)) or np.any(arr <= 0):
        raise InputError(field, arr.tolist(), "numbers > 0 (inf for no limit)")
    return arr


def _listed(v: np.ndarray) -> list:
    """A bound vector for JSON: ``null`` where infinite."""
    return [float(x) if np.isfinite(x) else None for x in v]
