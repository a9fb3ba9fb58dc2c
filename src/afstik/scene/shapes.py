"""Obstacle shapes: spheres, capsules, boxes and half-spaces, in world axes.

Every length is in metres, every point in the world frame of the robot's
base (the frame Pinocchio's kinematics and MuJoCo's model share). A shape is
a *core* (a point, a segment, a box or a plane) grown by a radius ``r >= 0``:

| shape | core | radius |
|---|---|---|
| `Sphere` | the point ``centre`` | ``radius`` |
| `Capsule` | the segment ``a``-``b`` | ``radius`` |
| `Box` | the solid box ``centre``, ``rotation`` (columns: the box's axes), ``half_extents`` | 0 |
| `HalfSpace` | ``{x : normal . x <= offset}`` (solid below the plane) | 0 |

A table whose top is the plane ``z = 0`` is ``HalfSpace("table", [0, 0, 1], 0.0)``.
Each constructor checks its values and raises
[`InputError`][afstik.errors.InputError] naming the obstacle and the field.

Example
-------
>>> Sphere("ball", [0.5, 0.0, 0.3], 0.05)
Sphere('ball', centre=[0.5, 0.0, 0.3], radius=0.05)
>>> HalfSpace("table", [0.0, 0.0, 2.0], 0.0).normal.tolist()   # normalised
[0.0, 0.0, 1.0]
"""

from __future__ import annotations

import numpy as np

from afstik.errors import InputError

__all__ = ["Shape", "Sphere", "Capsule", "Box", "HalfSpace", "SHAPES", "rpy_rotation"]


def _point(field: str, value) -> np.ndarray:
    """Three finite numbers (m)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(field, value, "three finite numbers (m)") from None
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise InputError(field, value, "three finite numbers (m)")
    return arr


def _length(field: str, value, positive: bool = True) -> float:
    """One finite length (m), > 0 (or >= 0 when not ``positive``)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = float("nan")
    if isinstance(value, bool) or not np.isfinite(v) or v < 0 or (positive and v == 0):
        raise InputError(field, value, f"a finite length {'>' if positive else '>='} 0 (m)")
    return v


def rpy_rotation(rpy) -> np.ndarray:
    """The rotation ``Rz(yaw) Ry(pitch) Rx(roll)`` (URDF's ``rpy``, rad) as a 3 x 3 matrix."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


class Shape:
    """A named obstacle: a core grown by ``radius`` (m); see the module docstring."""

    kind = "shape"
    name: str
    radius: float = 0.0

    def _named(self, name) -> str:
        if not isinstance(name, str) or not name.strip():
            raise InputError("name", name, "a non-empty string")
        self.name = name
        return f"obstacle {name!r}: "

    def describe(self) -> dict:
        """The obstacle as plain values (the scene file's table)."""
        raise NotImplementedError


class Sphere(Shape):
    """A ball of ``radius`` (m, > 0) about ``centre`` (m)."""

    kind = "sphere"

    def __init__(self, name: str, centre, radius: float):
        at = self._named(name)
        self.centre = _point(at + "centre", centre)
        self.radius = _length(at + "radius", radius)

    def describe(self) -> dict:
        return {"shape": self.kind, "centre": self.centre.tolist(), "radius": self.radius}

    def __repr__(self) -> str:
        return f"Sphere({self.name!r}, centre={self.centre.tolist()}, radius={self.radius})"


class Capsule(Shape):
    """The points within ``radius`` (m, > 0) of the segment ``a``-``b`` (m; ``a == b``: a ball)."""

    kind = "capsule"

    def __init__(self, name: str, a, b, radius: float):
        at = self._named(name)
        self.a = _point(at + "a", a)
        self.b = _point(at + "b", b)
        self.radius = _length(at + "radius", radius)

    def describe(self) -> dict:
        return {
            "shape": self.kind,
            "a": self.a.tolist(),
            "b": self.b.tolist(),
            "radius": self.radius,
        }

    def __repr__(self) -> str:
        return f"Capsule({self.name!r}, a={self.a.tolist()}, b={self.b.tolist()}, r={self.radius})"


class Box(Shape):
    """A solid box: ``centre`` (m), ``half_extents`` (m, each > 0), axes ``rpy`` (rad).

    ``rotation`` (3 x 3) has the box's axes as columns, in world axes.
    """

    kind = "box"

    def __init__(self, name: str, centre, half_extents, rpy=(0.0, 0.0, 0.0)):
        at = self._named(name)
        self.centre = _point(at + "centre", centre)
        self.half_extents = _point(at + "half_extents", half_extents)
        if np.any(self.half_extents <= 0):
            raise InputError(at + "half_extents", half_extents, "three finite lengths > 0 (m)")
        try:
            rpy_arr = np.asarray(rpy, dtype=float)
        except (TypeError, ValueError):
            rpy_arr = np.full(1, np.nan)
        if rpy_arr.shape != (3,) or not np.all(np.isfinite(rpy_arr)):
            raise InputError(at + "rpy", rpy, "three finite angles (rad): roll, pitch, yaw")
        self.rpy = rpy_arr
        self.rotation = rpy_rotation(rpy_arr)

    def describe(self) -> dict:
        return {
            "shape": self.kind,
            "centre": self.centre.tolist(),
            "half_extents": self.half_extents.tolist(),
            "rpy": self.rpy.tolist(),
        }

    def __repr__(self) -> str:
        return (
            f"Box({self.name!r}, centre={self.centre.tolist()}, half={self.half_extents.tolist()})"
        )


class HalfSpace(Shape):
    """The solid ``normal . x <= offset`` (``normal`` normalised, ``offset`` in m)."""

    kind = "halfspace"

    def __init__(self, name: str, normal, offset: float = 0.0):
        at = self._named(name)
        n = _point(at + "normal", normal)
        size = float(np.linalg.norm(n))
        if size < 1e-12:
            raise InputError(at + "normal", normal, "a non-zero vector (the free side's direction)")
        self.normal = n / size
        try:
            off = float(offset)
        except (TypeError, ValueError):
            off = float("nan")
        if isinstance(offset, bool) or not np.isfinite(off):
            raise InputError(at + "offset", offset, "a finite distance (m)")
        self.offset = off / size

    def describe(self) -> dict:
        return {"shape": self.kind, "normal": self.normal.tolist(), "offset": self.offset}

    def __repr__(self) -> str:
        return f"HalfSpace({self.name!r}, normal={self.normal.tolist()}, offset={self.offset})"


#: The shapes a scene file may name, by their ``shape`` key.
SHAPES: dict[str, type[Shape]] = {
    "sphere": Sphere,
    "capsule": Capsule,
    "box": Box,
    "halfspace": HalfSpace,
}
