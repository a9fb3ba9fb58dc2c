"""Desired task-space paths with analytic position, velocity and acceleration.

Each trajectory maps sample times ``t`` (s, any shape ``(N,)``) to arrays of
shape ``(N, dim)``: ``x_d`` (m or rad), ``xd_d`` (per s) and ``xdd_d``
(per s^2). Planar paths have ``dim = 2``; [`WithOrientation`][afstik.paths.planar.WithOrientation]
appends a task angle ``phi_d`` for pose tasks such as the paper's three-link arm.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from afstik.errors import (
    InputError,
    UnreachablePathError,
    check_choice,
    check_finite,
    check_positive,
)

__all__ = [
    "Trajectory",
    "FigureEight",
    "Butterfly",
    "ButterflyPrinted",
    "Circle",
    "Rose",
    "WithOrientation",
    "TRAJECTORIES",
    "make_trajectory",
    "check_reachable",
]


class Trajectory(ABC):
    """A desired task-space path ``x_d(t)`` with analytic derivatives."""

    #: Identifier used in results and on the command line.
    name: str = "trajectory"
    #: Number of task coordinates.
    dim: int = 2

    @property
    def period(self) -> float:
        """Natural duration (s): one whole period of the path (nan if it has none)."""
        return float("nan")

    @abstractmethod
    def evaluate(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return ``(x_d, xd_d, xdd_d)`` at the times ``t`` (s, shape ``(N,)``).

        Each has shape ``(N, dim)``: position (m; rad for an orientation
        coordinate), velocity (per s) and acceleration (per s^2).
        """

    def __call__(self, t):
        return self.evaluate(t)


@dataclass(frozen=True)
class FigureEight(Trajectory):
    """Figure-eight of eq. (18): ``x = ax sin(wx t)``, ``y = ay sin(wy t)``.

    The paper's values: ``ax = 0.4`` m, ``ay = 1.5`` m, ``wx = 0.05 pi`` rad/s,
    ``wy = 0.025 pi`` rad/s, so x repeats every 40 s and y every 80 s. The
    path passes through the base ``(0, 0)`` at t = 0, 40 and 80 s.

    >>> import numpy as np
    >>> x, xd, xdd = FigureEight().evaluate(np.array([20.0]))
    >>> np.round(x, 6)
    array([[0. , 1.5]])
    """

    ax: float = 0.4
    ay: float = 1.5
    wx: float = 0.05 * np.pi
    wy: float = 0.025 * np.pi
    name: str = "figure-eight"

    @property
    def period(self) -> float:
        # One whole figure: the slower axis' period (80 s for the paper's values,
        # where wx is an integer multiple of wy).
        return float(2 * np.pi / min(self.wx, self.wy))

    def evaluate(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=float).reshape(-1)
        sx, cx = np.sin(self.wx * t), np.cos(self.wx * t)
        sy, cy = np.sin(self.wy * t), np.cos(self.wy * t)
        x = np.stack([self.ax * sx, self.ay * sy], axis=1)
        v = np.stack([self.ax * self.wx * cx, self.ay * self.wy * cy], axis=1)
        a = np.stack([-self.ax * self.wx**2 * sx, -self.ay * self.wy**2 * sy], axis=1)
        return x, v, a


def _fay(t):
    """Fay's butterfly radius ``B(t) = e^cos t - 2 cos 4t - sin^5(t/12)`` and derivatives."""
    c, s = np.cos(t), np.sin(t)
    u = t / 12.0
    su, cu = np.sin(u), np.cos(u)
    ec = np.exp(c)
    b = ec - 2 * np.cos(4 * t) - su**5
    b1 = -s * ec + 8 * np.sin(4 * t) - 5 * su**4 * cu / 12.0
    b2 = (s**2 - c) * ec + 32 * np.cos(4 * t) - (20 * su**3 * cu**2 - 5 * su**5) / 144.0
    return b, b1, b2


@dataclass(frozen=True)
class Butterfly(Trajectory):
    """Fay's butterfly, scaled: the intended form of eq. (23).

    ``x = sx cos(t) B(t) + cx`` and ``y = sy sin(t) B(t) + cy`` with
    ``B(t) = e^cos(t) - 2 cos(4t) - sin^5(t/12)``; defaults ``sx = 0.1`` m,
    ``sy = 0.2`` m, ``cx = cy = 1`` m. One period is ``12 pi`` s. See the
    README for why the printed eq. (23) is read this way.
    """

    sx: float = 0.1
    sy: float = 0.2
    cx: float = 1.0
    cy: float = 1.0
    name: str = "butterfly"

    @property
    def period(self) -> float:
        return 12 * np.pi

    def evaluate(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=float).reshape(-1)
        b, b1, b2 = _fay(t)
        c, s = np.cos(t), np.sin(t)
        x = np.stack([self.sx * c * b + self.cx, self.sy * s * b + self.cy], axis=1)
        v = np.stack([self.sx * (-s * b + c * b1), self.sy * (c * b + s * b1)], axis=1)
        a = np.stack(
            [
                self.sx * (-c * b - 2 * s * b1 + c * b2),
                self.sy * (-s * b + 2 * c * b1 + s * b2),
            ],
            axis=1,
        )
        return x, v, a


@dataclass(frozen=True)
class ButterflyPrinted(Trajectory):
    """Eq. (23) exactly as printed, kept to show why it cannot be used.

    ``x = 0.1 cos t e^cos t - 2 cos 4t - sin^5(t/12) + 1`` and
    ``y = 0.2 sin t e^cos t - 2 cos 4t - sin^5(t/12) + 1``. It leaves the
    three-link arm's reach, so runs on it are refused by
    [`check_reachable`][afstik.paths.planar.check_reachable].
    """

    name: str = "butterfly-printed"

    @property
    def period(self) -> float:
        return 12 * np.pi

    def evaluate(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=float).reshape(-1)
        c, s = np.cos(t), np.sin(t)
        ec = np.exp(c)
        u = t / 12.0
        su, cu = np.sin(u), np.cos(u)
        common = -2 * np.cos(4 * t) - su**5 + 1
        common1 = 8 * np.sin(4 * t) - 5 * su**4 * cu / 12.0
        common2 = 32 * np.cos(4 * t) - (20 * su**3 * cu**2 - 5 * su**5) / 144.0
        # f = cos t e^cos t and g = sin t e^cos t, with their derivatives.
        f, g = c * ec, s * ec
        f1 = (-s - c * s) * ec
        g1 = (c - s * s) * ec
        f2 = (-c - (c * c - s * s)) * ec + (-s - c * s) * (-s) * ec
        g2 = (-s - 2 * s * c) * ec + (c - s * s) * (-s) * ec
        x = np.stack([0.1 * f + common, 0.2 * g + common], axis=1)
        v = np.stack([0.1 * f1 + common1, 0.2 * g1 + common1], axis=1)
        a = np.stack([0.1 * f2 + common2, 0.2 * g2 + common2], axis=1)
        return x, v, a


def _check_turning(radius, omega, phase) -> None:
    """A circle's or a rose's size ``radius`` (m) and rate ``omega`` (rad/s) positive, phase
    (rad) finite."""
    check_positive("radius", radius)
    check_positive("omega", omega)
    check_finite("phase", phase)


@dataclass(frozen=True)
class Circle(Trajectory):
    """Circle ``c + r [cos(w t + p0), sin(w t + p0)]``; lengths in m, ``w`` in rad/s.

    Defaults: centre ``(1.0, 0.5)`` m, radius 0.4 m, period 20 s.
    """

    cx: float = 1.0
    cy: float = 0.5
    radius: float = 0.4
    omega: float = 2 * np.pi / 20.0
    phase: float = 0.0
    name: str = "circle"

    def __post_init__(self):
        _check_turning(self.radius, self.omega, self.phase)

    @property
    def period(self) -> float:
        return float(2 * np.pi / self.omega)

    def evaluate(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=float).reshape(-1)
        th = self.omega * t + self.phase
        c, s = np.cos(th), np.sin(th)
        r, w = self.radius, self.omega
        x = np.stack([self.cx + r * c, self.cy + r * s], axis=1)
        v = np.stack([-r * w * s, r * w * c], axis=1)
        a = np.stack([-r * w * w * c, -r * w * w * s], axis=1)
        return x, v, a


@dataclass(frozen=True)
class Rose(Trajectory):
    """Rose curve (rhodonea) ``c + radius cos(k th) [cos th, sin th]``, ``th = w t + p0``.

    With ``c = (cx, cy)`` (m), the petals' length ``radius`` (m), ``k = petals``
    (a positive integer), ``w = omega`` (rad/s) and ``p0 = phase`` (rad):

        x_d = cx + r cos(k th) cos th          y_d = cy + r cos(k th) sin th
        dx/dth   = -r (k sin(k th) cos th + cos(k th) sin th)
        dy/dth   =  r (cos(k th) cos th - k sin(k th) sin th)
        d2x/dth2 = -r ((k^2 + 1) cos(k th) cos th - 2 k sin(k th) sin th)
        d2y/dth2 = -r ((k^2 + 1) cos(k th) sin th + 2 k sin(k th) cos th)

    and ``xd_d = w dx/dth``, ``xdd_d = w^2 d2x/dth2``: smooth (C-infinity) in
    t. The curve has ``2 k`` petals for an even ``k`` (closed after ``th = 2
    pi``) and ``k`` for an odd one (closed after ``pi``); it passes through the
    centre between petals, where it turns fastest. Defaults: centre ``(1.0,
    0.5)`` m, petals 0.4 m long, ``k = 2`` (four petals), one figure in 20 s.

    Example: at ``t = 0`` the path is at the tip of a petal, ``c + (r, 0)``,
    moving along ``+y`` at ``r w``:

    >>> import numpy as np
    >>> x, xd, xdd = Rose(omega=1.0).evaluate(np.array([0.0]))
    >>> [(np.round(a, 6) + 0.0).tolist() for a in (x, xd, xdd)]
    [[[1.4, 0.5]], [[0.0, 0.4]], [[-2.0, 0.0]]]
    """

    cx: float = 1.0
    cy: float = 0.5
    radius: float = 0.4
    petals: int = 2
    omega: float = 2 * np.pi / 20.0
    phase: float = 0.0
    name: str = "rose"

    def __post_init__(self):
        _check_turning(self.radius, self.omega, self.phase)
        k = self.petals
        if isinstance(k, bool) or not float(k).is_integer() or k < 1:
            raise InputError("petals", k, "a positive integer (k of r = radius cos(k th))")

    @property
    def period(self) -> float:
        # th runs over 2 pi for an even k, pi for an odd one, to close the curve
        return float((np.pi if int(self.petals) % 2 else 2 * np.pi) / self.omega)

    def evaluate(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=float).reshape(-1)
        k, r, w = float(self.petals), self.radius, self.omega
        th = w * t + self.phase
        c, s = np.cos(th), np.sin(th)
        ck, sk = np.cos(k * th), np.sin(k * th)
        x = np.stack([self.cx + r * ck * c, self.cy + r * ck * s], axis=1)
        v = np.stack([-r * w * (k * sk * c + ck * s), r * w * (ck * c - k * sk * s)], axis=1)
        k2 = k * k + 1.0
        a = np.stack(
            [
                -r * w * w * (k2 * ck * c - 2 * k * sk * s),
                -r * w * w * (k2 * ck * s + 2 * k * sk * c),
            ],
            axis=1,
        )
        return x, v, a


@dataclass(frozen=True)
class WithOrientation(Trajectory):
    """Append a constant task angle ``phi_d`` (rad) to a planar path.

    The paper does not give ``phi_d`` for the three-link arm; afstik holds it
    at ``phi_d = 0`` rad, the angle at ``q(0)``, by default.
    """

    path: Trajectory = None  # type: ignore[assignment]
    phi: float = 0.0

    def __post_init__(self):
        check_finite("phi", self.phi)

    @property
    def name(self) -> str:  # type: ignore[override]
        return self.path.name

    @property
    def dim(self) -> int:  # type: ignore[override]
        return self.path.dim + 1

    @property
    def period(self) -> float:
        return self.path.period

    def evaluate(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        x, v, a = self.path.evaluate(t)
        n = x.shape[0]
        return (
            np.column_stack([x, np.full(n, float(self.phi))]),
            np.column_stack([v, np.zeros(n)]),
            np.column_stack([a, np.zeros(n)]),
        )


TRAJECTORIES = {
    "figure-eight": FigureEight,
    "butterfly": Butterfly,
    "butterfly-printed": ButterflyPrinted,
    "circle": Circle,
    "rose": Rose,
}


def make_trajectory(name: str, dim: int = 2, phi: float = 0.0) -> Trajectory:
    """Build a named trajectory for a task of ``dim`` axes (2 or 3)."""
    check_choice("trajectory", name, TRAJECTORIES)
    traj = TRAJECTORIES[name]()
    if dim == 3:
        return WithOrientation(traj, phi=phi)
    return traj


def check_reachable(kinematics, trajectory: Trajectory, t: np.ndarray, x_d=None) -> None:
    """Raise [`UnreachablePathError`][afstik.errors.UnreachablePathError] at the first sample
    outside the workspace.

    ``x_d``: the path already sampled at ``t``, to save evaluating it again.
    """
    if x_d is None:
        x_d, _, _ = trajectory.evaluate(t)
    if x_d.shape[1] != kinematics.n_axes:
        raise InputError(
            "trajectory",
            trajectory.name,
            f"a path with {kinematics.n_axes} task axes for {kinematics.name}, not {x_d.shape[1]}",
        )
    if not np.all(np.isfinite(x_d)):
        k = int(np.argmin(np.all(np.isfinite(x_d), axis=1)))
        raise UnreachablePathError(trajectory.name, t[k], x_d[k], "the path is not finite there")
    ok, reason = kinematics.reachable(x_d)
    if not np.all(ok):
        k = int(np.argmin(ok))
        _, reason = kinematics.reachable(x_d[k : k + 1])
        raise UnreachablePathError(trajectory.name, t[k], x_d[k], reason)
