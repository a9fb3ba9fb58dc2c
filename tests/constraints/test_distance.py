"""Distance rows: J_d and Jdot_d qd against finite differences, and the arm kept clear on a run."""

import doctest

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from afstik.constraints import ConstrainedStep
from afstik.constraints import distance as distance_mod
from afstik.constraints.distance import BREACH, SECURITY, DistanceLimit
from afstik.errors import InputError
from afstik.scene import Box, Capsule, HalfSpace, Scene, Sphere

pytest.importorskip("pinocchio")


@pytest.fixture(scope="module")
def panda():
    from afstik.kinematics.urdf import load_robot

    return load_robot("panda")


#: One obstacle of each kind around the Panda's workspace.
SCENE = Scene(
    [
        Sphere("ball", [0.4, 0.2, 0.5], 0.05),
        Capsule("pole", [0.3, -0.3, 0.0], [0.5, -0.2, 0.9], 0.04),
        Box("crate", [0.5, 0.0, 0.15], [0.1, 0.15, 0.08], [0.1, -0.2, 0.4]),
        HalfSpace("wall", [-1.0, 0.2, 0.1], -0.7),
    ]
)


def test_docstring_examples():
    failures, attempted = doctest.testmod(distance_mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert failures == 0 and attempted > 0


def _key(r):
    return r.sphere, r.obstacle, r.other


def _distances(lim, q):
    """Every pair's distance at ``q``, by (sphere, obstacle, other sphere)."""
    return {_key(r): r.distance for r in lim.pairs(q, np.zeros(lim.n_joints))}


joint = st.floats(-1.0, 1.0)
seven = st.lists(joint, min_size=7, max_size=7).map(np.array)


@settings(max_examples=40, deadline=None)
@given(u=seven, qd=seven, qdd=seven)
def test_jd_and_jdot_qd_equal_finite_differences(panda, u, qd, qdd):
    # along q(t) = q + qd t + qdd t^2/2: d_dot = J_d qd, d_ddot = J_d qdd + Jdot_d qd
    lo, hi = panda.lower, panda.upper
    q = lo + (hi - lo) * (0.5 + 0.45 * u)
    # every obstacle pair and every self pair (the robot's own spheres against each other)
    lim = DistanceLimit(panda, SCENE, influence=10.0, security=0.0, self_collision=True)
    rows = {_key(r): r for r in lim.pairs(q, qd)}
    assert len(rows) == len(lim.spheres) * len(SCENE) + len(lim.self_pairs)
    h, hv = 1e-4, 1e-5
    at = [lim.pairs(q + qd * t + 0.5 * qdd * t * t, qd + qdd * t) for t in (-h, 0.0, h)]
    d = [{_key(x): x for x in pairs} for pairs in at]
    dv = [_distances(lim, q + qd * t + 0.5 * qdd * t * t) for t in (-hv, hv)]
    checked = 0
    for key, r in rows.items():
        dist = [x[key].distance for x in d]
        acc = [x[key].J_d @ qdd + x[key].jdot_qd for x in d]
        kink = abs(dist[2] - 2 * dist[1] + dist[0]) > 1e-5  # a box's medial surface
        crossing = abs(acc[2] - acc[0]) > 0.05 * (1.0 + abs(acc[1]))  # a face/edge region
        if kink or crossing or abs(r.distance) < 1e-3:
            continue  # where the distance is not C2, or touching
        # the differences' own errors, hv^2 d3/6 and h^2 d4/12, from acc's differences
        jerk, snap = (acc[2] - acc[0]) / (2 * h), (acc[2] - 2 * acc[1] + acc[0]) / h**2
        rate = (dv[1][key] - dv[0][key]) / (2 * hv)
        assert r.d_dot == pytest.approx(rate, abs=1e-8 + hv**2 * abs(jerk) / 3)
        second = (dist[2] - 2 * dist[1] + dist[0]) / h**2
        assert acc[1] == pytest.approx(second, abs=2e-5 + h**2 * abs(snap) / 6)
        checked += 1
    assert checked > 0.9 * len(rows)


def test_rows_are_the_velocity_damper(panda):
    lim = DistanceLimit(panda, Scene([Sphere("ball", [0.307, 0.0, 0.36], 0.05)]))
    q, qd, dt = panda.q_ref, np.linspace(-0.2, 0.2, 7), 1e-3
    pairs = [p for p in lim.pairs(q, qd) if np.linalg.norm(p.J_d) >= 1e-9]
    rows = lim.rows(q, qd, dt)
    assert len(pairs) == len(rows.lower) > 0 and np.all(np.isinf(rows.upper))
    for p, g, low in zip(pairs, rows.G, rows.lower, strict=True):
        # a qdd on the row's bound gives d_dot(t + dt) = -xi (d - d_s) / (d_i - d_s)
        x = g * (low - 0.0) / (g @ g)
        d_dot_next = p.d_dot + dt * (g @ x + p.jdot_qd)
        assert d_dot_next == pytest.approx(-0.5 * (p.distance - 0.02) / (0.10 - 0.02), abs=1e-9)


@pytest.mark.parametrize(
    ("params", "field"),
    [
        ({"influence": 0.01, "security": 0.02}, "influence"),
        ({"security": -0.1}, "security"),
        ({"damping": 0.0}, "damping"),
        ({"damping": float("nan")}, "damping"),
    ],
)
def test_bad_parameters_are_refused(panda, params, field):
    with pytest.raises(InputError, match=f"^{field}: "):
        DistanceLimit(panda, SCENE, **params)


def test_the_arm_keeps_clear_of_a_ball_it_would_hit_and_still_tracks(panda):
    from afstik import make_controller, simulate
    from afstik.paths.spatial import path_for_robot

    path = path_for_robot(panda, panda.q_ref, "figure-eight")
    scene = Scene([Sphere("ball", [0.2655, 0.2483, 0.6165], 0.03)])  # in the hand's way at 1.9 s
    runs, probe = {}, DistanceLimit(panda, scene)
    for name, extra in (("without", []), ("with", [DistanceLimit(panda, scene)])):
        ctrl = make_controller("cik", panda, inverse=ConstrainedStep(extra=extra))
        res = simulate(ctrl, path, panda.q_ref, duration=2.5, backend="python")
        probe.reset()
        for q in res.q:
            probe.pairs(q, np.zeros(7))
        runs[name] = (res, probe.min_distance["ball"])
    assert runs["without"][1] < -0.05  # the hand goes through the ball
    res, d_min = runs["with"]
    assert SECURITY - 2e-3 < d_min < SECURITY + 0.01
    assert res.constraints["active_steps"]["distance"] > 100
    assert res.constraints["solver_failures"] == 0
    described = res.constraints["limits"][-1]
    assert described["kind"] == "distance"
    assert described["min_distance"]["ball"] == pytest.approx(d_min, abs=1e-3)
    assert np.abs(res.e[500:]).max() < 1e-3  # m: the spare joints dodge, the hand tracks


def test_stacked_terms_equal_the_frame_jacobian_of_each_sphere(panda):
    # J_p from the joint Jacobian and the lever r equals Pinocchio's frame Jacobian at the centre
    lim = DistanceLimit(panda, SCENE, influence=10.0, security=0.0)
    rng = np.random.default_rng(5)
    for _ in range(10):
        q = rng.uniform(panda.lower, panda.upper)
        qd = rng.uniform(-1.0, 1.0, 7)
        P = (lim.terms(q, qd), lim.centres())
        for a in range(len(P[0].distance)):
            i, o = int(P[0].sphere[a]), int(P[0].obstacle[a])
            one = lim._pair(i, o, P[1][i], qd)
            np.testing.assert_allclose(P[0].J_d[a], one.J_d, atol=1e-12)
            assert P[0].jdot_qd[a] == pytest.approx(one.jdot_qd, abs=1e-10)
            assert P[0].distance[a] == pytest.approx(one.distance, abs=1e-12)


def test_auto_runs_distance_rows_on_the_compiled_loop(panda):
    # the compiled rows (afstik.fast.distance_rows) are checked against these in tests/fast
    from afstik import make_controller, simulate
    from afstik.paths.spatial import path_for_robot

    lim = DistanceLimit(panda, Scene([Sphere("ball", [0.3, 0.0, 0.2], 0.05)]))
    ctrl = make_controller("cik", panda, inverse=ConstrainedStep(extra=[lim]))
    path = path_for_robot(panda, panda.q_ref, "figure-eight")
    res = simulate(ctrl, path, panda.q_ref, duration=0.01, backend="auto")
    assert res.meta["backend"] == "fast"
    assert res.constraints["limits"][-1]["min_distance"]["ball"] < np.inf


def _through(panda, ball, duration, backend="python"):
    from afstik import make_controller, simulate
    from afstik.paths.spatial import path_for_robot

    step = ConstrainedStep(extra=[DistanceLimit(panda, ball)])
    ctrl = make_controller("cik", panda, inverse=step)
    path = path_for_robot(panda, panda.q_ref, "figure-eight")
    return simulate(ctrl, path, panda.q_ref, duration=duration, backend=backend)


def test_a_path_through_an_obstacle_is_held_off_it_and_the_reason_names_the_obstacle(panda):
    from afstik.sim.result import DEGRADED_ERROR

    # a ball of 4 cm about the path's point at 3 s: the hand cannot follow the path through it
    ball = Scene([Sphere("ball", [0.30687, 0.19021, 0.43985], 0.04)])
    res = _through(panda, ball, 4.0, backend="fast")
    closest = res.constraints["limits"][-1]["closest"]["ball"]
    assert closest["distance"] > BREACH * SECURITY  # kept clear: no collision
    assert res.status == "degraded"
    assert res.reason.startswith("RMS") and f"beyond {DEGRADED_ERROR:g}" in res.reason
    assert "held off it by a distance row" in res.reason and "obstacle 'ball'" in res.reason
    assert "not kept" not in res.reason


def test_a_pair_that_starts_inside_an_obstacle_is_a_breach(panda):
    # a 12 cm ball that link 6's spheres start 1.2 mm deep in: the rows push them out, but the
    # pair was not kept at d_s
    ball = Scene([Sphere("ball", [0.2655, 0.2483, 0.6165], 0.12)])
    res = _through(panda, ball, 0.3, backend="fast")
    assert res.status == "degraded"
    why = "obstacle 'ball' not kept at 20 mm: the sphere on panda_link6 came to -1.2 mm"
    assert res.reason == why
    lim = DistanceLimit(panda, ball)
    assert lim.breach() == "" and lim.closest_pair() == ""  # nothing recorded yet


def test_self_collision_rows_keep_the_hand_off_the_arm(panda):
    from afstik import make_controller, simulate
    from afstik.paths.spatial import Line3D

    pytest.importorskip("mujoco")
    from afstik.scene.mujoco import self_contacts

    # the hand pulled into the arm's own column (the target is unreachable clear)
    path = Line3D(a=(0.30687, 0.0, 0.48688), b=(0.0, 0.05, 0.3), line_period=6.0)
    out = {}
    for rows in (False, True):
        lim = DistanceLimit(panda, Scene([]), self_collision=True)
        ctrl = make_controller("cik", panda, inverse=ConstrainedStep(extra=[lim] if rows else []))
        res = simulate(ctrl, path, panda.q_ref, duration=3.0, backend="fast")
        probe = DistanceLimit(panda, Scene([]), self_collision=True)
        for q in res.q[::5]:
            probe.terms(q, np.zeros(7))
        out[rows] = (res, probe.min_distance["self"])
    # without the rows the spheres overlap and MuJoCo's meshes touch; with them, neither
    assert out[False][1] < 0 and self_contacts(panda, out[False][0].q).sum() > 100
    assert not self_contacts(panda, out[True][0].q).any()
    res, d_min = out[True]
    assert SECURITY - 2e-3 < d_min and res.constraints["active_steps"]["distance"] > 500
    closest = res.constraints["limits"][-1]["closest"]["self"]
    assert closest["frame"] in ("panda_link1", "panda_link2") and "other_frame" in closest
    assert res.constraints["limits"][-1]["self_pairs"] == 285
