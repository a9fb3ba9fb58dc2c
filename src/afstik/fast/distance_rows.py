"""The compiled distance rows: a scene's obstacles inside the compiled constrained step.

[`DistanceLimit`][afstik.constraints.distance.DistanceLimit] is the readable form and the
oracle: for every robot sphere ``i`` and obstacle ``o`` closer than ``d_i``, one row

    J_d qdd >= -[xi (d - d_s) / (d_i - d_s) + d_dot] / dt - Jdot_d qd       (m/s^2)

This module computes the same rows in compiled code, from the Pinocchio data the
compiled loops already fill each sample (``computeJointJacobiansTimeVariation``):

* the sphere's centre ``p = R_j c_i + p_j`` (m) from its joint's placement ``oMi[j]``;
* its point Jacobian from the world-frame joint Jacobian ``data.J`` (columns
  ``v_c, w_c``: the spatial velocity at the world origin), ``J_p[:, c] = v_c + w_c x p``
  on the joints that move the sphere;
* its drift ``Jdot_p qd = dJ_v qd + (dJ_w qd) x p + w x pd``, ``w = J_w qd``,
  ``pd = J_p qd`` (the LOCAL_WORLD_ALIGNED frame drift of
  [`afstik.fast.urdf_step`][afstik.fast.urdf_step]);
* the distance, normal ``n`` and curvature ``K`` of
  [`afstik.scene.distance.contacts`][afstik.scene.distance.contacts], branch for branch;
* ``J_d = n^T J_p``, ``d_dot = J_d qd``, ``Jdot_d qd = n . Jdot_p qd + pd^T K pd``;
  rows with ``|J_d| < 1e-9`` are left out, as in the readable limit.

The rows come obstacle by obstacle, spheres in order, as the readable limit stacks
them, so the QP and its records are the same. The smallest distance per obstacle
over the run (every sphere, every sample) is kept in ``dmin``.

``oMi`` is read as one array: Pinocchio keeps its joint placements contiguous, 12
doubles each (the rotation column by column, then the translation).
[`placements_view`][afstik.fast.distance_rows.placements_view] builds that view and
checks it against every ``oMi[j]``; a Pinocchio build laid out otherwise sends the run
to the readable loop ([`afstik.fast.qp_step.unsupported_reason`][afstik.fast.qp_step]).

Units: m, rad, s.
"""

from __future__ import annotations

import math

import numpy as np
from numba.experimental import structref

from afstik.fast.jit import INLINE, compiled
from afstik.fast.urdf_step import _Record

__all__ = [
    "SceneData",
    "scene_data",
    "no_scene",
    "distance_rows",
    "placements_view",
    "records_of",
    "records_to",
]

#: Obstacle codes of `SceneData` ``okind``.
SPHERE, CAPSULE, BOX, HALFSPACE = 0, 1, 2, 3
_KINDS = {"sphere": SPHERE, "capsule": CAPSULE, "box": BOX, "halfspace": HALFSPACE}
#: Doubles per joint placement in Pinocchio's ``oMi`` (rotation, column-major; translation).
_SE3 = 12


@structref.register
class SceneRecordType(_Record):
    """Numba type of `SceneData`."""


class SceneData(structref.StructRefProxy):
    """A scene and the robot's spheres as the compiled step reads them.

    ``place`` (joints, 12): view of Pinocchio's ``oMi``; ``Jw, dJw`` (6, n): views of
    ``data.J`` and ``data.dJ``; ``joint`` (k,): each sphere's joint; ``local`` (k, 3):
    its centre in the joint's frame (m); ``radius`` (k,) (m); ``mask`` (k, n): 1 for the
    joints that move it; ``okind`` (o,): `SPHERE`, `CAPSULE`, `BOX` or `HALFSPACE`;
    ``opar`` (o, 15): sphere centre; capsule ``a, b``; box centre, rotation (row by row)
    and half extents; half-space normal and offset; ``orad`` (o,): the obstacle's radius
    (m); ``pa, pb`` (p,): the self pairs' spheres; ``scal``: ``d_i, d_s, xi``; ``dmin``
    (o + 1,): the smallest distance so far per obstacle and of the self pairs (m);
    ``close``, ``csph``, ``coth`` (o + 1,): the closest pair that had a row, its distance
    (m), its sphere and the self pair's other sphere; ``cen`` (k, 3): the centres (m);
    ``Jp`` (3, n), ``jd`` (n,), ``nk`` (24,): scratch (``n``, ``K rho``, the centre,
    its velocity, a box's local point and nearest point).
    """


_SCENE_FIELDS = (
    "place Jw dJw joint local radius mask okind opar orad pa pb scal dmin close csph coth "
    "Jp jd nk cen"
).split()
structref.define_proxy(SceneData, SceneRecordType, _SCENE_FIELDS)


@compiled({"cache": True})
def _new_scene_record(*fields):
    return SceneData(*fields)


# -- the distance field ------------------------------------------------------------------
@compiled(INLINE)
def _radial(dx, dy, dz, nk):
    """``rho`` of the offset ``(dx, dy, dz)`` from the nearest core point; ``n`` into
    ``nk[0:3]`` and the unscaled ``I - n n^T`` into ``nk[3:12]`` (zero on the core)."""
    rho = math.sqrt(dx * dx + dy * dy + dz * dz)
    if rho < 1e-12:  # on the core: any normal, no curvature (as the readable contacts)
        nk[0] = 0.0
        nk[1] = 0.0
        nk[2] = 1.0
        for i in range(3, 12):
            nk[i] = 0.0
        return rho, False
    nk[0] = dx / rho
    nk[1] = dy / rho
    nk[2] = dz / rho
    for a in range(3):
        for b in range(3):
            nk[3 + 3 * a + b] = (1.0 if a == b else 0.0) - nk[a] * nk[b]
    return rho, True


@compiled(INLINE)
def _slide(nk, ux, uy, uz):
    """Take the sliding direction ``u u^T`` off the curvature in ``nk[3:12]``."""
    u = (ux, uy, uz)
    for a in range(3):
        for b in range(3):
            nk[3 + 3 * a + b] -= u[a] * u[b]


@compiled(INLINE)
def _flat(nk, nx, ny, nz):
    """A constant normal ``n``: no curvature."""
    nk[0] = nx
    nk[1] = ny
    nk[2] = nz
    for i in range(3, 12):
        nk[i] = 0.0


@compiled(INLINE)
def _box(par, px, py, pz, nk):
    """``rho`` from the point to a box (negative inside), ``n`` and ``K rho`` into ``nk``
    (``nk[18:21]``: the point in the box's axes, ``nk[21:24]``: the nearest point)."""
    dx, dy, dz = px - par[0], py - par[1], pz - par[2]
    inside = 0
    for a in range(3):  # local = R^T (p - centre); R's rows are in par[3:12]
        loc = par[3 + a] * dx + par[6 + a] * dy + par[9 + a] * dz
        nk[18 + a] = loc
        if abs(loc) <= par[12 + a]:
            inside += 1
    if inside == 3:  # the nearest face, constant normal
        i = 0
        gap = par[12] - abs(nk[18])
        for a in range(1, 3):
            g = par[12 + a] - abs(nk[18 + a])
            if g < gap:
                gap, i = g, a
        s = 1.0 if nk[18 + i] >= 0 else -1.0
        _flat(nk, s * par[3 + i], s * par[6 + i], s * par[9 + i])
        return -gap
    for r in range(3):  # w = centre + R clip(local)
        acc = par[r]
        for a in range(3):
            acc += par[3 + 3 * r + a] * min(max(nk[18 + a], -par[12 + a]), par[12 + a])
        nk[21 + r] = acc
    rho, curved = _radial(px - nk[21], py - nk[22], pz - nk[23], nk)
    if curved:
        for a in range(3):  # the nearest point slides along the axes the point is within
            if abs(nk[18 + a]) <= par[12 + a]:
                _slide(nk, par[3 + a], par[6 + a], par[9 + a])
    return rho


@compiled(INLINE)
def _capsule(par, px, py, pz, nk):
    """``rho`` from the point to the segment ``a``-``b``, ``n`` and ``K rho`` into ``nk``."""
    ax, ay, az = par[0], par[1], par[2]
    bx, by, bz = par[3] - ax, par[4] - ay, par[5] - az
    ll = bx * bx + by * by + bz * bz
    t = 0.0
    if ll >= 1e-24:
        t = ((px - ax) * bx + (py - ay) * by + (pz - az) * bz) / ll
    tc = min(max(t, 0.0), 1.0)
    rho, curved = _radial(px - ax - tc * bx, py - ay - tc * by, pz - az - tc * bz, nk)
    if curved and 0.0 < t < 1.0:
        s = math.sqrt(ll)
        _slide(nk, bx / s, by / s, bz / s)
    return rho


@compiled(INLINE)
def _contact(kind, par, px, py, pz, nk):
    """``rho`` of the point ``p`` (m) to an obstacle's core; ``n`` and ``K rho`` into ``nk``
    ([`afstik.scene.distance`][afstik.scene.distance], branch for branch)."""
    if kind == SPHERE:
        rho, _ = _radial(px - par[0], py - par[1], pz - par[2], nk)
        return rho
    if kind == CAPSULE:
        return _capsule(par, px, py, pz, nk)
    if kind == BOX:
        return _box(par, px, py, pz, nk)
    rho = par[0] * px + par[1] * py + par[2] * pz - par[3]
    _flat(nk, par[0], par[1], par[2])
    return rho


# -- the rows ----------------------------------------------------------------------------
@compiled(INLINE)
def _centre(pl, c):
    """A sphere's centre (m, world axes) from its joint's placement ``pl``, local centre ``c``."""
    x = pl[0] * c[0] + pl[3] * c[1] + pl[6] * c[2] + pl[9]
    y = pl[1] * c[0] + pl[4] * c[1] + pl[7] * c[2] + pl[10]
    z = pl[2] * c[0] + pl[5] * c[1] + pl[8] * c[2] + pl[11]
    return x, y, z


@compiled(INLINE)
def _add_point(sc, s, p, qd, sign, n):
    """Add ``sign`` times sphere ``s``'s point Jacobian (centre ``p``) into ``sc.Jp`` and its
    velocity ``pd = J_p qd`` into ``sc.nk[15:18]``; returns ``sign Jdot_p qd``.

    ``J_p[:, c] = v_c + w_c x p`` on the joints that move the sphere (``data.J``'s columns
    are spatial velocities at the world origin), and
    ``Jdot_p qd = dJ_v qd + (dJ_w qd) x p + w x pd`` with ``w = J_w qd``.
    """
    Jw, dJw, Jp, mk, v = sc.Jw, sc.dJw, sc.Jp, sc.mask[s], sc.nk[15:18]
    wx = wy = wz = 0.0
    ax = ay = az = 0.0  # dJ_v qd + (dJ_w qd) x p
    vx = vy = vz = 0.0
    for c in range(n):
        m = mk[c]
        ux, uy, uz = Jw[3, c], Jw[4, c], Jw[5, c]
        jx = (Jw[0, c] + (uy * p[2] - uz * p[1])) * m
        jy = (Jw[1, c] + (uz * p[0] - ux * p[2])) * m
        jz = (Jw[2, c] + (ux * p[1] - uy * p[0])) * m
        Jp[0, c] += sign * jx
        Jp[1, c] += sign * jy
        Jp[2, c] += sign * jz
        g = qd[c] * m
        vx += jx * qd[c]
        vy += jy * qd[c]
        vz += jz * qd[c]
        wx += ux * g
        wy += uy * g
        wz += uz * g
        bx, by, bz = dJw[3, c] * g, dJw[4, c] * g, dJw[5, c] * g
        ax += dJw[0, c] * g + (by * p[2] - bz * p[1])
        ay += dJw[1, c] * g + (bz * p[0] - bx * p[2])
        az += dJw[2, c] * g + (bx * p[1] - by * p[0])
    v[0] += sign * vx
    v[1] += sign * vy
    v[2] += sign * vz
    ax += wy * vz - wz * vy
    ay += wz * vx - wx * vz
    az += wx * vy - wy * vx
    return sign * ax, sign * ay, sign * az


@compiled(INLINE)
def _clear(sc, n):
    """Zero ``sc.Jp`` and the velocity slot before a pair's points are added."""
    Jp, nk = sc.Jp, sc.nk
    for c in range(n):
        Jp[0, c] = Jp[1, c] = Jp[2, c] = 0.0
    nk[15] = nk[16] = nk[17] = 0.0


@compiled(INLINE)
def _pair_terms(sc, qd, drift, rho, n):
    """``J_d = n^T J_p`` into ``sc.jd``; returns ``(|J_d|^2, d_dot, Jdot_d qd)`` from ``sc.Jp``,
    the velocity ``pd`` in ``sc.nk[15:18]``, the normal and ``K rho`` in ``sc.nk[0:12]``."""
    Jp, jd, nk = sc.Jp, sc.jd, sc.nk
    size = 0.0
    d_dot = 0.0
    for c in range(n):
        j = nk[0] * Jp[0, c] + nk[1] * Jp[1, c] + nk[2] * Jp[2, c]
        jd[c] = j
        size += j * j
        d_dot += j * qd[c]
    curv = 0.0
    if rho > 0.0:
        for a in range(3):
            for b in range(3):
                curv += nk[15 + a] * nk[3 + 3 * a + b] * nk[15 + b]
        curv /= rho
    return size, d_dot, nk[0] * drift[0] + nk[1] * drift[1] + nk[2] * drift[2] + curv


@compiled(INLINE)
def _put_row(out, row, n, jd, lower, tag):
    """Row ``row`` of the QP: ``jd qdd >= lower``, tagged ``tag``."""
    A, lo, up, klo, khi = out
    for c in range(n):
        A[row - n, c] = jd[c]
    lo[row] = lower
    up[row] = np.inf
    klo[row] = tag
    khi[row] = tag


@compiled(INLINE)
def distance_rows(sc, out, qd, dt, row, tag):
    """The distance rows at the state of the kinematics pass (``qd`` in rad/s, period ``dt`` in
    s) into the QP's memory ``out = (A, lo, up, klo, khi)``, from bound ``row`` on.

    Row ``i`` (``i >= n``) is ``A[i - n]`` with bounds ``lo[i], up[i]`` (``up = inf``),
    tagged ``tag`` (the limit's index) in ``klo, khi``: first the obstacles', then the
    self pairs'. ``sc.dmin`` takes each obstacle's (and the self pairs') smallest
    distance, ``sc.close`` the closest pair with a row. Returns the next free row.
    """
    n = qd.size
    # the record's fields as locals: each field read in a loop costs a reference count
    d_i, d_s, xi = sc.scal[0], sc.scal[1], sc.scal[2]
    place, joint, local, radius, dmin = sc.place, sc.joint, sc.local, sc.radius, sc.dmin
    close, csph, coth, pa, pb = sc.close, sc.csph, sc.coth, sc.pa, sc.pb
    okind, opar, orad, nk, jd, cen = sc.okind, sc.opar, sc.orad, sc.nk, sc.jd, sc.cen
    band = d_i - d_s
    for s in range(joint.size):
        cen[s, 0], cen[s, 1], cen[s, 2] = _centre(place[joint[s]], local[s])
    for o in range(okind.size):
        kind, par, r_o = okind[o], opar[o], orad[o]
        for s in range(joint.size):
            p = cen[s]
            rho = _contact(kind, par, p[0], p[1], p[2], nk)
            d = rho - r_o - radius[s]
            dmin[o] = min(dmin[o], d)
            if not d < d_i:
                continue
            _clear(sc, n)
            drift = _add_point(sc, s, p, qd, 1.0, n)
            size, d_dot, jdot = _pair_terms(sc, qd, drift, rho, n)
            if math.sqrt(size) < 1e-9:  # no joint changes this distance
                continue
            if d < close[o]:
                close[o], csph[o] = d, s
            _put_row(out, row, n, jd, -(xi * (d - d_s) / band + d_dot) / dt - jdot, tag)
            row += 1
    o = okind.size  # the self pairs' slot in dmin, close
    for i in range(pa.size):
        a, b = pa[i], pb[i]
        rho, _ = _radial(cen[a, 0] - cen[b, 0], cen[a, 1] - cen[b, 1], cen[a, 2] - cen[b, 2], nk)
        d = rho - radius[a] - radius[b]
        dmin[o] = min(dmin[o], d)
        if not d < d_i:
            continue
        _clear(sc, n)
        da = _add_point(sc, a, cen[a], qd, 1.0, n)
        db = _add_point(sc, b, cen[b], qd, -1.0, n)
        drift = (da[0] + db[0], da[1] + db[1], da[2] + db[2])
        size, d_dot, jdot = _pair_terms(sc, qd, drift, rho, n)
        if math.sqrt(size) < 1e-9:
            continue
        if d < close[o]:
            close[o], csph[o], coth[o] = d, a, b
        _put_row(out, row, n, jd, -(xi * (d - d_s) / band + d_dot) / dt - jdot, tag)
        row += 1
    return row


# -- building the record -----------------------------------------------------------------
def placements_view(model, data) -> np.ndarray | None:
    """``data.oMi`` as one live (joints, 12) array, or None where Pinocchio lays it out otherwise.

    Each row is one joint's placement: the rotation column by column, then the
    translation (m). The view is checked against every ``oMi[j]``, address and value.
    """
    first = data.oMi[0].rotation
    base = first.ctypes.data
    for j in range(model.njoints):
        R, t = data.oMi[j].rotation, data.oMi[j].translation
        if R.ctypes.data != base + 8 * _SE3 * j or t.ctypes.data != base + 8 * _SE3 * j + 72:
            return None
        if not R.flags["F_CONTIGUOUS"]:
            return None
    view = np.lib.stride_tricks.as_strided(first, shape=(model.njoints, _SE3), strides=(96, 8))
    for j in range(model.njoints):
        M = data.oMi[j]
        if not (np.array_equal(view[j, :9], M.rotation.ravel(order="F"))
                and np.array_equal(view[j, 9:], M.translation)):  # fmt: skip
            return None
    return view


def _obstacle_arrays(scene):
    """``okind, opar, orad`` of `SceneData` for the scene's obstacles."""
    o = len(scene.obstacles)
    kind, par, rad = np.zeros(o, dtype=np.int64), np.zeros((o, 15)), np.zeros(o)
    for i, ob in enumerate(scene.obstacles):
        kind[i] = _KINDS[ob.kind]
        rad[i] = ob.radius
        if ob.kind == "sphere":
            par[i, :3] = ob.centre
        elif ob.kind == "capsule":
            par[i, :3], par[i, 3:6] = ob.a, ob.b
        elif ob.kind == "box":
            par[i, :3], par[i, 3:12], par[i, 12:] = ob.centre, ob.rotation.ravel(), ob.half_extents
        else:
            par[i, :3], par[i, 3] = ob.normal, ob.offset
    return kind, par, rad


def _support(model, joints, n: int) -> np.ndarray:
    """(k, n): 1 where joint column ``c`` moves joint ``joints[s]``."""
    mask = np.zeros((len(joints), n))
    for s, j in enumerate(joints):
        for a in model.supports[int(j)]:
            if a > 0:
                mask[s, model.joints[a].idx_v] = 1.0
    return mask


def records_of(limit) -> tuple:
    """``(dmin, close, csph, coth)`` of `SceneData` from a limit's records so far (one entry per
    name of ``limit.names``: the obstacles, then the self pairs)."""
    names = limit.names
    dmin = np.array([limit.min_distance[k] for k in names], dtype=float)
    close = np.array([limit.closest[k][0] for k in names], dtype=float)
    csph = np.array([limit.closest[k][1] for k in names], dtype=np.int64)
    coth = np.array([limit.closest[k][2] for k in names], dtype=np.int64)
    return dmin, close, csph, coth


def records_to(limit, records) -> None:
    """Write `records_of`'s arrays, as a compiled run left them, back into the limit."""
    dmin, close, csph, coth = records
    limit.reset()
    for o, name in enumerate(limit.names):
        limit.min_distance[name] = float(dmin[o])
        limit.keep_closest(o, float(close[o]), int(csph[o]), int(coth[o]))


def scene_data(limit, model, data, records) -> SceneData:
    """The `SceneData` of a [`DistanceLimit`][afstik.constraints.distance.DistanceLimit] on the
    compiled run's Pinocchio ``model`` and ``data`` (its views: the run must keep ``data``).

    ``records``: `records_of`'s arrays, updated in place by the compiled rows.
    """
    n = model.nv
    place = placements_view(model, data)
    if place is None:  # pragma: no cover - unsupported_reason sends such runs to the readable loop
        raise RuntimeError("this Pinocchio build does not lay out oMi as one array")
    joints = np.array([limit._joints[s] for s in limit._slot], dtype=np.int64)
    pairs = limit.self_pairs
    pa = pairs.a if pairs is not None else np.zeros(0, dtype=np.int64)
    pb = pairs.b if pairs is not None else np.zeros(0, dtype=np.int64)
    k = len(limit.spheres)
    f = np.zeros
    return _new_scene_record(
        place, data.J.reshape(6, n), data.dJ.reshape(6, n), joints,
        np.ascontiguousarray(limit._local, dtype=float), np.array(limit.spheres.radii, dtype=float),
        _support(model, joints, n), *_obstacle_arrays(limit.scene), pa, pb,
        np.array([limit.influence, limit.security, limit.damping]), *records,
        f((3, n)), f(n), f(24), f((k, 3)),
    )  # fmt: skip


def no_scene(n: int) -> SceneData:
    """An empty `SceneData` (no sphere, no obstacle) for runs without a scene."""
    f = np.zeros
    i = np.int64
    return _new_scene_record(
        f((1, _SE3)), f((6, n), order="F"), f((6, n), order="F"), f(0, dtype=i),
        f((0, 3)), f(0), f((0, n)), f(0, dtype=i), f((0, 15)), f(0), f(0, dtype=i),
        f(0, dtype=i), f(3), f(0), f(0), f(0, dtype=i), f(0, dtype=i), f((3, n)), f(n), f(24),
        f((0, 3)),
    )  # fmt: skip
