"""The peers on a scene: mink's CollisionAvoidanceLimit and pink's SelfCollisionBarrier on
every shape, and each peer with its limit keeping farther from an obstacle in the hand's
path than without."""

from pathlib import Path

import numpy as np
import pytest

from afstik.errors import InputError
from afstik.scene import Box, Capsule, HalfSpace, Scene, Sphere, read_scene

pytest.importorskip("mink")
pytest.importorskip("pink")
mujoco = pytest.importorskip("mujoco")

POLE = Path(__file__).parents[2] / "examples/scenes/pole.toml"
SHAPES = [
    Sphere("ball", [0.4, 0.2, 0.5], 0.05),
    Capsule("pole", [0.3, -0.3, 0.0], [0.5, -0.2, 0.9], 0.04),
    Box("crate", [0.5, 0.0, 0.15], [0.1, 0.15, 0.08], [0.1, -0.2, 0.4]),
    HalfSpace("table", [0.0, 0.0, 1.0], -0.1),
]


@pytest.fixture(scope="module")
def panda():
    from afstik.kinematics.urdf import load_robot

    return load_robot("panda")


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: type(s).__name__)
def test_mink_limit_is_built_for_each_shape(panda, shape):
    from afstik.constraints.distance import INFLUENCE, SECURITY
    from afstik.peers import make_peer
    from afstik.scene.mujoco import OBSTACLE_PREFIX

    peer = make_peer("mink", panda, scene=Scene([shape]))
    lim, m = peer._collision, peer.mj_model
    assert (lim.minimum_distance_from_collisions, lim.collision_detection_distance) == (
        SECURITY, INFLUENCE)  # fmt: skip
    ob = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, OBSTACLE_PREFIX + shape.name)
    assert ob >= 0 and lim.geom_id_pairs  # every pair is one arm geom and the obstacle
    assert all(ob in pair and m.geom_bodyid[sum(pair) - ob] > 0 for pair in lim.geom_id_pairs)
    peer.start(panda.q_ref)
    v = peer.velocity(panda.fk(panda.q_ref)[:3], 1e-3)  # the limit is in mink's QP
    assert np.all(np.isfinite(v)) and len(peer.limits) == 2


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: type(s).__name__)
def test_pink_barrier_is_built_for_each_shape(panda, shape):

    from afstik.constraints.distance import SECURITY
    from afstik.peers import make_peer
    from afstik.scene.distance import sphere_distance

    peer = make_peer("pink", panda, scene=Scene([shape]))
    peer.start(panda.q_ref)
    gm = peer.config.collision_model
    ob = gm.getGeometryId(f"obstacle_{shape.name}")
    assert ob < gm.ngeoms and len(gm.collisionPairs) > 0
    assert all(ob in (p.first, p.second) for p in gm.collisionPairs)
    (barrier,) = peer.barriers
    assert barrier.d_min == SECURITY and barrier.dim == len(gm.collisionPairs)
    from afstik.peers.pink_scene import _placed

    geometry, placement = _placed(shape)
    import coal

    p = np.array([0.45, 0.05, 0.3])
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    d = coal.distance(geometry, coal.Transform3s(placement.rotation, placement.translation),
                      coal.Sphere(0.02), coal.Transform3s(np.eye(3), p), req, res)  # fmt: skip
    assert abs(d - sphere_distance(p, 0.02, shape).distance) < 1e-6
    v = peer.velocity(panda.fk(panda.q_ref)[:3], 1e-3)  # the barrier is in pink's QP
    assert np.all(np.isfinite(v))


def test_bad_safety_distances_are_refused(panda):
    from afstik.peers.mink_ik import MinkIK

    with pytest.raises(InputError, match="influence"):
        MinkIK(panda, scene=read_scene(POLE), security=0.05, influence=0.03)
    with pytest.raises(InputError, match="collision_gain"):
        MinkIK(panda, scene=read_scene(POLE), collision_gain=1.5)


def _min_distance(peer, panda, scene, with_scene: bool) -> float:
    from afstik.constraints import DistanceLimit
    from afstik.paths.spatial import path_for_robot
    from afstik.peers import make_peer
    from afstik.plants.mujoco import MujocoPlant
    from afstik.sim.limits import JointLimits
    from afstik.sim.simulator import simulate

    res = simulate(
        make_peer(peer, panda, scene=scene if with_scene else None),
        path_for_robot(panda, panda.q_ref, "figure-eight"), panda.q_ref, dt=1e-3,
        duration=DURATION, backend="python", plant=MujocoPlant(panda),
        limits=JointLimits.from_robot(panda, "enforce"),
    )  # fmt: skip
    lim = DistanceLimit(panda, scene)
    for q in res.q:
        lim.terms(q, np.zeros(panda.n_joints))
    return lim.min_distance["pole"]


DURATION = 2.5  # s: the hand reaches the pole on the default figure-eight


@pytest.mark.parametrize("peer", ["mink", "pink"])
def test_the_peer_keeps_clear_of_the_pole_with_its_limit(panda, peer):
    scene = read_scene(POLE)
    free = _min_distance(peer, panda, scene, False)
    kept = _min_distance(peer, panda, scene, True)
    assert free < 0.0  # without the limit the arm's spheres cut into the pole
    assert kept > free + 0.01


def test_pink_refuses_a_scene_on_another_robot_in_one_line():
    from afstik.kinematics.urdf import load_robot
    from afstik.peers import make_peer

    with pytest.raises(InputError) as e:
        make_peer("pink", load_robot("ur5"), scene=read_scene(POLE))
    assert "pole" in str(e.value) and "ur5" in str(e.value) and "\n" not in str(e.value)
