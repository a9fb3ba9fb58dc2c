"""The robot's spheres: they cover the URDF's collision primitives, within the stated excess."""

import doctest

import numpy as np
import pytest

from afstik.scene import body as body_mod
from afstik.scene.body import DEFAULT_EXCESS, RobotSpheres, cylinder_spheres, panda_spheres

pin = pytest.importorskip("pinocchio")


def test_docstring_examples():
    failures, attempted = doctest.testmod(body_mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert failures == 0 and attempted > 0


@pytest.mark.parametrize(("radius", "length"), [(0.09, 0.283), (0.015, 0.03), (0.05, 0.15)])
def test_cylinder_cover_holds_every_point_within_the_excess(radius, length):
    offsets, R = cylinder_spheres(radius, length)
    assert R - radius <= DEFAULT_EXCESS + 1e-15
    rng = np.random.default_rng(0)
    z = rng.uniform(-length / 2, length / 2, 5000)
    phi, rho = rng.uniform(0, 2 * np.pi, 5000), radius * np.sqrt(rng.uniform(0, 1, 5000))
    pts = np.column_stack([rho * np.cos(phi), rho * np.sin(phi), z])
    centres = np.column_stack([np.zeros((len(offsets), 2)), offsets])
    gap = np.linalg.norm(pts[:, None] - centres[None], axis=2).min(axis=1)
    assert gap.max() <= R + 1e-12
    # one sphere fewer would leave the cylinder's mid-slab uncovered or exceed the excess
    s = length / (len(offsets) - 2) if len(offsets) > 2 else np.inf
    assert np.hypot(radius, s / 2) - radius > DEFAULT_EXCESS or len(offsets) == 2


@pytest.fixture(scope="module")
def panda():
    from afstik.kinematics.urdf import load_robot

    return load_robot("panda")


def _primitive_points(panda, rng):
    """Points inside every collision primitive of panda_collision.urdf, world frame, with the
    link frame they move with."""
    from afstik.kinematics.urdf import example_robot_data_root

    path = example_robot_data_root() / "panda_description/urdf/panda_collision.urdf"
    geom = pin.buildGeomFromUrdf(panda.model, str(path), pin.GeometryType.COLLISION)
    data = panda.model.createData()
    pin.framesForwardKinematics(panda.model, data, panda.q_ref)
    gdata = geom.createData()
    pin.updateGeometryPlacements(panda.model, data, geom, gdata)
    for ob, M in zip(geom.geometryObjects, gdata.oMg, strict=True):
        if ob.parentJoint == 0:
            continue
        g, n = ob.geometry, 400
        u = rng.normal(size=(n, 3))
        u /= np.linalg.norm(u, axis=1)[:, None]
        if type(g).__name__ == "Sphere":
            local = u * g.radius * rng.uniform(0, 1, (n, 1)) ** (1 / 3)
        else:
            phi, rho = rng.uniform(0, 2 * np.pi, n), g.radius * np.sqrt(rng.uniform(0, 1, n))
            z = rng.uniform(-g.halfLength, g.halfLength, n)
            local = np.column_stack([rho * np.cos(phi), rho * np.sin(phi), z])
        yield panda.model.frames[ob.parentFrame].name, local @ M.rotation.T + M.translation


def test_panda_spheres_cover_every_moving_collision_primitive(panda):
    spheres = panda_spheres(panda)
    assert isinstance(spheres, RobotSpheres) and len(spheres) == 43
    data = panda.model.createData()
    pin.framesForwardKinematics(panda.model, data, panda.q_ref)
    world = np.array(
        [
            data.oMf[panda.model.getFrameId(f)].act(c)
            for f, c in zip(spheres.frames, spheres.centres, strict=True)
        ]
    )
    rng = np.random.default_rng(1)
    for frame, pts in _primitive_points(panda, rng):
        mine = np.array([f == frame for f in spheres.frames])
        gap = np.linalg.norm(pts[:, None] - world[mine][None], axis=2) - spheres.radii[mine]
        assert gap.min(axis=1).max() <= 1e-12, frame


URDF = """<robot name="two">
  <link name="base"/>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.2"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><geometry><mesh filename="package://nowhere/arm.stl"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"""


def test_from_urdf_takes_the_primitives_and_never_opens_a_mesh(tmp_path):
    path = tmp_path / "two.urdf"
    path.write_text(URDF)
    model = pin.buildModelFromUrdf(str(path))
    spheres = RobotSpheres.from_urdf(model, path)  # the mesh's file does not exist
    assert spheres.frames == ("arm",) and spheres.radii.tolist() == [0.05]
    assert spheres.centres.tolist() == [[0.0, 0.0, 0.2]]


def test_a_robot_without_collision_primitives_is_refused_in_one_line():
    from afstik.constraints import DistanceLimit
    from afstik.errors import InputError
    from afstik.kinematics.urdf import load_robot
    from afstik.scene import Scene, Sphere

    with pytest.raises(InputError, match="allowed: a URDF with collision spheres or cylinders"):
        DistanceLimit(load_robot("ur5"), Scene([Sphere("b", [0.5, 0, 0.5], 0.05)]))
