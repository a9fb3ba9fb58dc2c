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

from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from afstik._extras import require_extra
from afstik.errors import AfstikError, InputError, check_choice, check_positive, check_vector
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
    "FITTED",
    "make_path3d",
    "path_for_robot",
    "follow_path",
    "fit_default_path",
    "FittedPath",
    "LimitHit",
    "PathLimitError",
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
        from afstik.files.table import read_numeric_csv
        from afstik.files.text import read_text

        path = Path(path)
        what = "waypoints: rows of t,x,y,z or " + ",".join(POSE_HEADER)
        first_line = next(line for line in read_text(path, what).splitlines() if line.strip())
        names: tuple[str, ...] | None = None
        if _is_number(first_line.split(",")[0]):
            names = POSE_HEADER if first_line.count(",") == 7 else POSE_HEADER[:4]
        else:
            header = [c.strip().lower() for c in first_line.split(",")]
            if header not in (list(POSE_HEADER), list(POSE_HEADER[:4])):
                raise InputError(
                    "waypoints header", first_line.strip(), "t,x,y,z or " + ",".join(POSE_HEADER)
                )
        table = read_numeric_csv(path, what, names=names, written_by_hand=True)
        data, first = table.data, table.first_line
        ncol = data.shape[1]
        if data.shape[0] < 2:
            raise InputError("waypoints", str(path), f"at least 2 rows of {ncol} numbers")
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
#: The paths [`fit_default_path`][afstik.paths.spatial.fit_default_path] sizes for an unnamed arm.
FITTED = ("figure-eight", "butterfly", "circle", "line")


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


# -- the default path of an arm afstik does not name ------------------------------------
class PathLimitError(AfstikError, ValueError):
    """No default path keeps the arm inside its joint limits (the message names joint and time)."""


class LimitHit(NamedTuple):
    """Where following a path first fails: ``joint`` name, ``kind`` and time ``t`` (s).

    ``kind`` is ``"lower"``, ``"upper"`` (a position limit less ``margin`` of
    the range), ``"velocity"`` (a speed limit times ``speed``) or
    ``"tracking"`` (the task error grew past its bound: out of reach or
    singular).
    """

    joint: str
    kind: str
    t: float


class FittedPath(NamedTuple):
    """The default path chosen by [`fit_default_path`][afstik.paths.spatial.fit_default_path]."""

    path: Trajectory
    size: float  # m, the main dimension given to make_path3d
    rpy: tuple  # rad, the plane's roll, pitch, yaw
    reach: float  # m, radius of the arm's reach sphere


def follow_path(robot, q0, path: Trajectory, t, margin: float = 0.02, speed: float = 0.8):
    """Follow ``path`` at times ``t`` (s, evenly spaced) from rest at ``q0``: None or a `LimitHit`.

    Integrates closed-loop inverse kinematics on the exact model,
    ``qdd = J^+ (xdd_d - Jdot qd + Kd e_dot + Kp e)`` with ``Kp = 400`` 1/s^2,
    ``Kd = 40`` 1/s (semi-implicit Euler at the spacing of ``t``), which is
    what every afstik controller converges to, and reports the first sample
    where a joint comes within ``margin`` (fraction of its range) of a
    position limit, exceeds ``speed`` times its velocity limit, or the task
    error exceeds a quarter of the path's extent.
    """
    t = np.asarray(t, dtype=float)
    x_d, xd_d, xdd_d = path.evaluate(t)
    h = float(t[1] - t[0]) if t.size > 1 else 1e-3
    span = np.where(np.isfinite(robot.upper - robot.lower), robot.upper - robot.lower, 0.0)
    lo, hi = robot.lower + margin * span, robot.upper - margin * span
    vmax = np.where(robot.velocity_limit > 0, speed * robot.velocity_limit, np.inf)
    bound = 0.25 * float(np.ptp(x_d[:, : min(3, x_d.shape[1])], axis=0).max()) + 1e-3
    q, qd = np.array(q0, dtype=float), np.zeros(robot.n_joints)
    m = len(robot.axes)
    for k in range(t.size):
        x, J, Jd = robot.evaluate(q, qd)
        e = robot.task_error(x_d[k], x)
        if np.abs(e).max() > bound:
            return LimitHit("", "tracking", float(t[k]))
        a = xdd_d[k] - Jd @ qd + 40.0 * (xd_d[k] - J @ qd) + 400.0 * e
        qd = qd + h * (J.T @ np.linalg.solve(J @ J.T + 1e-8 * np.eye(m), a))
        q = q + h * qd
        for kind, bad in (("lower", q < lo), ("upper", q > hi), ("velocity", np.abs(qd) > vmax)):
            if bad.any():
                return LimitHit(robot.joint_names[int(np.argmax(bad))], kind, float(t[k]))
    return None


def fit_default_path(
    robot, q0, name: str = "figure-eight", *, period: float | None = None,
    duration: float | None = None, dt: float = 1e-3, halvings: int = 4,
    orientation: str = "fixed",
) -> FittedPath:  # fmt: skip
    """The default path of an arm afstik does not name, sized and placed from its reach and limits.

    The rule: the path starts at the frame's position at ``q0``, with main
    size ``s0 = r / 6`` (m; ``r`` the radius of the arm's reach sphere, so an
    arm of about 1.2 m reach gets the 0.2 m of the Panda and UR5 defaults).
    Two planes are tried: the default vertical plane
    (`DEFAULT_PLANE_RPY`) and the plane of the two directions the frame
    moves most easily at ``q0`` (the two leading left singular vectors of
    the position Jacobian). Each is followed by
    [`follow_path`][afstik.paths.spatial.follow_path] at the run's samples
    (every 4 ms at most) over ``duration`` (default one period); the first
    that keeps every joint 2 % of its range inside its position limits and
    below 80 % of its speed limit is chosen. If neither plane passes, the
    size is halved (up to ``halvings`` times); if still none passes, a
    [`PathLimitError`][afstik.paths.spatial.PathLimitError] names the joint
    and time of the first failure at the smallest size.
    """
    r = float(robot.reach)
    options = (name, period, duration, dt, halvings, orientation)
    key = _fingerprint(robot, q0, options)
    if key in _FITS:  # batches and the tuner build the same run many times
        size, rpy = _FITS[key]
        return FittedPath(path_for_robot(robot, q0, name, orientation, rpy=rpy, size=size,
                                         period=period), size, rpy, r)  # fmt: skip
    J = robot.jacobian(q0)
    rows = [i for i, a in enumerate(robot.axes) if a in ("x", "y", "z")]
    U = np.linalg.svd(J[rows], full_matrices=True)[0] if len(rows) == 3 else np.eye(3)
    easy = np.column_stack([U[:, 0], U[:, 1], np.cross(U[:, 0], U[:, 1])])
    planes = [tuple(DEFAULT_PLANE_RPY), _rpy_of(easy)]
    T = period or 10.0
    step = max(1, int(np.ceil(4e-3 / dt - 1e-9)))
    times = np.arange(0.0, duration or T, dt * step)
    size, hit = r / 6.0, None
    for _ in range(halvings + 1):
        for rpy in planes:
            full = path_for_robot(robot, q0, name, orientation, rpy=rpy, size=size, period=period)
            hit = follow_path(robot, q0, full, times)
            if hit is None:
                if key is not None:
                    _FITS[key] = (size, rpy)
                return FittedPath(full, size, rpy, r)
        size /= 2
    assert hit is not None
    where = {
        "lower": f"joint {hit.joint} comes within 2 % of its lower limit",
        "upper": f"joint {hit.joint} comes within 2 % of its upper limit",
        "velocity": f"joint {hit.joint} passes 80 % of its speed limit",
    }.get(hit.kind, "the frame falls behind the path (out of reach or singular)")
    raise PathLimitError(
        f"no default {name} path fits robot {robot.name}: even at size {2 * size:.3g} m "
        f"{where} at t = {hit.t:.3g} s; give --q0, --size or --plane-rpy"
    )


#: Fitted (size, rpy) by robot and options (see `_fingerprint`).
_FITS: dict[tuple, tuple[float, tuple]] = {}


def _fingerprint(robot, q0, options: tuple) -> tuple | None:
    """What a fit depends on: the URDF, frame, task, limits, start pose; None if unknown."""
    path = getattr(robot, "urdf_path", None)
    if path is None:
        return None
    p, R = robot.placement(q0)
    arrays = (np.asarray(q0, dtype=float), p, R, robot.lower, robot.upper, robot.velocity_limit)
    return (str(path), robot.frame, tuple(robot.axes), tuple(robot.locked_joints), options,
            *(np.asarray(a, dtype=float).tobytes() for a in arrays))  # fmt: skip


def _rpy_of(R) -> tuple:
    """Roll, pitch, yaw (rad) of a rotation ``R = Rz Ry Rx`` (the inverse of `plane_rotation`)."""
    R = np.asarray(R, dtype=float)
    pitch = float(-np.arcsin(np.clip(R[2, 0], -1.0, 1.0)))
    return (float(np.arctan2(R[2, 1], R[2, 2])), pitch, float(np.arctan2(R[1, 0], R[0, 0])))
