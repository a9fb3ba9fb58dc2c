"""What every controller shares: the closed-loop IK step of eq. (11).

Given the joint state ``(q, qd)`` and the reference ``(x_d, xd_d, xdd_d)``,
one step computes

    e     = x_d - x_e                     (eq. 7)
    e_dot = xd_d - J(q) qd                (eq. 8)
    qdd   = J^-1 (xdd_d + v(e, e_dot) - Jdot(q, qd) qd)   (eq. 11)

where ``v`` is the controller's task-space feedback, e.g. ``Kd e_dot + Kp e``.
The controller only sees its (nominal) [`Kinematics`][afstik.kinematics.base.Kinematics]
model and, optionally, a measured ``x_e``; it never knows which robot it
drives, and it can be used one [`Controller.step`][afstik.controllers.base.Controller.step] at a
time in any loop.

Example: a real-time style loop, integrating with a zero-order hold

>>> import numpy as np
>>> from afstik.kinematics import planar2
>>> from afstik.controllers import make_controller
>>> arm = planar2()
>>> ctrl = make_controller("rrbsi-afstik", arm)
>>> q, qd, dt = np.array([0.3, 1.2]), np.zeros(2), 1e-3
>>> x_d = arm.fk(q) + [0.01, 0.0]          # hold a point 1 cm away
>>> for _ in range(8000):
...     qdd = ctrl.step(q, qd, x_d, np.zeros(2), np.zeros(2), dt)
...     q, qd = q + dt * qd + 0.5 * dt**2 * qdd, qd + dt * qdd
>>> bool(np.abs(x_d - arm.fk(q)).max() < 1e-4)
True
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from afstik.controllers.inverse import Inverse, make_inverse
from afstik.kinematics.base import Kinematics

__all__ = ["Controller"]


class Controller(ABC):
    """Closed-loop second-order IK controller (eq. 11) with pluggable feedback.

    Parameters
    ----------
    model : Kinematics
        The kinematic model the controller believes in (may differ from the
        real robot).
    inverse : Inverse or {"dls", "exact", "qp"}
        How ``J qdd = b`` is solved; default damped least squares.

    Notes
    -----
    After each [`step`][afstik.controllers.base.Controller.step], ``x``, ``e``, ``e_dot``, ``kp``
    and ``kd`` hold that step's task coordinates, per-axis error (task units), error rate
    (per s) and gains (1/s^2 and 1/s). Set ``secondary`` to a
    [`NullSpaceTask`][afstik.controllers.nullspace.NullSpaceTask] to add a null-space motion
    ``N qdd_0`` for redundant robots.
    """

    #: Method identifier, e.g. ``"cik"``.
    method: str = "controller"
    #: Optional null-space task ([`afstik.controllers.nullspace`][afstik.controllers.nullspace]),
    #: used when J is wide.
    secondary = None

    def __init__(self, model: Kinematics, inverse: Inverse | str = "dls"):
        self.model = model
        self.inverse = make_inverse(inverse) if isinstance(inverse, str) else inverse
        m = model.n_axes
        self.x = np.zeros(m)
        self.e = np.zeros(m)
        self.e_dot = np.zeros(m)
        self.kp = np.zeros(m)
        self.kd = np.zeros(m)
        self.reset()

    def reset(self) -> None:  # noqa: B027 - optional hook, most controllers are stateless
        """Clear internal state (integrators) before a new run."""

    @abstractmethod
    def feedback(self, e: np.ndarray, e_dot: np.ndarray, dt: float) -> np.ndarray:
        """Task-space feedback ``v`` (per s^2); sets ``self.kp`` and ``self.kd``."""

    def step(
        self,
        q: np.ndarray,
        qd: np.ndarray,
        x_d: np.ndarray,
        xd_d: np.ndarray,
        xdd_d: np.ndarray,
        dt: float,
        x: np.ndarray | None = None,
    ) -> np.ndarray:
        """One control step: the joint acceleration ``qdd`` (rad/s^2).

        Parameters
        ----------
        q, qd : ndarray, shape (n,)
            Joint positions (rad) and velocities (rad/s).
        x_d, xd_d, xdd_d : ndarray, shape (m,)
            Desired task position, velocity and acceleration.
        dt : float
            Control period (s), used by controllers with integrators.
        x : ndarray, shape (m,), optional
            Measured end-effector coordinates. Defaults to the model's
            forward kinematics ``k(q)``.
        """
        x_model, J, Jdot = self.model.evaluate(q, qd)
        self.x = x_model if x is None else x
        # e, e_dot and the task acceleration that gives e'' = -v (eqs. 7, 8, 11);
        # the model decides, e.g. the exact SO(3) error of a URDF pose task.
        terms = self.model.error_terms(x_d, xd_d, xdd_d, self.x, J, qd)
        self.e = e = terms.e
        self.e_dot = e_dot = terms.e_dot
        v = self.feedback(e, e_dot, dt)
        # J^# b plus the null-space task; a constrained inverse also honours its limits
        return self.inverse.step(J, terms.acceleration(v) - Jdot @ qd, q, qd, dt, self.secondary)

    def describe(self) -> str:
        """One line: the method and its inverse."""
        return f"{self.method} with {self.inverse!r}"
