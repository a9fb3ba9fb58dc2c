"""A scene in MuJoCo: the obstacles as geoms, and the arm's contacts with them along a run.

An independent check of the distance rows: MuJoCo collides the robot's own
collision geometry (the URDF's meshes, as MuJoCo imports them,
[`urdf_for_mujoco`][afstik.plants.mjcf.urdf_for_mujoco]) with the obstacles,
not afstik's spheres. [`with_obstacles`][afstik.scene.mujoco.with_obstacles] adds
each obstacle to the model's world body:

| obstacle | MuJoCo geom |
|---|---|
| sphere | ``sphere``, ``size = radius`` |
| capsule | ``capsule`` ``fromto = a b``, ``size = radius`` |
| box | ``box``, ``size = half_extents``, oriented by ``rpy`` |
| half-space | ``plane`` through ``offset * normal`` with its z axis along ``normal`` |

The arm's geoms collide with the obstacles only (``contype = 1``,
``conaffinity = 0`` on the arm; ``contype = 0``, ``conaffinity = 1`` on the
obstacles), never with each other. [`arm_contacts`][afstik.scene.mujoco.arm_contacts]
replays recorded joint positions through MuJoCo's collision detection
(``mj_forward``) and counts the contacts per sample; the dynamics of a run are
not changed (the MuJoCo plant keeps contacts disabled).
"""

from __future__ import annotations

import numpy as np

from afstik.scene.scene import Scene
from afstik.scene.shapes import Box, Capsule, HalfSpace, Sphere

__all__ = [
    "with_obstacles",
    "add_obstacles",
    "arm_contacts",
    "self_contacts",
    "self_collision_model",
    "OBSTACLE_PREFIX",
]

#: Name prefix of the obstacle geoms.
OBSTACLE_PREFIX = "afstik_obstacle_"


def _quat(R: np.ndarray) -> np.ndarray:
    """The unit quaternion (w, x, y, z) of rotation ``R``."""
    import mujoco

    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, dtype=float).ravel())
    return q


def _plane_rotation(n: np.ndarray) -> np.ndarray:
    """A rotation whose third column is the unit vector ``n``."""
    x = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(n, x), n])


def _add_geom(body, ob) -> None:
    import mujoco

    g = body.add_geom()
    g.name, g.contype, g.conaffinity = OBSTACLE_PREFIX + ob.name, 0, 1
    T = mujoco.mjtGeom
    if isinstance(ob, Sphere):
        g.type, g.pos, g.size = T.mjGEOM_SPHERE, ob.centre, [ob.radius, 0, 0]
    elif isinstance(ob, Capsule):
        g.type, g.fromto, g.size = T.mjGEOM_CAPSULE, [*ob.a, *ob.b], [ob.radius, 0, 0]
    elif isinstance(ob, Box):
        g.type, g.pos, g.size = T.mjGEOM_BOX, ob.centre, ob.half_extents
        g.quat = _quat(ob.rotation)
    elif isinstance(ob, HalfSpace):
        g.type, g.pos, g.size = T.mjGEOM_PLANE, ob.offset * ob.normal, [2.0, 2.0, 0.01]
        g.quat = _quat(_plane_rotation(ob.normal))


def with_obstacles(urdf_xml: str, scene: Scene):
    """The MuJoCo model (``MjModel``) of URDF text ``urdf_xml`` with ``scene``'s obstacles,
    contacts enabled between the arm and the obstacles only (module docstring)."""
    import mujoco

    spec = mujoco.MjSpec.from_string(urdf_xml)
    add_obstacles(spec, scene)
    return spec.compile()


def add_obstacles(spec, scene: Scene) -> None:
    """Add ``scene``'s obstacles to the ``MjSpec`` ``spec``'s world body as geoms named
    `OBSTACLE_PREFIX` + name, the arm's geoms colliding with them only (module docstring)."""
    for g in spec.geoms:
        g.contype, g.conaffinity = 1, 0
    for ob in scene.obstacles:
        _add_geom(spec.worldbody, ob)


def arm_contacts(robot, scene: Scene, q: np.ndarray) -> np.ndarray:
    """Arm-obstacle contacts MuJoCo reports at each row of ``q`` (samples, n) (rad).

    ``robot`` is the URDF robot the positions belong to; its MuJoCo model is
    [`urdf_for_mujoco`][afstik.plants.mjcf.urdf_for_mujoco]'s, without payload.
    """

    from afstik.plants.mjcf import urdf_for_mujoco

    return _replay(with_obstacles(urdf_for_mujoco(robot), scene), q)


def self_contacts(robot, q: np.ndarray, srdf="default") -> np.ndarray:
    """Contacts between the arm's own links that MuJoCo reports at each row of ``q`` (rad).

    Every arm geom collides with every other, less MuJoCo's own exclusion of a body
    and its parent and the link pairs the SRDF exempts
    ([`srdf_exemptions`][afstik.scene.pairs.srdf_exemptions]; ``srdf`` as in
    [`self_pairs`][afstik.scene.pairs.self_pairs]), on the robot's own collision meshes:
    the check of the self-collision rows. A link that MuJoCo would fuse into its parent
    (a fixed joint, such as the Panda's hand) stays a body of its own when an exclusion
    names it, so every exemption applies.
    """
    return _replay(self_collision_model(robot, srdf), q)


def self_collision_model(robot, srdf="default"):
    """The MuJoCo model (``MjModel``) of [`self_contacts`][afstik.scene.mujoco.self_contacts]:
    every arm geom colliding with every other, the SRDF's link pairs excluded."""
    import mujoco

    from afstik.plants.mjcf import urdf_for_mujoco
    from afstik.scene.pairs import default_srdf, srdf_exemptions

    spec = mujoco.MjSpec.from_string(urdf_for_mujoco(robot))
    for g in spec.geoms:
        g.contype, g.conaffinity = 1, 1
    path = default_srdf(robot) if srdf == "default" else srdf
    bodies = {b.name for b in spec.bodies}
    for pair in srdf_exemptions(path) if path is not None else ():
        a, b = sorted(pair)
        if a in bodies and b in bodies:
            spec.add_exclude(bodyname1=a, bodyname2=b)
    return spec.compile()


def _replay(model, q: np.ndarray) -> np.ndarray:
    """The number of contacts of ``model`` at each row of joint positions ``q`` (rad)."""
    import mujoco

    data = mujoco.MjData(model)
    out = np.zeros(len(q), dtype=int)
    for k, qk in enumerate(np.asarray(q, dtype=float)):
        data.qpos[:] = qk
        mujoco.mj_forward(model, data)
        out[k] = data.ncon
    return out
