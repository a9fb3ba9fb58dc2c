"""Solving ``J qdd = b`` for the joint accelerations: exact or damped.

* [`ExactInverse`][afstik.controllers.inverse.ExactInverse]: ``qdd = J^-1 b`` for a square J (eq.
  6); the Moore-Penrose pseudo-inverse ``J^+ b`` for a non-square J. Fails near a
  singularity, where ``J^-1`` blows up.
* [`ConstrainedStep`][afstik.constraints.step.ConstrainedStep] (``"qp"``): the same
  step as a QP that honours joint, velocity, acceleration and torque limits
  ([`afstik.constraints`][afstik.constraints]; needs ``afstik[qp]``).
* [`DampedLeastSquares`][afstik.controllers.inverse.DampedLeastSquares]: the singularity-robust
  inverse ``qdd = J^T (J J^T + lambda^2 I)^-1 b`` with variable damping
  (Nakamura and Hanafusa; Chiaverini):

      lambda^2 = (1 - (sigma_min / eps)^2) lambda_max^2   if sigma_min < eps
      lambda^2 = 0                                        otherwise

  where ``sigma_min`` is the smallest singular value of J. Away from
  singularities it is exact; near them it trades accuracy for bounded joint
  accelerations.

Example
-------
>>> import numpy as np
>>> J = np.array([[1.0, 0.0], [0.0, 1e-6]])   # nearly singular
>>> qdd = DampedLeastSquares(eps=0.05, lambda_max=0.05).solve(J, np.array([1.0, 1.0]))
>>> qdd.round(6).tolist()
[0.997506, 0.0004]
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from afstik.errors import check_choice, check_positive

__all__ = [
    "Inverse",
    "ExactInverse",
    "DampedLeastSquares",
    "INVERSES",
    "make_inverse",
    "register_inverse",
]


class Inverse:
    """Base class: ``solve(J, b)`` returns ``qdd`` with ``J qdd ~= b``."""

    name = "inverse"
    #: Damping ``lambda^2`` used in the last call (0 when undamped).
    damping: float = 0.0
    #: Smallest singular value of J seen in the last call (nan if not computed).
    sigma_min: float = float("nan")

    def solve(self, J: np.ndarray, b: np.ndarray) -> np.ndarray:  # pragma: no cover
        """``x`` with ``J x = b`` in this inverse's sense (``J`` task rows x joints)."""
        raise NotImplementedError

    def step(self, J, b, q, qd, dt, secondary=None) -> np.ndarray:
        """The controller's joint acceleration (rad/s^2) at state ``(q, qd)`` over ``dt`` s.

        ``solve(J, b)`` plus the null-space task ``secondary`` (or None)
        projected with this call's damping; an inverse that needs the state
        ([`ConstrainedStep`][afstik.constraints.step.ConstrainedStep]) overrides it.
        """
        qdd = self.solve(J, b)
        if secondary is not None:
            qdd = qdd + secondary.projected(J, q, qd, self.damping)
        return qdd


class ExactInverse(Inverse):
    """``J^-1 b`` (square J) or ``J^+ b`` (non-square J); no damping."""

    name = "exact"

    def solve(self, J: np.ndarray, b: np.ndarray) -> np.ndarray:
        self.damping = 0.0
        if J.shape[0] == J.shape[1]:
            return np.linalg.solve(J, b)
        return np.linalg.pinv(J) @ b

    def __repr__(self):
        return "ExactInverse()"


class DampedLeastSquares(Inverse):
    """Damped least squares with variable damping.

    Parameters
    ----------
    eps : float
        Width of the singular region: damping starts when ``sigma_min < eps``
        (units of J: m per rad for planar position rows).
    lambda_max : float
        Largest damping factor, reached at ``sigma_min = 0`` (units of J).
    """

    name = "dls"

    def __init__(self, eps: float = 0.05, lambda_max: float = 0.05):
        self.eps = check_positive("dls_eps", eps)
        self.lambda_max = check_positive("dls_lambda_max", lambda_max)

    def damping_for(self, sigma_min: float) -> float:
        """``lambda^2`` for a given smallest singular value."""
        if sigma_min >= self.eps:
            return 0.0
        return (1.0 - (sigma_min / self.eps) ** 2) * self.lambda_max**2

    def solve(self, J: np.ndarray, b: np.ndarray) -> np.ndarray:
        s = np.linalg.svd(J, compute_uv=False)
        self.sigma_min = float(s[-1])
        lam2 = self.damping_for(self.sigma_min)
        self.damping = lam2
        m, n = J.shape
        if m <= n:  # square or redundant: J^T (J J^T + lambda^2 I)^-1 b
            return J.T @ np.linalg.solve(J @ J.T + lam2 * np.eye(m), b)
        # more task axes than joints: the same operator as (J^T J + lambda^2 I)^-1 J^T b
        return np.linalg.solve(J.T @ J + lam2 * np.eye(n), J.T @ b)

    def __repr__(self):
        return f"DampedLeastSquares(eps={self.eps}, lambda_max={self.lambda_max})"


#: The inverses by name, in the order the CLI lists them.
INVERSES = ("dls", "exact", "qp")

#: ``name -> factory(eps, lambda_max)``; ``"qp"`` is registered by
#: [`afstik.constraints.step`][afstik.constraints.step] (which builds on this module), imported with
#: ``afstik``.
_FACTORIES: dict[str, Callable[[float, float], Inverse]] = {
    "dls": DampedLeastSquares,
    "exact": lambda eps, lambda_max: ExactInverse(),
}


def register_inverse(name: str, factory: Callable[[float, float], Inverse]) -> None:
    """Make ``make_inverse(name, eps, lambda_max)`` call ``factory(eps, lambda_max)``."""
    check_choice("inverse", name, INVERSES)
    _FACTORIES[name] = factory


def make_inverse(name: str = "dls", eps: float = 0.05, lambda_max: float = 0.05) -> Inverse:
    """Build an inverse by name: ``"dls"`` (default), ``"exact"`` or ``"qp"``.

    ``"qp"`` is a [`ConstrainedStep`][afstik.constraints.step.ConstrainedStep] around
    DLS with ``eps`` and ``lambda_max``, whose limits are the run's own
    (bound by [`afstik.simulate`][afstik.sim.simulator.simulate]).
    """
    check_choice("inverse", name, INVERSES)
    return _FACTORIES[name](eps, lambda_max)
