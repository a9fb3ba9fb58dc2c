"""The orientation error on SO(3) in log coordinates, with its exact rates.

Frames and symbols (all vectors in world axes, as Pinocchio's
``LOCAL_WORLD_ALIGNED`` frame gives them):

* ``R``, ``R_d``: actual and desired orientation of the task frame;
  ``w = J_ang(q) qd`` and ``w_d`` their angular velocities (rad/s), so
  ``dR/dt = [w]x R`` and ``dR_d/dt = [w_d]x R_d``; ``dw/dt`` and ``dw_d/dt``
  their angular accelerations (rad/s^2).
* The error is the log map (rad)

      E   = R_d R^T,        e = log(E)                           (1)

  a world-frame rotation vector: ``E`` turns the actual frame onto the
  desired one, by ``|e|`` rad about ``e``.

Differentiating, ``dE/dt = [w_d - E w]x E = E [u]x`` with the right
(body-of-E) angular velocity

      u = E^T w_d - w.                                           (2)

With ``A(E) = Jlog3(E)``, Pinocchio's Jacobian of ``log`` for a right
perturbation (``log(E exp(d)) = log(E) + A d + O(d^2)``; checked numerically
in the tests), the exact rates are

      e'  = A u                                                  (3)
      e'' = A u' + A' u,   A' = Hlog3(E, u),
      u'  = E^T dw_d/dt - u x (E^T w_d) - dw/dt                  (4)

where ``Hlog3(E, u)`` is Pinocchio's derivative of ``Jlog3`` along the right
perturbation ``u``. Asking for ``e'' = -v`` (the closed-loop design of eq. 11)
and solving (4) for the frame's angular acceleration gives

      dw/dt = G v + c,   G = A^-1 = Jexp3(e),
      c = E^T dw_d/dt - u x (E^T w_d) + G A' u.                  (5)

The *approximation* instead uses ``e' ~ w_d - w`` and ``dw/dt = dw_d/dt + v``
(``G = I``, ``c = dw_d/dt``), which gives ``(w_d - w)' = -v`` exactly but
``e'' = -v`` only to first order in ``|e|`` (and exactly when ``R_d`` is
constant and ``e`` stays along a fixed axis).

Pinocchio's ``Hlog3`` (4.1) is 0/0 at ``e = 0`` (NaN below about 1e-8 rad)
and loses accuracy below about 1e-3 rad (measured against the closed form:
1e-5 relative error at 1e-4 rad). Below `SERIES_ANGLE` (1e-2 rad) afstik
therefore uses the series of ``A = I + [e]x / 2 + b [e]x^2``,
``b = 1/12 + |e|^2/720 + |e|^4/30240``:

    A' u = (e' x u) / 2 + b (e' x (e x u) + e x (e' x u)) + b' e x (e x u),
    b' = (e . e') (1/360 + |e|^2/7560),

whose truncation error there is below 1e-14 (tested against ``Hlog3`` at
1e-2 rad and against finite differences).

``A`` is singular at ``|e| = pi`` (the log map's cut locus); the exact form
is meant for errors well below that.

Example
-------
>>> import numpy as np, pinocchio as pin
>>> R = np.eye(3); R_d = pin.exp3(np.array([0.0, 0.0, 0.1]))
>>> e, e_dot, G, c = exact_error_terms(R_d, R, np.zeros(3), np.zeros(3), np.array([0, 0, 1.0]))
>>> e.round(6).tolist(), e_dot.round(6).tolist()
([0.0, 0.0, 0.1], [0.0, 0.0, -1.0])
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from afstik._extras import require_extra

__all__ = [
    "ORIENTATION_ERRORS",
    "SERIES_ANGLE",
    "jlog3_rate",
    "exact_error_terms",
    "RotationErrorTerms",
    "error_acceleration",
    "error_rate",
    "rotation_error",
]

#: The two orientation-error models: ``"exact"`` (eqs. 3-5) and ``"approx"``
#: (``e' ~ w_d - w``).
ORIENTATION_ERRORS = ("exact", "approx")
#: Below this error angle (rad) ``A' u`` comes from its series, not ``Hlog3``.
SERIES_ANGLE = 1e-2


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a x b`` of two 3-vectors (np.cross costs about 20x more per call)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def _pin():
    """Pinocchio (the ``robots`` extra), or a one-line error."""
    return require_extra("pinocchio", "robots", "the SO(3) error needs Pinocchio")


def jlog3_rate(E: np.ndarray, e: np.ndarray, u: np.ndarray) -> np.ndarray:
    """``A' u`` with ``A = Jlog3(E)`` moving as ``E' = E [u]x``: ``Hlog3(E, u) u``, or its series.

    ``e = log(E)`` (rad) and ``u`` (rad/s) the right angular velocity of ``E``;
    the result is in rad/s^2. See the module docstring for the small-angle series.
    """
    pin = _pin()
    th2 = float(e @ e)
    if th2 >= SERIES_ANGLE**2:
        return pin.Hlog3(E, u) @ u
    ed = pin.Jlog3(E) @ u
    b = 1.0 / 12.0 + th2 / 720.0 + th2 * th2 / 30240.0
    db = float(e @ ed) * (1.0 / 360.0 + th2 / 7560.0)
    exu = _cross(e, u)
    return (
        0.5 * _cross(ed, u) + b * (_cross(ed, exu) + _cross(e, _cross(ed, u))) + db * _cross(e, exu)
    )


def rotation_error(R_d: np.ndarray, R: np.ndarray) -> np.ndarray:
    """``e = log(R_d R^T)`` (rad, world axes), eq. (1)."""
    return _pin().log3(np.asarray(R_d, dtype=float) @ np.asarray(R, dtype=float).T)


def error_rate(R_d: np.ndarray, R: np.ndarray, w_d: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Exact ``de/dt = Jlog3(E) (E^T w_d - w)`` (rad/s), eqs. (2)-(3).

    ``w_d``, ``w``: desired and actual angular velocities (rad/s, world axes).
    """
    pin = _pin()
    E = np.asarray(R_d, dtype=float) @ np.asarray(R, dtype=float).T
    return pin.Jlog3(E) @ (E.T @ np.asarray(w_d, dtype=float) - np.asarray(w, dtype=float))


def error_acceleration(
    R_d: np.ndarray,
    R: np.ndarray,
    w_d: np.ndarray,
    dw_d: np.ndarray,
    w: np.ndarray,
    dw: np.ndarray,
) -> np.ndarray:
    """Exact ``d^2e/dt^2`` (rad/s^2), eq. (4), from the angular velocities and accelerations.

    ``w_d``, ``w`` in rad/s and ``dw_d``, ``dw`` in rad/s^2, world axes.
    """
    pin = _pin()
    E = np.asarray(R_d, dtype=float) @ np.asarray(R, dtype=float).T
    w_d = np.asarray(w_d, dtype=float)
    u = E.T @ w_d - np.asarray(w, dtype=float)
    du = E.T @ np.asarray(dw_d, dtype=float) - _cross(u, E.T @ w_d) - np.asarray(dw, dtype=float)
    return pin.Jlog3(E) @ du + jlog3_rate(E, pin.log3(E), u)


class RotationErrorTerms(NamedTuple):
    """The exact orientation error terms: ``e`` (rad), ``e_dot`` (rad/s), ``G`` and ``c`` (rad/s^2).

    ``e`` is eq. (1), ``e_dot`` eq. (3); ``dw/dt = G v + c`` (eq. 5) gives ``e'' = -v``.
    """

    e: np.ndarray
    e_dot: np.ndarray
    G: np.ndarray
    c: np.ndarray


def exact_error_terms(
    R_d: np.ndarray,
    R: np.ndarray,
    w_d: np.ndarray,
    dw_d: np.ndarray,
    w: np.ndarray,
) -> RotationErrorTerms:
    """Error, exact rate and the map ``dw/dt = G v + c`` that gives ``e'' = -v``.

    Parameters
    ----------
    R_d, R : (3, 3)
        Desired and actual orientations (world axes).
    w_d, w : (3,) rad/s
        Desired and actual angular velocities (world axes).
    dw_d : (3,) rad/s^2
        Desired angular acceleration (world axes).

    Returns
    -------
    e : (3,) rad, eq. (1); e_dot : (3,) rad/s, eq. (3);
    G : (3, 3) and c : (3,) rad/s^2, eq. (5).
    """
    pin = _pin()
    E = np.asarray(R_d, dtype=float) @ np.asarray(R, dtype=float).T
    e = pin.log3(E)
    w_d = np.asarray(w_d, dtype=float)
    Ew_d = E.T @ w_d
    u = Ew_d - np.asarray(w, dtype=float)
    A = pin.Jlog3(E)
    G = pin.Jexp3(e)
    c = E.T @ np.asarray(dw_d, dtype=float) - _cross(u, Ew_d) + G @ jlog3_rate(E, e, u)
    return RotationErrorTerms(e, A @ u, G, c)
