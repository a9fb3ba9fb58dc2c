"""Sphere-to-obstacle distances against coal (hpp-fcl), their rates against finite differences."""

import doctest

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from afstik.scene import distance as dist_mod
from afstik.scene.distance import distances, sphere_distance
from afstik.scene.shapes import Box, Capsule, HalfSpace, Sphere

coal = pytest.importorskip("coal")


def test_docstring_examples():
    failures, attempted = doctest.testmod(dist_mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert failures == 0 and attempted > 0


def _obstacle(kind: str, rng) -> object:
    if kind == "sphere":
        return Sphere("o", rng.uniform(-0.3, 0.3, 3), rng.uniform(0.02, 0.2))
    if kind == "capsule":
        a = rng.uniform(-0.3, 0.3, 3)
        return Capsule("o", a, a + rng.uniform(-0.4, 0.4, 3), rng.uniform(0.02, 0.2))
    if kind == "box":
        return Box("o", rng.uniform(-0.3, 0.3, 3), rng.uniform(0.05, 0.3, 3), rng.uniform(-3, 3, 3))
    return HalfSpace("o", rng.normal(size=3), rng.uniform(-0.2, 0.2))


def _coal_shape(ob):
    """The obstacle as a coal geometry and its placement."""
    T = coal.Transform3s()
    if isinstance(ob, Sphere):
        T.setTranslation(ob.centre)
        return coal.Sphere(ob.radius), T
    if isinstance(ob, Capsule):
        axis = ob.b - ob.a
        length = float(np.linalg.norm(axis))
        z = axis / length
        x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
        x /= np.linalg.norm(x)
        T.setRotation(np.column_stack([x, np.cross(z, x), z]))
        T.setTranslation(0.5 * (ob.a + ob.b))
        return coal.Capsule(ob.radius, length), T
    if isinstance(ob, Box):
        T.setRotation(ob.rotation)
        T.setTranslation(ob.centre)
        return coal.Box(*(2.0 * ob.half_extents)), T
    return coal.Halfspace(ob.normal, ob.offset), T


def _coal(p, r, ob):
    shape, T = _coal_shape(ob)
    Tp = coal.Transform3s()
    Tp.setTranslation(p)
    res = coal.DistanceResult()
    d = coal.distance(coal.Sphere(r), Tp, shape, T, coal.DistanceRequest(), res)
    return d, res.getNearestPoint1(), res.getNearestPoint2()


KINDS = ["sphere", "capsule", "box", "halfspace"]


@pytest.mark.parametrize("kind", KINDS)
def test_distance_and_witness_points_equal_coal(kind):
    rng = np.random.default_rng(KINDS.index(kind))
    checked = 0
    while checked < 300:
        ob = _obstacle(kind, rng)
        p, r = rng.uniform(-1.0, 1.0, 3), rng.uniform(0.01, 0.1)
        c = sphere_distance(p, r, ob)
        if c.distance < 1e-3:  # separated: the witness points are unique
            continue
        d, w1, w2 = _coal(p, r, ob)
        assert c.distance == pytest.approx(d, abs=1e-9)
        np.testing.assert_allclose(c.witness_robot, w1, atol=1e-9)
        np.testing.assert_allclose(c.witness_obstacle, w2, atol=1e-9)
        assert c.distance == pytest.approx(c.normal @ (c.witness_robot - c.witness_obstacle))
        checked += 1


@pytest.mark.parametrize("kind", ["sphere", "box", "halfspace"])
def test_penetration_depth_equals_coal(kind):
    rng = np.random.default_rng(10 + KINDS.index(kind))
    checked = 0
    while checked < 200:
        ob = _obstacle(kind, rng)
        p, r = rng.uniform(-0.4, 0.4, 3), rng.uniform(0.01, 0.1)
        c = sphere_distance(p, r, ob)
        if not -0.05 < c.distance < -1e-3:
            continue
        assert c.distance == pytest.approx(_coal(p, r, ob)[0], abs=1e-9)
        checked += 1


@pytest.mark.parametrize("kind", KINDS)
def test_vectorised_distances_equal_the_pairwise_ones(kind):
    rng = np.random.default_rng(20 + KINDS.index(kind))
    for _ in range(20):
        ob = _obstacle(kind, rng)
        P, radii = rng.uniform(-0.6, 0.6, (50, 3)), rng.uniform(0.01, 0.1, 50)
        pair = [sphere_distance(p, r, ob).distance for p, r in zip(P, radii, strict=True)]
        np.testing.assert_allclose(distances(P, radii, ob), pair, atol=1e-12)


vectors = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).map(np.array)


@settings(max_examples=300, deadline=None)
@given(kind=st.sampled_from(KINDS), seed=st.integers(0, 2**31), v=vectors, a=vectors)
def test_rate_and_curvature_equal_finite_differences(kind, seed, v, a):
    # along p(t) = p + v t + a t^2/2: d_dot = n.v, d_ddot = n.a + v^T K v
    rng = np.random.default_rng(seed)
    ob, p, r = _obstacle(kind, rng), rng.uniform(-0.8, 0.8, 3), 0.05
    h = 1e-4
    at = [sphere_distance(p + v * t + 0.5 * a * t * t, r, ob) for t in (-h, 0.0, h)]
    c, d = at[1], [x.distance for x in at]
    dd = [x.normal @ a + (v + a * t) @ x.curvature @ (v + a * t)
          for x, t in zip(at, (-h, 0.0, h), strict=True)]  # fmt: skip
    kink = abs(d[2] - 2 * d[1] + d[0]) > 1e-5  # a box's medial surface: d is not C1
    crossing = abs(dd[2] - dd[0]) > 0.05 * (1.0 + abs(dd[1]))  # a face/edge/corner region
    if abs(c.distance) < 1e-3 or kink or crossing:
        return  # touching, or where d is not C2
    # the differences' own errors, hv^2 d3/6 and h^2 d4/12, from dd's differences
    jerk, snap = (dd[2] - dd[0]) / (2 * h), (dd[2] - 2 * dd[1] + dd[0]) / h**2
    hv = 1e-5
    dv = [sphere_distance(p + v * t + 0.5 * a * t * t, r, ob).distance for t in (-hv, hv)]
    rate = (dv[1] - dv[0]) / (2 * hv)
    assert c.normal @ v == pytest.approx(rate, abs=1e-8 + hv**2 * abs(jerk) / 3)
    second = (d[2] - 2 * d[1] + d[0]) / h**2
    assert dd[1] == pytest.approx(second, abs=2e-5 + h**2 * abs(snap) / 6)


@pytest.mark.parametrize("kind", KINDS)
def test_stacked_contacts_equal_the_pairwise_ones(kind):
    from afstik.scene.distance import contacts

    rng = np.random.default_rng(30 + KINDS.index(kind))
    for _ in range(20):
        ob = _obstacle(kind, rng)
        P, radii = rng.uniform(-0.6, 0.6, (50, 3)), rng.uniform(0.01, 0.1, 50)
        P[0] = getattr(ob, "centre", P[0])  # a centre on the core: any normal, no curvature
        got = contacts(P, radii, ob)
        for i, (p, r) in enumerate(zip(P, radii, strict=True)):
            c = sphere_distance(p, r, ob)
            assert got.distance[i] == pytest.approx(c.distance, abs=1e-12)
            np.testing.assert_allclose(got.normal[i], c.normal, atol=1e-12)
            np.testing.assert_allclose(got.curvature[i], c.curvature, atol=1e-9)
