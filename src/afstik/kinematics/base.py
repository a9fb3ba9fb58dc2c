"""The kinematics interface every robot backend implements.

A controller only ever talks to a [`Kinematics`][afstik.kinematics.base.Kinematics]: forward
kinematics ``x = k(q)`` (eq. 2 of the paper), the analytic Jacobian ``J(q) = dk/dq``
(eq. 4) and its time derivative ``Jdot(q, qd)`` (eq. 5), plus the task error.
Planar arms ([`afstik.kinematics.planar`][afstik.kinematics.planar]) and URDF robots implement it
alike, so no controller knows which robot it drives.

Units: joint positions in rad (revolute) or m (prismatic), task positions in
m, task angles in rad, velocities per second, accelerations per second squared.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

__all__ = ["Kinematics", "ErrorTerms", "numerical_jacobian", "numerical_jacobian_dot"]


@dataclass(frozen=True)
class ErrorTerms:
    """One step's task error, its rate, and how feedback becomes a task acceleration.

    The closed-loop step (eq. 11) asks for the task acceleration
    ``a = J qdd + Jdot qd`` that makes ``e'' = -v``. For coordinates whose
    error is a plain difference (every planar axis, positions) that is
    ``a = xdd_d + v``. Orientation errors in log coordinates need
    ``a = G v + c`` on their rows ([`afstik.kinematics.so3`][afstik.kinematics.so3]); ``gain``
    holds that ``G`` (identity elsewhere), ``offset`` the ``c`` (``xdd_d``
    elsewhere). Units: those of the task axes, per s and per s^2.
    """

    #: Task error ``e`` (eq. 7), shape ``(m,)``.
    e: np.ndarray
    #: Its rate ``e_dot`` (eq. 8, or the exact SO(3) rate), shape ``(m,)``.
    e_dot: np.ndarray
    #: ``c``: the task acceleration for ``v = 0``, shape ``(m,)``.
    offset: np.ndarray
    #: ``G``, shape ``(m, m)``; None means the identity.
    gain: np.ndarray | None = None

    def acceleration(self, v: np.ndarray) -> np.ndarray:
        """Task acceleration ``a = G v + c`` for the feedback ``v`` (gives ``e'' = -v``)."""
        return self.offset + v if self.gain is None else self.offset + self.gain @ v


class Kinematics(ABC):
    """Abstract serial-arm kinematics with a task space of ``len(axes)`` axes.

    Subclasses set ``name``, ``n_joints`` and ``axes`` and implement
    [`fk`][afstik.kinematics.base.Kinematics.fk],
    [`jacobian`][afstik.kinematics.base.Kinematics.jacobian] and
    [`jacobian_dot`][afstik.kinematics.base.Kinematics.jacobian_dot].
    """

    #: Short identifier, e.g. ``"planar2"``.
    name: str = "robot"
    #: Number of joints ``n`` (length of ``q``).
    n_joints: int
    #: Names of the task axes, e.g. ``("x", "y")`` or ``("x", "y", "phi")``.
    axes: tuple[str, ...]

    @property
    def n_axes(self) -> int:
        """Number of task axes ``m`` (length of ``x`` and ``e``)."""
        return len(self.axes)

    @abstractmethod
    def fk(self, q: np.ndarray) -> np.ndarray:
        """Task coordinates ``x_e = k(q)``, shape ``(m,)``."""

    @abstractmethod
    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Analytic Jacobian ``J_A(q) = dk/dq``, shape ``(m, n)``."""

    @abstractmethod
    def jacobian_dot(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Time derivative ``dJ_A/dt`` along the motion ``qd``, shape ``(m, n)``."""

    def evaluate(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return ``(x, J, Jdot)`` together; backends may share work here."""
        return self.fk(q), self.jacobian(q), self.jacobian_dot(q, qd)

    def task_error(self, x_d: np.ndarray, x: np.ndarray) -> np.ndarray:
        """Task error ``e = x_d - x`` (eq. 7). Pose backends override this."""
        return np.asarray(x_d, dtype=float) - np.asarray(x, dtype=float)

    def error_terms(
        self,
        x_d: np.ndarray,
        xd_d: np.ndarray,
        xdd_d: np.ndarray,
        x: np.ndarray,
        J: np.ndarray,
        qd: np.ndarray,
    ) -> ErrorTerms:
        """Error ``e = x_d - x`` (eq. 7), rate ``e_dot = xd_d - J qd`` (eq. 8), ``a = xdd_d + v``.

        ``J`` is the model's Jacobian at this step and ``qd`` (rad/s) the
        joint velocity. Backends whose error is not a plain difference (the
        full orientation of [`afstik.kinematics.urdf`][afstik.kinematics.urdf]) override this.
        """
        return ErrorTerms(self.task_error(x_d, x), xd_d - J @ qd, xdd_d)

    def reachable(self, x_d: np.ndarray) -> tuple[np.ndarray, str]:
        """Which rows of ``x_d`` (shape ``(N, m)``) lie in the workspace.

        Returns a boolean mask of shape ``(N,)`` and a sentence describing the
        workspace, used in error messages. The default accepts every point.
        """
        x_d = np.atleast_2d(x_d)
        return np.ones(x_d.shape[0], dtype=bool), "no workspace bound is known"

    def describe(self) -> str:
        """One-line human description."""
        return f"{self.name}: {self.n_joints} joints, task axes {', '.join(self.axes)}"


def numerical_jacobian(fk, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central finite-difference Jacobian of ``fk`` at ``q`` (test oracle)."""
    q = np.asarray(q, dtype=float)
    cols = []
    for j in range(q.size):
        dq = np.zeros_like(q)
        dq[j] = h
        cols.append((fk(q + dq) - fk(q - dq)) / (2 * h))
    return np.stack(cols, axis=1)


def numerical_jacobian_dot(jac, q: np.ndarray, qd: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central finite difference of ``J(q + s qd)`` in ``s`` at ``s = 0`` (test oracle)."""
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)
    return (jac(q + h * qd) - jac(q - h * qd)) / (2 * h)
