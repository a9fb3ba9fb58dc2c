"""A scene for pink: the obstacles in a Pinocchio collision model, for pink's
``SelfCollisionBarrier``.

The arm's collision geometry is example-robot-data's ``panda_collision.urdf``
(capsules as coal cylinders and spheres, the geometry afstik's robot spheres
are fitted to), built on the controller's own Pinocchio model. Each obstacle
becomes a coal geometry on the world (``universe``) joint:

| obstacle | coal geometry |
|---|---|
| sphere | ``Sphere(radius)`` at ``centre`` |
| capsule | ``Capsule(radius, |b - a| / 2)`` at the midpoint, its z axis along ``b - a`` |
| box | ``Box(2 half_extents)`` at ``centre``, rotated by ``rpy`` |
| half-space | ``Halfspace(normal, offset)`` |

One collision pair per (arm geometry, obstacle), except pairs whose
distance no joint changes at the start posture (a capsule on the first
joint's axis against the table): pink's barrier would ask the impossible of
them below ``d_min``, as afstik's ``DistanceLimit`` drops rows no joint can
change.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from afstik.errors import InputError
from afstik.scene.scene import Scene
from afstik.scene.shapes import Box, Capsule, HalfSpace, Sphere

__all__ = ["collision_model", "check_robot"]

#: Joint step (rad) of the check that a pair's distance moves with the joints.
_PROBE = 1e-3


def _placed(ob):
    """The coal geometry of obstacle ``ob`` and its placement (``pin.SE3``)."""
    import coal
    import pinocchio as pin

    if isinstance(ob, Sphere):
        return coal.Sphere(ob.radius), pin.SE3(np.eye(3), ob.centre)
    if isinstance(ob, Capsule):
        ab = ob.b - ob.a
        length = float(np.linalg.norm(ab))
        if length < 1e-12:
            return coal.Sphere(ob.radius), pin.SE3(np.eye(3), ob.a)
        z = ab / length
        x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
        x /= np.linalg.norm(x)
        R = np.column_stack([x, np.cross(z, x), z])
        return coal.Capsule(ob.radius, length / 2), pin.SE3(R, (ob.a + ob.b) / 2)
    if isinstance(ob, Box):
        return coal.Box(*(2.0 * ob.half_extents)), pin.SE3(ob.rotation, ob.centre)
    if isinstance(ob, HalfSpace):
        return coal.Halfspace(ob.normal, ob.offset), pin.SE3.Identity()
    raise InputError("obstacle", getattr(ob, "name", ob), "a sphere, capsule, box or half-space")


def check_robot(robot, scene: Scene) -> None:
    """Refuse ``scene`` in one line unless ``robot`` is the Panda (the one collision model)."""
    if robot.name != "panda":
        raise InputError("scene", scene.names, "a scene for pink on the Panda only (its "
                         f"collision capsules); {robot.name} has none")  # fmt: skip


def _distances(robot, gm, q) -> np.ndarray:
    import pinocchio as pin

    gd = pin.GeometryData(gm)
    pin.computeDistances(robot.model, robot.model.createData(), gm, gd, robot.configuration(q))
    return np.array([r.min_distance for r in gd.distanceResults])


def collision_model(robot, scene: Scene, q0):
    """``robot``'s (the Panda's) collision model with ``scene``'s obstacles and the pairs
    that move at ``q0`` (rad) (module docstring)."""
    import pinocchio as pin

    from afstik.kinematics.urdf import example_robot_data_root

    check_robot(robot, scene)
    root = Path(example_robot_data_root())
    urdf = root / "panda_description/urdf/panda_collision.urdf"
    gm = pin.buildGeomFromUrdf(robot.model, str(urdf), pin.GeometryType.COLLISION,
                               package_dirs=[str(root.parent)])  # fmt: skip
    arm = [a for a in range(gm.ngeoms) if gm.geometryObjects[a].parentJoint > 0]
    for ob in scene.obstacles:
        geometry, placement = _placed(ob)
        k = gm.addGeometryObject(pin.GeometryObject(f"obstacle_{ob.name}", 0, 0, placement,
                                                    geometry))  # fmt: skip
        for a in arm:
            gm.addCollisionPair(pin.CollisionPair(a, k))
    q0 = np.asarray(q0, dtype=float)
    d0 = _distances(robot, gm, q0)
    moves = np.zeros(len(d0), dtype=bool)
    for j in range(len(q0)):
        moves |= np.abs(_distances(robot, gm, q0 + _PROBE * np.eye(len(q0))[j]) - d0) > 1e-9
    for p in reversed(np.flatnonzero(~moves)):
        gm.removeCollisionPair(gm.collisionPairs[int(p)])
    return gm
