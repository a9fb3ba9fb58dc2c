"""The compiled distance rows equal the readable `DistanceLimit`: field, rows and whole runs."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from afstik import make_controller, simulate
from afstik.constraints import ConstrainedStep, DistanceLimit
from afstik.errors import InputError
from afstik.scene import Box, Capsule, HalfSpace, Scene, Sphere
from afstik.scene.body import RobotSpheres
from afstik.scene.distance import contacts

pin = pytest.importorskip("pinocchio")
pytest.importorskip("daqp")

from afstik.fast import distance_rows as dr  # noqa: E402
from afstik.fast.qp_step import unsupported_reason  # noqa: E402

#: One obstacle of each kind around the Panda's workspace, some in the figure-eight's way.
SCENE = Scene(
    [
        Sphere("ball", [0.2655, 0.2483, 0.6165], 0.03),
        Capsule("pole", [0.3, -0.3, 0.0], [0.5, -0.2, 0.9], 0.04),
        Box("crate", [0.45, -0.2, 0.35], [0.05, 0.05, 0.1], [0.1, 0.2, 0.3]),
        HalfSpace("table", [0.0, 0.0, 1.0], 0.0),
    ]
)


@pytest.fixture(scope="module")
def panda():
    from afstik.kinematics.urdf import load_robot
    from afstik.paths.spatial import path_for_robot

    robot = load_robot("panda")
    return robot, path_for_robot(robot, robot.q_ref, "figure-eight")


def _field(ob, p):
    """The compiled distance, normal and curvature of the point ``p`` (m) to ``ob``."""
    kind, par, rad = dr._obstacle_arrays(Scene([ob]))
    nk = np.zeros(24)
    rho = dr._contact(kind[0], par[0], p[0], p[1], p[2], nk)
    K = nk[3:12].reshape(3, 3) / rho if rho > 0 else np.zeros((3, 3))
    return rho - rad[0], nk[:3].copy(), K


point = st.lists(st.floats(-0.6, 0.6), min_size=3, max_size=3).map(np.array)
OBSTACLES = [
    Sphere("s", [0.1, -0.05, 0.2], 0.15),
    Capsule("c", [-0.2, 0.1, 0.0], [0.3, -0.1, 0.25], 0.05),
    Capsule("point", [0.1, 0.1, 0.1], [0.1, 0.1, 0.1], 0.05),  # a = b: a ball
    Box("b", [0.05, 0.0, 0.1], [0.2, 0.1, 0.15], [0.3, -0.5, 1.1]),
    HalfSpace("h", [0.2, -1.0, 0.4], 0.05),
]


@settings(max_examples=60, deadline=None)
@given(p=point)
def test_the_compiled_field_is_the_readable_one_for_every_shape(p):
    for ob in OBSTACLES:
        c = contacts(p[None], np.zeros(1), ob)
        d, n, K = _field(ob, p)
        assert d == pytest.approx(c.distance[0], abs=1e-12), ob
        np.testing.assert_allclose(n, c.normal[0], atol=1e-12)
        np.testing.assert_allclose(K, c.curvature[0], atol=1e-9)


def test_the_field_on_its_branches():
    # a point inside the box, on a capsule's core, in a capsule's interior and past its end
    box, cap = OBSTACLES[3], OBSTACLES[1]
    for ob, p in ((box, box.centre + 0.01), (cap, cap.a), (cap, 0.5 * (cap.a + cap.b) + 0.1),
                  (cap, cap.b + (cap.b - cap.a))):  # fmt: skip
        c = contacts(p[None], np.zeros(1), ob)
        d, n, K = _field(ob, p)
        assert d == pytest.approx(c.distance[0], abs=1e-12)
        np.testing.assert_allclose(n, c.normal[0], atol=1e-12)
        np.testing.assert_allclose(K, c.curvature[0], atol=1e-9)


def _compiled_rows(lim, robot, q, qd, dt):
    """The rows of `distance_rows` at ``(q, qd)``: ``(G, lower, dmin)``."""
    model = robot.model
    data = model.createData()
    pin.computeJointJacobiansTimeVariation(model, data, q, qd)
    records = dr.records_of(lim)
    sc = dr.scene_data(lim, model, data, records)
    r = len(lim.spheres) * len(lim.scene) + len(lim.self_pairs or ())
    n = robot.n_joints
    A, lo, up = np.zeros((r, n)), np.zeros(n + r), np.zeros(n + r)
    klo, khi = np.zeros(n + r, dtype=np.int64), np.zeros(n + r, dtype=np.int64)
    end = dr.distance_rows(sc, (A, lo, up, klo, khi), qd, dt, n, 3)
    assert np.all(klo[n:end] == 3) and np.all(np.isinf(up[n:end]))
    dmin, close, csph, coth = records
    return A[: end - n], lo[n:end], dmin, list(zip(close, csph, coth, strict=True))


@settings(max_examples=30, deadline=None)
@given(u=st.lists(st.floats(-1.0, 1.0), min_size=14, max_size=14).map(np.array))
def test_the_compiled_rows_are_the_readable_rows(panda, u):
    robot, _ = panda
    q = robot.lower + (robot.upper - robot.lower) * (0.5 + 0.45 * u[:7])
    qd = 2.0 * u[7:]
    lim = DistanceLimit(robot, SCENE, influence=0.3, self_collision=True)  # wide: many rows
    rows = lim.rows(q, qd, 1e-3)
    G, lower, dmin, closest = _compiled_rows(lim, robot, q, qd, 1e-3)
    assert G.shape == rows.G.shape
    np.testing.assert_allclose(G, rows.G, atol=1e-12)
    np.testing.assert_allclose(lower, rows.lower, rtol=1e-10, atol=1e-8)
    np.testing.assert_allclose(dmin, [lim.min_distance[o] for o in lim.names], atol=1e-12)
    for (d, s, o), name in zip(closest, lim.names, strict=True):
        assert (s, o) == lim.closest[name][1:]
        assert d == pytest.approx(lim.closest[name][0], abs=1e-12)


def test_the_placements_view_is_pinocchios_oMi(panda):
    robot, _ = panda
    data = robot.model.createData()
    view = dr.placements_view(robot.model, data)
    q = robot.q_ref + 0.3
    pin.forwardKinematics(robot.model, data, q)  # the view is live: no copy after the call
    for j in range(robot.model.njoints):
        np.testing.assert_array_equal(view[j, :9], data.oMi[j].rotation.ravel(order="F"))
        np.testing.assert_array_equal(view[j, 9:], data.oMi[j].translation)


def _pair(robot, path, scene, plant=None, method="cik", self_collision=False, **kw):
    out = []
    for backend in ("python", "fast"):
        step = ConstrainedStep(extra=[DistanceLimit(robot, scene, self_collision=self_collision)])
        ctrl = make_controller(method, robot, inverse=step)
        res = simulate(ctrl, path, robot.q_ref, plant=plant() if plant else None,
                       backend=backend, **kw)  # fmt: skip
        assert res.meta["backend"] == backend
        out.append(res)
    return out


def _same(a, b):
    for key in ("q", "qd", "e", "e_dot"):
        assert np.abs(getattr(a, key) - getattr(b, key)).max() < 1e-9, key
    ca, cb = a.constraints, b.constraints
    for key in ("steps", "held_steps", "active_steps", "active_rows", "solver_failures"):
        assert ca[key] == cb[key], key
    da, db = ca["limits"][-1]["min_distance"], cb["limits"][-1]["min_distance"]
    assert da.keys() == db.keys()
    for k in da:
        assert da[k] == pytest.approx(db[k], abs=1e-9), k
    pa, pb = ca["limits"][-1]["closest"], cb["limits"][-1]["closest"]
    for k in pa:
        assert (pa[k] is None) == (pb[k] is None), k
        if pa[k] is not None:
            assert pa[k]["frame"] == pb[k]["frame"], k
            assert pa[k]["distance"] == pytest.approx(pb[k]["distance"], abs=1e-9), k
    assert a.status == b.status and a.reason == b.reason


@pytest.mark.parametrize(("method", "self_collision"), [("cik", True), ("rrbsi-afstik", False)])
def test_a_run_among_obstacles_on_the_kinematic_panda_equals_readable(
    panda, method, self_collision
):
    robot, path = panda
    slow, fast = _pair(robot, path, SCENE, method=method, self_collision=self_collision,
                       duration=2.5)  # fmt: skip
    _same(slow, fast)
    assert fast.constraints["active_steps"]["distance"] > 100  # the ball is in the hand's way
    assert fast.constraints["limits"][-1]["min_distance"]["ball"] > 0.015


def test_a_run_among_obstacles_on_the_mujoco_panda_equals_readable(panda):
    pytest.importorskip("mujoco")
    from afstik.plants.mujoco import MujocoPlant

    robot, path = panda
    slow, fast = _pair(robot, path, SCENE, plant=lambda: MujocoPlant(robot), self_collision=True,
                       duration=2.5)  # fmt: skip
    _same(slow, fast)
    assert fast.constraints["active_steps"]["distance"] > 100


def test_what_has_no_compiled_form_says_why(panda):
    from afstik.kinematics.urdf import load_robot
    from afstik.sim.uncertainty import Uncertainty

    robot, _ = panda
    ur5 = load_robot("ur5")
    ball = Scene([Sphere("ball", [0.3, 0.0, 0.2], 0.05)])

    def reason(model, *limits):
        return unsupported_reason(
            make_controller("cik", model, inverse=ConstrainedStep(extra=list(limits)))
        )

    assert reason(robot, DistanceLimit(robot, ball)) == ""
    hand = RobotSpheres([ur5.model.frames[ur5.frame_id].name], [[0.0, 0.0, 0.0]], [0.05])
    assert "robot other than the controller's" in reason(robot, DistanceLimit(ur5, ball, hand))
    assert "more than one distance limit" in reason(
        robot, DistanceLimit(robot, ball), DistanceLimit(robot, ball)
    )
    offset = Uncertainty(joint_offsets=np.full(7, 0.01)).miscalibrated(robot)
    assert "joint offsets" in reason(offset, DistanceLimit(robot, ball))
    ctrl = make_controller(
        "cik", offset, inverse=ConstrainedStep(extra=[DistanceLimit(robot, ball)])
    )
    with pytest.raises(InputError, match="joint offsets has no compiled form"):
        simulate(ctrl, panda[1], robot.q_ref, duration=0.01, backend="fast")
