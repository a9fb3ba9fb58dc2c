"""The scene in MuJoCo: geoms where the obstacles are, and no arm contact when the rows act."""

from pathlib import Path

import numpy as np
import pytest

from afstik.scene import Box, Capsule, HalfSpace, Scene, Sphere, read_scene
from afstik.scene.distance import sphere_distance

mujoco = pytest.importorskip("mujoco")
pytest.importorskip("pinocchio")

POLE = Path(__file__).parents[2] / "examples/scenes/pole.toml"


def test_each_obstacle_geom_is_where_the_obstacle_is():
    # MuJoCo's distance from a probe sphere to each geom equals afstik's to the obstacle
    from afstik.scene.mujoco import _add_geom

    obstacles = [
        Sphere("ball", [0.4, 0.2, 0.5], 0.05),
        Capsule("pole", [0.3, -0.3, 0.0], [0.5, -0.2, 0.9], 0.04),
        Box("crate", [0.5, 0.0, 0.15], [0.1, 0.15, 0.08], [0.1, -0.2, 0.4]),
        HalfSpace("wall", [-1.0, 0.2, 0.1], -0.7),
    ]
    rng = np.random.default_rng(3)
    for _ in range(20):
        p = rng.uniform(-0.2, 1.0, 3)
        spec = mujoco.MjSpec()
        for ob in obstacles:
            _add_geom(spec.worldbody, ob)
        probe = spec.worldbody.add_geom()
        probe.type, probe.pos, probe.size = mujoco.mjtGeom.mjGEOM_SPHERE, p, [0.02, 0, 0]
        model = spec.compile()
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        for i, ob in enumerate(obstacles):
            mine = sphere_distance(p, 0.02, ob).distance
            if mine <= 1e-3:
                continue
            theirs = mujoco.mj_geomDistance(model, data, len(obstacles), i, 10.0, None)
            assert theirs == pytest.approx(mine, abs=1e-6), ob.name


def test_mujoco_sees_no_arm_contact_with_the_rows_and_contacts_without():
    from afstik import make_controller, simulate
    from afstik.constraints import ConstrainedStep, DistanceLimit
    from afstik.kinematics.urdf import load_robot
    from afstik.paths.spatial import path_for_robot
    from afstik.scene.mujoco import arm_contacts

    panda = load_robot("panda")
    scene = read_scene(POLE)
    path = path_for_robot(panda, panda.q_ref, "figure-eight")
    contacts = {}
    for name, extra in (("without", []), ("with", [DistanceLimit(panda, scene)])):
        ctrl = make_controller("cik", panda, inverse=ConstrainedStep(extra=extra))
        res = simulate(ctrl, path, panda.q_ref, duration=2.5, backend="python")
        contacts[name] = arm_contacts(panda, scene, res.q)
    assert (contacts["without"] > 0).sum() > 100  # the hand's meshes go through the pole
    assert contacts["with"].sum() == 0


def test_the_obstacles_do_not_collide_with_each_other_or_the_arm_with_itself():
    from afstik.kinematics.urdf import load_robot
    from afstik.scene.mujoco import arm_contacts

    panda = load_robot("panda")
    far = Scene([Sphere("a", [2.0, 2.0, 2.0], 0.3), Sphere("b", [2.0, 2.0, 2.2], 0.3)])
    assert arm_contacts(panda, far, panda.q_ref[None, :]).tolist() == [0]


def test_every_srdf_exemption_is_an_exclusion_of_the_self_collision_model():
    # the hand is fused into link 7 by MuJoCo's import unless an exclusion names it
    from afstik.kinematics.urdf import load_robot
    from afstik.scene.mujoco import self_collision_model
    from afstik.scene.pairs import default_srdf, srdf_exemptions

    panda = load_robot("panda")
    model = self_collision_model(panda)
    bodies = {model.body(i).name for i in range(model.nbody)}
    exempt = srdf_exemptions(default_srdf(panda))
    assert "panda_hand" in bodies and model.nexclude == len(exempt) == 35
    assert all(pair <= bodies for pair in exempt)
