"""Desired paths in 3-D for spatial robots: placed planar curves, lines, splines.

Every path maps times ``t`` (s) to ``(x_d, xd_d, xdd_d)`` of shape ``(N, 3)``
in world coordinates: position (m), velocity (m/s), acceleration (m/s^2).

* [`PlacedPath`][afstik.paths.spatial.PlacedPath] puts any planar path of
  [`afstik.paths.planar`][afstik.paths.planar] (figure-eight, butterfly, circle) in a plane: ``p =
  origin + scale R [u, v, 0]`` where ``(u, v)`` is the planar path relative to its centre and the
  columns of ``R`` are the plane's in-plane axes and normal. A time scale
  ``s`` plays the planar path at ``s`` times its speed.
* [`Line3D`][afstik.paths.spatial.Line3D]: back and forth between two points with a cosine profile.
* [`Waypoints`][afstik.paths.spatial.Waypoints]: a cubic spline (scipy) through timed points from a
  CSV file, which gives velocity and acceleration; a file with the header
  ``t,x,y,z,qw,qx,qy,qz`` also gives orientations (splined by
  [`afstik.paths.orientation`][afstik.paths.orientation]).
* [`ConstantOrientation`][afstik.paths.spatial.ConstantOrientation] appends a constant orientation
  (rotation vector, zero angular velocity) for pose tasks;
  [`SelectAxes`][afstik.paths.spatial.SelectAxes] keeps the columns of a task subset. Varying
  orientations (waypoint quaternions, the path tangent) are
  [`afstik.paths.orientation`][afstik.paths.orientation], chosen by
  [`path_for_robot`][afstik.paths.spatial.path_for_robot].

Orientation rows follow [`afstik.kinematics.urdf`][afstik.kinematics.urdf]: the coordinates are a
rotation vector ``r`` (rad) relative to the robot's reference orientation,
the velocity rows the angular velocity ``w`` (rad/s) and the acceleration
rows ``dw/dt`` (rad/s^2), world axes.

Example
-------
>>> import numpy as np
>>> from afstik.paths.planar import FigureEight
>>> p = PlacedPath(FigureEight(ax=0.1, ay=0.2), origin=(0.3, 0.0, 0.5))
>>> x, v, a = p.evaluate(np.array([0.0]))
>>> x.round(6).tolist()
[[0.3, 0.0, 0.5]]
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from afstik._extras import require_extra
from afstik.errors import InputError, check_choice, check_positive, check_vector
from afstik.paths.orientation import (
    ORIENTATIONS,
    PosePath,
    SplineOrientation,
    TangentOrientation,
    quaternion_rotations,
)
from afstik.paths.planar import Butterfly, Circle, FigureEight, Trajectory

__all__ = [
    "PlacedPath",
    "Line3D",
    "Waypoints",
    "ConstantOrientation",
    "SelectAxes",
    "plane_rotation",
    "PATHS3D",
    "make_path3d",
    "path_for_robot",
]

#: Default plane orientation (roll, pitch, yaw in rad): the path's u axis is
#: world z (up) and its v axis world y, so the plane is vertical, facing the
#: robot along world x.
DEFAULT_PLANE_RPY = (0.0, -np.pi / 2, 0.0)


def plane_rotation(rpy) -> np.ndarray:
    """Rotation ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (angles in rad); columns u, v, normal."""
    r, p, y = check_vector("plane_rpy", rpy, 3)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _centre(path: Trajectory) -> np.ndarray:
    """The natural centre of a planar path (m): the point the plane origin maps to."""
    if isinstance(path, FigureEight):
        return np.zeros(2)
    if isinstance(path, Butterfly):
        return np.array([path.cx, path.cy])
    if isinstance(path, Circle):
        return np.array([path.cx, path.cy])
    return np.zeros(2)


@dataclass(frozen=True)
class PlacedPath(Trajectory):
    """A planar path placed in a plane of 3-D space.

    Parameters
    ----------
    path : Trajectory
        A 2-D path ``(u(t), v(t))`` (m).
    origin : (3,) m
        World point the path's centre maps to (the figure-eight's crossing,
        the butterfly's and the circle's centres).
    rotation : (3, 3)
        Orientation of the plane: columns are the world directions of the
        path's u axis, v axis and the plane normal. Default
        `DEFAULT_PLANE_RPY`.
    scale : float
        Geometric scale applied to the planar path (dimensionless).
    time_scale : float
        Speed factor ``s``: the point at time t is the planar path's at ``s t``;
        the period becomes ``period / s``.
    """

    path: Trajectory = None  # type: ignore[assignment]
    origin: tuple = (0.0, 0.0, 0.0)
    rotation: np.ndarray = field(default_factory=lambda: plane_rotation(DEFAULT_PLANE_RPY))
    scale: float = 1.0
    time_scale: float = 1.0

    def __post_init__(self):
        if getattr(self.path, "dim", 2) != 2:
            raise InputError("path", getattr(self.path, "name", self.path), "a planar 2-D path")
        check_vector("origin", self.origin, 3)
        R = np.asarray(self.rotation, dtype=float)
        if R.shape != (3, 3) or not np.allclose(R.T @ R, np.eye(3), atol=1e-9):
            raise InputError("rotation", self.rotation, "a 3x3 rotation matrix")
        check_positive("scale", self.scale)
        check_positive("time_scale", self.time_scale)

    dim = 3

    @property
    def name(self) -> str:  # type: ignore[override]
        return self.path.name

    @property
    def period(self) -> float:
        return float(self.path.period) / self.time_scale

    def evaluate(self, t):
        s = self.time_scale
        t = np.asarray(t, dtype=float).reshape(-1)
        u, ud, udd = self.path.evaluate(s * t)
        c = _centre(self.path)
        B = self.scale * np.asarray(self.rotation, dtype=float)[:, :2]  # (3, 2)
        o = np.asarray(self.origin, dtype=float)
        return o + (u - c) @ B.T, s * ud @ B.T, s * s * udd @ B.T

    def start(self) -> np.ndarray:
        """World position (m) of the path at t = 0."""
        return self.evaluate(np.array([0.0]))[0][0]

    def anchored(self, point) -> PlacedPath:
        """The same path shifted so that it starts at ``point`` (m)."""
        o = np.asarray(self.origin, dtype=float) + check_vector("start", point, 3) - self.start()
        return PlacedPath(self.path, tuple(o), self.rotation, self.scale, self.time_scale)


@dataclass(frozen=True)
class Line3D(Trajectory):
    """Back and forth on the segment from ``a`` to ``b`` (m), period ``period`` (s).

    ``p = a + (b - a) (1 - cos(w t)) / 2`` with ``w = 2 pi / period``: it
    starts at rest at ``a``, reaches ``b`` at half period and comes back.
    """

    a: tuple = (0.0, 0.0, 0.0)
    b: tuple = (0.0, 0.0, 0.1)
    line_period: float = 10.0
    name: str = "line"
    dim = 3

    def __post_init__(self):
        check_vector("line start", self.a, 3)
        check_vector("line end", self.b, 3)
        check_positive("period", self.line_period)

    @property
    def period(self) -> float:
        return float(self.line_period)

    def evaluate(self, t):
        t = np.asarray(t, dtype=float).reshape(-1, 1)
        a, d = np.asarray(self.a, dtype=float), np.subtract(self.b, self.a)
        w = 2 * np.pi / self.line_period
        c, s = np.cos(w * t), np.sin(w * t)
        return a + d * (1 - c) / 2, d * (w * s / 2), d * (w * w * c / 2)


class Waypoints(Trajectory):
    """A cubic spline through timed waypoints ``(t_i, p_i)``; before and after, rest.

    Parameters
    ----------
    times : (K,) s, strictly increasing, K >= 2
    points : (K, 3) m
    bc : str
        scipy ``CubicSpline`` boundary condition; default ``"clamped"`` (zero
        velocity at both ends), so the path starts and ends at rest.

    Notes
    -----
    Outside ``[t_0, t_K]`` the path holds its end points with zero velocity.
    """

    name = "waypoints"
    dim = 3

    def __init__(self, times, points, bc: str = "clamped"):
        CubicSpline = require_extra(
            "scipy.interpolate", "robots", "waypoint paths need SciPy"
        ).CubicSpline
        t = check_vector("waypoint times", times)
        p = np.asarray(points, dtype=float)
        if t.size < 2 or p.shape != (t.size, 3) or not np.all(np.isfinite(p)):
            raise InputError("waypoints", p.shape, "at least 2 rows of t, x, y, z (finite)")
        if np.any(np.diff(t) <= 0):
            raise InputError("waypoint times", t.tolist(), "strictly increasing times in s")
        self.times, self.points = t, p
        self._spline = CubicSpline(t, p, axis=0, bc_type=bc)
        self._d1, self._d2 = self._spline.derivative(1), self._spline.derivative(2)

    @property
    def period(self) -> float:
        return float(self.times[-1])

    #: Waypoint orientations ``(K, 4)`` (``qw, qx, qy, qz``), from a CSV file with them, or None.
    quaternions: np.ndarray | None = None
    #: File row (1-based) of the first waypoint, for error messages.
    first_row: int = 1

    @classmethod
    def from_csv(cls, path, bc: str = "clamped") -> Waypoints:
        """Read ``t,x,y,z`` rows (s, m) from a CSV file; a header line is optional.

        A file whose header is ``t,x,y,z,qw,qx,qy,qz`` also carries the task
        frame's orientation (unit quaternion, scalar first, world axes); it
        is checked ([`quaternion_rotations`][afstik.paths.orientation.quaternion_rotations]) and
        kept in `quaternions` for [`path_for_robot`][afstik.paths.spatial.path_for_robot].
        """
        path = Path(path)
        try:
            with open(path, newline="", encoding="utf-8") as fh:
                rows = [r for r in csv.reader(fh) if r and any(c.strip() for c in r)]
        except OSError as exc:
            reason = f"a readable CSV file ({exc.strerror})"
            raise InputError("waypoints", str(path), reason) from None
        ncol, first = 4, 1
        if rows and not _is_number(rows[0][0]):
            header = [c.strip().lower() for c in rows[0]]
            if header == list(POSE_HEADER):
                ncol = 8
            elif header[:4] != ["t", "x", "y", "z"] or len(header) > 4:
                raise InputError(
                    "waypoints header", ",".join(rows[0]), "t,x,y,z or " + ",".join(POSE_HEADER)
                )
            rows, first = rows[1:], 2
        what = "t,x,y,z" if ncol == 4 else ",".join(POSE_HEADER)
        try:
            data = np.array([[float(c) for c in r[:ncol]] for r in rows if len(r) >= ncol])
        except ValueError:
            raise InputError("waypoints", str(path), f"rows of {ncol} numbers {what}") from None
        if data.ndim != 2 or data.shape[0] != len(rows) or data.shape[0] < 2:
            raise InputError("waypoints", str(path), f"at least 2 rows of {ncol} numbers {what}")
        if np.any(np.diff(data[:, 0]) <= 0):
            k = int(np.argmax(np.diff(data[:, 0]) <= 0)) + 1
            raise InputError(
                f"waypoint time (row {k + first})",
                float(data[k, 0]),
                f"a time greater than the previous row's ({data[k - 1, 0]:g} s)",
            )
        out = cls(data[:, 0], data[:, 1:4], bc=bc)
        if ncol == 8:
            quaternion_rotations(data[:, 4:], "waypoint quaternion", first)  # refuse bad rows now
            out.quaternions = data[:, 4:]
            out.first_row = first
        return out

    def evaluate(self, t):
        t = np.asarray(t, dtype=float).reshape(-1)
        tc = np.clip(t, self.times[0], self.times[-1])
        inside = ((t >= self.times[0]) & (t <= self.times[-1]))[:, None]
        return self._spline(tc), self._d1(tc) * inside, self._d2(tc) * inside


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


@dataclass(frozen=True)
class ConstantOrientation(Trajectory):
    """Append a constant orientation ``r`` (rotation vector, rad) to a 3-D position path."""

    path: Trajectory = None  # type: ignore[assignment]
    rotvec: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        check_vector("orientation", self.rotvec, 3)

    dim = 6

    @property
    def name(self) -> str:  # type: ignore[override]
        return self.path.name

    @property
    def period(self) -> float:
        return self.path.period

    def evaluate(self, t):
        x, v, a = self.path.evaluate(t)
        n = x.shape[0]
        r = np.broadcast_to(np.asarray(self.rotvec, dtype=float), (n, 3))
        z = np.zeros((n, 3))
        return np.hstack([x, r]), np.hstack([v, z]), np.hstack([a, z])


@dataclass(frozen=True)
class SelectAxes(Trajectory):
    """Keep the columns ``columns`` of a 6-axis pose path (task subsets)."""

    path: Trajectory = None  # type: ignore[assignment]
    columns: tuple = (0, 1, 2)

    @property
    def name(self) -> str:  # type: ignore[override]
        return self.path.name

    @property
    def dim(self) -> int:  # type: ignore[override]
        return len(self.columns)

    @property
    def period(self) -> float:
        return self.path.period

    def evaluate(self, t):
        c = list(self.columns)
        x, v, a = self.path.evaluate(t)
        return x[:, c], v[:, c], a[:, c]


#: Header of a waypoint file with orientations (s, m, unit quaternion scalar first).
POSE_HEADER = ("t", "x", "y", "z", "qw", "qx", "qy", "qz")

#: 3-D paths by name, for robots; ``waypoints`` needs a CSV file.
PATHS3D = ("figure-eight", "butterfly", "circle", "line", "waypoints")


def make_path3d(
    name: str,
    start,
    *,
    origin=None,
    rpy=DEFAULT_PLANE_RPY,
    size: float | None = None,
    period: float | None = None,
    waypoints: str | None = None,
) -> Trajectory:
    """A named 3-D path for a robot whose task frame is at ``start`` (m) at t = 0.

    Defaults, chosen for arms of about 1 m reach:

    * ``figure-eight``: eq. (18) with ``ax = 0.08`` m (along u) and ``ay =
      0.2`` m (along v), period 10 s (x at twice the frequency of y).
    * ``butterfly``: Fay's butterfly scaled by 0.3 (0.15 m along u, 0.35 m along v),
      its own period 12 pi s.
    * ``circle``: radius 0.1 m, period 10 s.
    * ``line``: 0.2 m along the plane's v axis and back, period 10 s.

    ``size`` (m) replaces the main dimension (ay, the butterfly extent
    along v, radius, line length); ``period`` (s) replaces the period. With
    ``origin`` None the path is shifted so that it starts at ``start``;
    otherwise ``origin`` is the world point of its centre.
    """
    check_choice("trajectory", name, PATHS3D)
    start = check_vector("start", start, 3)
    R = plane_rotation(rpy)
    if period is not None:
        check_positive("period", period)
    if size is not None:
        check_positive("size", size)
    if name == "waypoints":
        if not waypoints:
            raise InputError("waypoints", waypoints, "a CSV file of t,x,y,z rows")
        return Waypoints.from_csv(waypoints)
    if name == "line":
        length = size or 0.2
        a = start if origin is None else check_vector("origin", origin, 3)
        return Line3D(tuple(a), tuple(a + length * R[:, 1]), period or 10.0)
    if name == "figure-eight":
        T = period or 10.0
        ay = size or 0.2
        base: Trajectory = FigureEight(ax=0.4 * ay, ay=ay, wx=4 * np.pi / T, wy=2 * np.pi / T)
        placed = PlacedPath(base, (0.0, 0.0, 0.0), R, 1.0, 1.0)
    elif name == "butterfly":
        scale = 0.3 if size is None else size * 0.3 / 0.348
        ts = 1.0 if period is None else 12 * np.pi / period
        placed = PlacedPath(Butterfly(), (0.0, 0.0, 0.0), R, scale, ts)
    else:
        T = period or 10.0
        base = Circle(cx=0.0, cy=0.0, radius=size or 0.1, omega=2 * np.pi / T)
        placed = PlacedPath(base, (0.0, 0.0, 0.0), R, 1.0, 1.0)
    if origin is None:
        return placed.anchored(start)
    o = check_vector("origin", origin, 3)
    return PlacedPath(placed.path, tuple(o), R, placed.scale, placed.time_scale)


def path_for_robot(
    robot, q0, name: str = "figure-eight", orientation: str = "fixed", **path_options
) -> Trajectory:
    """The desired path for a URDF ``robot``'s task axes, starting where its frame is at ``q0``.

    Position rows come from [`make_path3d`][afstik.paths.spatial.make_path3d] (``path_options`` go
    there). Orientation rows (rotation vector relative to the robot's reference
    orientation, rad; [`PosePath`][afstik.paths.orientation.PosePath]):

    * ``waypoints`` from a file with quaternions: their C2 spline
      ([`SplineOrientation`][afstik.paths.orientation.SplineOrientation]);
    * ``orientation="tangent"`` (placed planar paths and the line): the
      tool's x axis along the path velocity, z along the plane normal
      ([`TangentOrientation`][afstik.paths.orientation.TangentOrientation]);
    * otherwise (``"fixed"``): the frame's orientation at ``q0``.

    >>> from afstik.kinematics import load_robot                    # doctest: +SKIP
    >>> panda = load_robot("panda", task="pose")                    # doctest: +SKIP
    >>> path_for_robot(panda, panda.q_ref, "circle").dim            # doctest: +SKIP
    6
    """
    check_choice("orientation", orientation, ORIENTATIONS)
    p0, R0 = robot.placement(q0)
    path = make_path3d(name, p0, **path_options)
    if orientation == "tangent" and not any(ax.startswith("r") for ax in robot.axes):
        raise InputError(
            "orientation", orientation, "fixed for a task without rx, ry, rz (try --task pose)"
        )
    if robot.axes == ("x", "y", "z"):
        return path
    full = _oriented(robot, path, orientation, path_options.get("rpy", DEFAULT_PLANE_RPY))
    if full is None:
        full = ConstantOrientation(path, tuple(robot.rotation_vector(R0)))
    if robot.axes == ("x", "y", "z", "rx", "ry", "rz"):
        return full
    return SelectAxes(full, robot.rows)


def _oriented(robot, path: Trajectory, orientation: str, rpy) -> Trajectory | None:
    """The pose path of a varying orientation, or None for a fixed one."""
    if isinstance(path, Waypoints):
        if orientation == "tangent":
            raise InputError(
                "orientation",
                orientation,
                "fixed for waypoints (a waypoint file gives its own orientation in "
                "columns qw,qx,qy,qz)",
            )
        if path.quaternions is None:
            return None
        prof = SplineOrientation(path.times, path.quaternions, path.first_row)
        return PosePath(path, prof, robot.R_ref)
    if orientation != "tangent":
        return None
    plane = plane_rotation(rpy)
    straight = np.subtract(path.b, path.a) if isinstance(path, Line3D) else None
    return PosePath(path, TangentOrientation(path, plane, straight), robot.R_ref)
