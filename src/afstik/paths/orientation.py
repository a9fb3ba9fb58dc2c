"""Orientation profiles for pose paths: splined waypoints and the path tangent.

A profile maps times ``t`` (s) to the desired orientation ``R_d(t)`` (world
axes), its angular velocity ``w_d`` (rad/s) and angular acceleration
``dw_d/dt`` (rad/s^2), both in world axes, so that ``dR_d/dt = [w_d]x R_d``
(the ``LOCAL_WORLD_ALIGNED`` convention of [`afstik.kinematics.urdf`][afstik.kinematics.urdf]).
[`PosePath`][afstik.paths.orientation.PosePath] joins a 3-D position path and a profile into the six
task coordinates of a URDF pose task.

* [`SplineOrientation`][afstik.paths.orientation.SplineOrientation]: timed unit quaternions ``q_i``
  (scalar first) interpolated by a **clamped cubic spline in the tangent space at the first
  waypoint**: with ``R_i`` the rotation of ``q_i``,

      phi_i = log(R_0^T R_i),   phi(t) = clamped cubic spline (scipy),
      R_d(t) = R_0 exp(phi(t)),

  which is C2 (continuous angular velocity and acceleration), passes through
  every waypoint and starts and ends at rest like the position spline. With
  ``G = Jexp3(phi)`` (right Jacobian of exp) and ``H = Hlog3(exp(phi), .)``
  (Pinocchio; its small-angle series near ``phi = 0``,
  [`afstik.kinematics.so3.jlog3_rate`][afstik.kinematics.so3.jlog3_rate]), the body rate is
  ``w_b = G phi'``, ``w_d = R_d w_b`` and
  ``dw_d/dt = R_d G (phi'' - H(w_b) w_b)``. The tangent space at ``R_0``
  holds every orientation within ``pi`` of it; afstik asks for at most
  `MAX_ANGLE` (0.9 pi, 162 degrees) from the first waypoint, along the
  whole spline.
* [`TangentOrientation`][afstik.paths.orientation.TangentOrientation]: the tool's x axis along the
  path velocity ``p'/|p'|`` and its z axis along the plane normal ``n``, ``y = z x x``.
  The heading ``theta`` in the plane turns at ``theta' = n . (p' x p'') /
  |p'|^2`` and ``theta'' = n . (p' x p''') / |p'|^2 - 2 theta' (p' . p'') /
  |p'|^2``; ``w_d = theta' n``. The jerk ``p'''`` is a central difference of
  the path's analytic acceleration (step `JERK_STEP` s). The tangent is
  undefined where the path stops: a straight line keeps its x axis along the
  line (from its start towards its end) throughout, and a curved path that
  stops is refused.

Example
-------
>>> import numpy as np
>>> qs = [[1, 0, 0, 0], [np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)]]   # 90 deg about z
>>> prof = SplineOrientation([0.0, 5.0], qs)
>>> R, w, dw = prof.evaluate(np.array([0.0, 2.5, 5.0]))
>>> np.degrees(np.arctan2(R[:, 1, 0], R[:, 0, 0])).round(6).tolist()
[0.0, 45.0, 90.0]
>>> w[[0, 2]].round(12).tolist()                     # at rest at both ends
[[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from afstik._extras import require_extra
from afstik.errors import InputError, check_vector
from afstik.kinematics.so3 import jlog3_rate
from afstik.paths.planar import Trajectory

__all__ = [
    "ORIENTATIONS",
    "MAX_ANGLE",
    "JERK_STEP",
    "UNIT_TOLERANCE",
    "OrientationProfile",
    "FixedOrientation",
    "SplineOrientation",
    "TangentOrientation",
    "PosePath",
    "quaternion_rotations",
]

#: Orientation choices for placed planar paths (``--orientation``).
ORIENTATIONS = ("fixed", "tangent")
#: Largest angle (rad) between the first waypoint's orientation and the spline's.
MAX_ANGLE = 0.9 * np.pi
#: Time step (s) of the central difference that gives the path's jerk.
JERK_STEP = 1e-5
#: Largest allowed ``| |q| - 1 |`` of a waypoint quaternion; within it, q is normalised.
UNIT_TOLERANCE = 1e-4


def _pin():
    """Pinocchio (the ``robots`` extra), or a one-line error."""
    return require_extra("pinocchio", "robots", "orientation paths need Pinocchio")


def quaternion_rotations(quaternions, field: str = "quaternions", first_row: int = 1) -> np.ndarray:
    """Rotation matrices (K, 3, 3) of unit quaternions ``(qw, qx, qy, qz)`` (scalar first).

    Refused, with the row (counted from ``first_row``): a quaternion whose
    norm differs from 1 by more than `UNIT_TOLERANCE`, and one whose dot
    product with the previous row is negative (``q`` and ``-q`` are the same
    rotation, but a sign flip between neighbours is not a smooth sequence).
    """
    q = np.asarray(quaternions, dtype=float)
    if q.ndim != 2 or q.shape[1] != 4 or not np.all(np.isfinite(q)):
        raise InputError(field, q.shape, "rows of four finite numbers qw, qx, qy, qz")
    norms = np.linalg.norm(q, axis=1)
    bad = np.abs(norms - 1.0) > UNIT_TOLERANCE
    if np.any(bad):
        i = int(np.argmax(bad))
        raise InputError(
            f"{field} row {i + first_row}",
            q[i].tolist(),
            f"a unit quaternion qw, qx, qy, qz (its norm is {norms[i]:.9g}, "
            f"must be 1 within {UNIT_TOLERANCE:g})",
        )
    q = q / norms[:, None]
    dots = np.einsum("ij,ij->i", q[1:], q[:-1])
    if np.any(dots < 0):
        i = int(np.argmax(dots < 0)) + 1
        raise InputError(
            f"{field} row {i + first_row}",
            q[i].tolist(),
            "a quaternion on the same side as the previous row (their dot product is "
            f"{dots[i - 1]:.3g} < 0: a sign flip; negate this row, q and -q are the same rotation)",
        )
    w, x, y, z = q.T
    R = np.empty((q.shape[0], 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - w * z)
    R[:, 0, 2] = 2 * (x * z + w * y)
    R[:, 1, 0] = 2 * (x * y + w * z)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - w * x)
    R[:, 2, 0] = 2 * (x * z - w * y)
    R[:, 2, 1] = 2 * (y * z + w * x)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R


class OrientationProfile(ABC):
    """A desired orientation ``R_d(t)`` with its angular velocity and acceleration."""

    #: Short name used in results, e.g. ``"tangent"``.
    kind: str = "orientation"

    @abstractmethod
    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(R_d, w_d, dw_d)`` of shapes ``(N, 3, 3)``, ``(N, 3)`` rad/s, ``(N, 3)`` rad/s^2."""


class FixedOrientation(OrientationProfile):
    """A constant orientation ``R`` (world axes): zero angular velocity."""

    kind = "fixed"

    def __init__(self, rotation):
        R = np.asarray(rotation, dtype=float)
        if R.shape != (3, 3) or not np.allclose(R.T @ R, np.eye(3), atol=1e-9):
            raise InputError("orientation", rotation, "a 3x3 rotation matrix")
        self.rotation = R

    def evaluate(self, t):
        n = np.asarray(t, dtype=float).reshape(-1).size
        return np.broadcast_to(self.rotation, (n, 3, 3)).copy(), np.zeros((n, 3)), np.zeros((n, 3))


class SplineOrientation(OrientationProfile):
    """Timed quaternions through a clamped cubic spline in the tangent space at the first.

    Parameters
    ----------
    times : (K,) s, strictly increasing, K >= 2
    quaternions : (K, 4)
        Unit quaternions ``qw, qx, qy, qz`` (scalar first) of the task
        frame's orientation in world axes; see
        [`quaternion_rotations`][afstik.paths.orientation.quaternion_rotations].

    Notes
    -----
    Outside ``[t_0, t_K]`` the orientation holds its end values at rest.
    """

    kind = "waypoints"

    def __init__(self, times, quaternions, first_row: int = 1):
        CubicSpline = require_extra(
            "scipy.interpolate", "robots", "orientation splines need SciPy"
        ).CubicSpline
        pin = _pin()
        t = check_vector("waypoint times", times)
        if t.size < 2 or np.any(np.diff(t) <= 0):
            raise InputError(
                "waypoint times", t.tolist(), "at least 2 strictly increasing times in s"
            )
        Rs = quaternion_rotations(quaternions, "waypoint quaternion", first_row)
        if Rs.shape[0] != t.size:
            raise InputError("waypoint quaternions", Rs.shape[0], f"{t.size} rows, one per time")
        self.times, self.R0 = t, Rs[0]
        phi = np.array([pin.log3(self.R0.T @ R) for R in Rs])
        far = np.linalg.norm(phi, axis=1) > MAX_ANGLE
        if np.any(far):
            i = int(np.argmax(far))
            raise InputError(
                f"waypoint quaternion row {i + first_row}",
                np.asarray(quaternions, dtype=float)[i].tolist(),
                f"an orientation within {np.degrees(MAX_ANGLE):.0f} degrees of the first "
                f"waypoint's (it is {np.degrees(np.linalg.norm(phi[i])):.1f} degrees away)",
            )
        self._spline = CubicSpline(t, phi, axis=0, bc_type="clamped")
        self._d1, self._d2 = self._spline.derivative(1), self._spline.derivative(2)
        dense = np.linspace(t[0], t[-1], 50 * t.size)
        worst = np.linalg.norm(self._spline(dense), axis=1).max()
        if worst > MAX_ANGLE:
            raise InputError(
                "waypoint quaternions",
                f"{t.size} rows",
                f"a spline within {np.degrees(MAX_ANGLE):.0f} degrees of the first waypoint's "
                f"orientation (between the waypoints it turns {np.degrees(worst):.1f} degrees "
                "away; add waypoints)",
            )

    def evaluate(self, t):
        pin = _pin()
        t = np.asarray(t, dtype=float).reshape(-1)
        tc = np.clip(t, self.times[0], self.times[-1])
        inside = ((t >= self.times[0]) & (t <= self.times[-1]))[:, None]
        phi, dphi, ddphi = self._spline(tc), self._d1(tc) * inside, self._d2(tc) * inside
        n = t.size
        R, w, dw = np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((n, 3))
        for k in range(n):
            X = pin.exp3(phi[k])
            G = pin.Jexp3(phi[k])
            wb = G @ dphi[k]
            R[k] = self.R0 @ X
            w[k] = R[k] @ wb
            dw[k] = R[k] @ (G @ (ddphi[k] - jlog3_rate(X, phi[k], wb)))
        return R, w, dw


class TangentOrientation(OrientationProfile):
    """Tool x axis along the path velocity, z axis along the plane normal.

    Parameters
    ----------
    path : Trajectory
        A 3-D position path (m) lying in the plane.
    plane : (3, 3)
        Plane orientation: columns u, v (in-plane) and the normal n.
    straight : (3,), optional
        For a straight path (a line): the constant direction of the x axis,
        which then does not turn round where the line reverses.
    """

    kind = "tangent"

    def __init__(self, path: Trajectory, plane, straight=None):
        P = np.asarray(plane, dtype=float)
        if P.shape != (3, 3) or not np.allclose(P.T @ P, np.eye(3), atol=1e-9):
            raise InputError("plane", plane, "a 3x3 rotation matrix")
        self.path, self.plane = path, P
        self.straight = None
        if straight is not None:
            d = check_vector("line direction", straight, 3)
            d = d - (d @ P[:, 2]) * P[:, 2]
            if np.linalg.norm(d) == 0:
                raise InputError("line direction", straight, "a direction in the plane")
            self.straight = d / np.linalg.norm(d)

    def _frame(self, x_axis: np.ndarray) -> np.ndarray:
        n = self.plane[:, 2]
        y = np.cross(n, x_axis)
        return np.stack([x_axis, y, np.broadcast_to(n, x_axis.shape)], axis=-1)

    def evaluate(self, t):
        t = np.asarray(t, dtype=float).reshape(-1)
        n = self.plane[:, 2]
        if self.straight is not None:
            R = self._frame(np.broadcast_to(self.straight, (t.size, 3)))
            return R, np.zeros((t.size, 3)), np.zeros((t.size, 3))
        _, v, a = self.path.evaluate(t)
        h = JERK_STEP
        j = (self.path.evaluate(t + h)[2] - self.path.evaluate(t - h)[2]) / (2 * h)
        v = v - np.outer(v @ n, n)  # in the plane (exactly, for a placed planar path)
        speed2 = np.einsum("ij,ij->i", v, v)
        if np.any(speed2 <= 1e-18):
            k = int(np.argmax(speed2 <= 1e-18))
            raise InputError(
                "orientation",
                "tangent",
                f"a path that keeps moving (it stops at t = {t[k]:.6g} s, where the tangent "
                "is undefined); use the fixed orientation",
            )
        x_axis = v / np.sqrt(speed2)[:, None]
        th1 = np.cross(v, a) @ n / speed2
        th2 = np.cross(v, j) @ n / speed2 - 2 * th1 * np.einsum("ij,ij->i", v, a) / speed2
        return self._frame(x_axis), np.outer(th1, n), np.outer(th2, n)


class PosePath(Trajectory):
    """Six pose coordinates: a 3-D position path and an orientation profile.

    The orientation rows are the rotation vector ``r_d = log(R_d R_ref^T)``
    (rad) relative to the robot's reference orientation ``R_ref``, the
    angular velocity ``w_d`` (rad/s) and acceleration ``dw_d/dt`` (rad/s^2),
    world axes, as [`afstik.kinematics.urdf`][afstik.kinematics.urdf] expects.
    """

    dim = 6

    def __init__(self, path: Trajectory, orientation: OrientationProfile, R_ref=None):
        if getattr(path, "dim", 3) != 3:
            raise InputError("path", getattr(path, "name", path), "a 3-D position path")
        self.path, self.orientation = path, orientation
        self.R_ref = np.eye(3) if R_ref is None else np.asarray(R_ref, dtype=float)

    @property
    def name(self) -> str:  # type: ignore[override]
        return self.path.name

    @property
    def period(self) -> float:
        return self.path.period

    def rotations(self, t) -> np.ndarray:
        """Desired orientations ``R_d(t)``, shape ``(N, 3, 3)``."""
        return self.orientation.evaluate(t)[0]

    def evaluate(self, t):
        pin = _pin()
        x, v, a = self.path.evaluate(t)
        R, w, dw = self.orientation.evaluate(t)
        r = np.array([pin.log3(Rk @ self.R_ref.T) for Rk in R]).reshape(-1, 3)
        return np.hstack([x, r]), np.hstack([v, w]), np.hstack([a, dw])
