"""Signed distance from a robot sphere to an obstacle, with witness points and curvature.

A robot sphere (centre ``p``, radius ``r``, m) and an obstacle whose core is
``C`` grown by ``r_o`` ([`afstik.scene.shapes`][afstik.scene.shapes]) are

    d = rho - r_o - r,     rho = signed distance from p to C (negative inside a box),
    n = (p - w) / rho      (unit normal, from the obstacle towards the sphere),

with ``w`` the point of ``C`` nearest ``p``. The witness points are
``p - r n`` on the sphere and ``w + r_o n`` on the obstacle, so
``d = n . (p_robot - p_obstacle)``.

For a static obstacle and ``p`` moving with velocity ``pd`` (m/s) and
acceleration ``pdd`` (m/s^2),

    d_dot  = n . pd
    d_ddot = n . pdd + pd^T K pd,     K = (I - n n^T - P) / rho

where ``P`` projects on the directions in which ``w`` slides with ``p``
(none at a point or a box's corner, the segment's direction inside a capsule
or along a box edge, the face's plane on a box face or a half-space, where
``K = 0``). ``K`` (1/m) is the curvature of the distance field at ``p``.

Example
-------
>>> import numpy as np
>>> from afstik.scene.shapes import Sphere
>>> c = sphere_distance(np.array([1.0, 0.0, 0.0]), 0.1, Sphere("ball", [0, 0, 0], 0.4))
>>> round(c.distance, 12), c.normal.tolist(), c.witness_robot.tolist()
(0.5, [1.0, 0.0, 0.0], [0.9, 0.0, 0.0])
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from afstik.scene.shapes import Box, Capsule, HalfSpace, Shape, Sphere

__all__ = [
    "Contact",
    "Contacts",
    "sphere_distance",
    "distances",
    "contacts",
    "core_point",
    "radial",
]

_EYE = np.eye(3)
_ZERO = np.zeros((3, 3))


class Contact(NamedTuple):
    """One robot sphere against one obstacle (module docstring); lengths in m."""

    distance: float
    normal: np.ndarray
    witness_robot: np.ndarray
    witness_obstacle: np.ndarray
    curvature: np.ndarray


class _Core(NamedTuple):
    """The nearest point ``w`` of a core, the signed ``rho``, ``n`` and the sliding ``P``."""

    rho: float
    w: np.ndarray
    n: np.ndarray
    P: np.ndarray | None  # None: the normal is constant (K = 0)


def _from_point(p: np.ndarray, w: np.ndarray, P: np.ndarray | None) -> _Core:
    diff = p - w
    rho = float(np.linalg.norm(diff))
    if rho < 1e-12:  # p on the core: any normal; the distance field is not smooth there
        return _Core(0.0, w, np.array([0.0, 0.0, 1.0]), None)
    return _Core(rho, w, diff / rho, _ZERO if P is None else P)


def _segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> _Core:
    ab = b - a
    ll = float(ab @ ab)
    if ll < 1e-24:
        return _from_point(p, a, None)
    t = float((p - a) @ ab) / ll
    if t <= 0.0:
        return _from_point(p, a, None)
    if t >= 1.0:
        return _from_point(p, b, None)
    u = ab / np.sqrt(ll)
    return _from_point(p, a + t * ab, np.outer(u, u))


def _box(p: np.ndarray, box: Box) -> _Core:
    R, h = box.rotation, box.half_extents
    local = R.T @ (p - box.centre)
    inside = np.abs(local) <= h
    if inside.all():  # the nearest face: rho = -(depth), constant normal
        gap = h - np.abs(local)
        i = int(np.argmin(gap))
        sign = 1.0 if local[i] >= 0 else -1.0
        w_local = local.copy()
        w_local[i] = sign * h[i]
        return _Core(-float(gap[i]), box.centre + R @ w_local, sign * R[:, i], None)
    w = box.centre + R @ np.clip(local, -h, h)
    free = R[:, inside]
    return _from_point(p, w, free @ free.T)


def _halfspace(p: np.ndarray, plane: HalfSpace) -> _Core:
    s = float(plane.normal @ p) - plane.offset
    return _Core(s, p - s * plane.normal, plane.normal.copy(), None)


def core_point(p: np.ndarray, shape: Shape) -> _Core:
    """The nearest point of ``shape``'s core to ``p`` (m), as in the module docstring."""
    if isinstance(shape, Sphere):
        return _from_point(p, shape.centre, None)
    if isinstance(shape, Capsule):
        return _segment(p, shape.a, shape.b)
    if isinstance(shape, Box):
        return _box(p, shape)
    if isinstance(shape, HalfSpace):
        return _halfspace(p, shape)
    raise TypeError(f"not an obstacle shape: {shape!r}")


def sphere_distance(p: np.ndarray, radius: float, shape: Shape) -> Contact:
    """The [`Contact`][afstik.scene.distance.Contact] of the sphere ``p`` (m), ``radius`` (m)
    with ``shape``."""
    core = core_point(np.asarray(p, dtype=float), shape)
    n = core.n
    if core.P is None or core.rho <= 0.0:
        K = _ZERO
    else:
        K = (_EYE - np.outer(n, n) - core.P) / core.rho
    return Contact(
        distance=core.rho - shape.radius - radius,
        normal=n,
        witness_robot=p - radius * n,
        witness_obstacle=core.w + shape.radius * n,
        curvature=K,
    )


def distances(points: np.ndarray, radii: np.ndarray, shape: Shape) -> np.ndarray:
    """The signed distances (k,) (m) of spheres ``points`` (k, 3), ``radii`` (k,) to ``shape``:
    [`sphere_distance`][afstik.scene.distance.sphere_distance]'s ``distance``, vectorised."""
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    if isinstance(shape, Sphere):
        rho = np.linalg.norm(P - shape.centre, axis=1)
    elif isinstance(shape, Capsule):
        ab = shape.b - shape.a
        ll = float(ab @ ab)
        t = np.clip((P - shape.a) @ ab / ll, 0.0, 1.0) if ll >= 1e-24 else np.zeros(len(P))
        rho = np.linalg.norm(P - shape.a - t[:, None] * ab, axis=1)
    elif isinstance(shape, Box):
        local = (P - shape.centre) @ shape.rotation
        out = np.abs(local) - shape.half_extents
        rho = np.linalg.norm(np.maximum(out, 0.0), axis=1) + np.minimum(out.max(axis=1), 0.0)
    elif isinstance(shape, HalfSpace):
        rho = P @ shape.normal - shape.offset
    else:
        raise TypeError(f"not an obstacle shape: {shape!r}")
    return rho - shape.radius - np.asarray(radii, dtype=float)


class Contacts(NamedTuple):
    """[`Contact`][afstik.scene.distance.Contact]s of ``k`` spheres with one obstacle, stacked:
    ``distance`` (k,), ``normal`` (k, 3), ``curvature`` (k, 3, 3)."""

    distance: np.ndarray
    normal: np.ndarray
    curvature: np.ndarray


def radial(diff: np.ndarray, slide: np.ndarray | None = None):
    """``rho, n, K`` of points at offsets ``diff`` (k, 3) from their nearest core points;
    ``slide`` (k, 3, 3) the projections ``P`` (none: zero)."""
    rho = np.linalg.norm(diff, axis=1)
    on = rho < 1e-12
    safe = np.where(on, 1.0, rho)
    n = np.where(on[:, None], np.array([0.0, 0.0, 1.0]), diff / safe[:, None])
    K = _EYE - n[:, :, None] * n[:, None, :]
    if slide is not None:
        K = K - slide
    K = np.where(on[:, None, None], 0.0, K / safe[:, None, None])
    return rho, n, K


def _box_contacts(P: np.ndarray, box: Box):
    R, h = box.rotation, box.half_extents
    local = (P - box.centre) @ R
    inside = np.abs(local) <= h
    free = inside.astype(float)  # the axes along which the nearest point slides
    w = box.centre + np.clip(local, -h, h) @ R.T
    slide = np.einsum("ia,ka,ja->kij", R, free, R)
    rho, n, K = radial(P - w, slide)
    deep = inside.all(axis=1)
    if deep.any():  # inside: the nearest face, constant normal
        gap = h - np.abs(local[deep])
        i = np.argmin(gap, axis=1)
        sign = np.where(local[deep, i] >= 0, 1.0, -1.0)
        rho[deep] = -gap[np.arange(len(i)), i]
        n[deep] = sign[:, None] * R[:, i].T
        K[deep] = 0.0
    return rho, n, K


def contacts(points: np.ndarray, radii: np.ndarray, shape: Shape) -> Contacts:
    """Distances, normals and curvatures of spheres ``points`` (k, 3) (m), ``radii`` (k,) (m)
    with ``shape``: [`sphere_distance`][afstik.scene.distance.sphere_distance], vectorised."""
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    if isinstance(shape, Sphere):
        rho, n, K = radial(P - shape.centre)
    elif isinstance(shape, Capsule):
        ab = shape.b - shape.a
        ll = float(ab @ ab)
        t = (P - shape.a) @ ab / ll if ll >= 1e-24 else np.zeros(len(P))
        interior = (t > 0.0) & (t < 1.0)
        u = ab / np.sqrt(ll) if ll >= 1e-24 else np.zeros(3)
        slide = interior[:, None, None] * np.outer(u, u)[None]
        rho, n, K = radial(P - shape.a - np.clip(t, 0.0, 1.0)[:, None] * ab, slide)
    elif isinstance(shape, Box):
        rho, n, K = _box_contacts(P, shape)
    elif isinstance(shape, HalfSpace):
        rho = P @ shape.normal - shape.offset
        n, K = np.tile(shape.normal, (len(P), 1)), np.zeros((len(P), 3, 3))
    else:
        raise TypeError(f"not an obstacle shape: {shape!r}")
    return Contacts(rho - shape.radius - np.asarray(radii, dtype=float), n, K)
