"""mink (differential IK on MuJoCo) as a [`VelocityIK`][afstik.peers.base.VelocityIK] peer.

mink works on the plant's nominal MuJoCo model of the robot (the same
``urdf_for_mujoco`` import as [`MujocoPlant`][afstik.plants.mujoco.MujocoPlant], without a
payload) plus a site at the task frame
([`model_with_task_site`][afstik.peers.mink_ik.model_with_task_site]): a FrameTask on
that site's position (gain ``task_gain``) and a PostureTask towards the start
posture, solved by daqp; its limits are the model's configuration limits and, with
a ``scene``, mink's ``CollisionAvoidanceLimit``.

**Obstacles.** With a scene the model also holds the obstacles as geoms
([`add_obstacles`][afstik.scene.mujoco.add_obstacles]: every shape, the
half-space as a plane), and the limit pairs each of the arm's collision geoms
(the URDF's meshes, as MuJoCo imports them) with each obstacle geom. Its
distances are MuJoCo's (``mj_geomDistance``, mesh to obstacle), not afstik's
spheres. Safety distances as afstik's
[`DistanceLimit`][afstik.constraints.distance.DistanceLimit]: ``d_s``
(``security``) is mink's ``minimum_distance_from_collisions``, ``d_i``
(``influence``) its ``collision_detection_distance``. The damper differs:
mink lets a distance ``d`` shrink by at most ``gain (d - d_s)`` per step
(``gain`` in (0, 1], default 0.85) where afstik allows a rate
``xi (d - d_s) / (d_i - d_s)``.
"""

from __future__ import annotations

import numpy as np

from afstik.constraints.distance import INFLUENCE, SECURITY
from afstik.errors import InputError, check_positive
from afstik.peers.base import ORIENTATION_COST, POSITION_COST, POSTURE_COST, SOLVER, VelocityIK
from afstik.plants.mjcf import compile_model, require_mujoco, urdf_for_mujoco
from afstik.scene.mujoco import OBSTACLE_PREFIX, add_obstacles
from afstik.scene.scene import Scene

__all__ = ["MinkIK", "model_with_task_site", "SITE"]

#: The name of the task frame's site.
SITE = "task_frame"


def model_with_task_site(robot, name: str = SITE, scene: Scene | None = None):
    """The plant's nominal MuJoCo model of ``robot`` plus a site ``name`` at its task frame
    (and ``scene``'s obstacles as geoms, module docstring).

    MuJoCo fuses the URDF's fixed links (the Panda's hand and TCP) into the
    last moving body; the site puts the task frame back, at the pose
    Pinocchio gives it relative to that body at ``robot.q_ref``.
    """
    xml = urdf_for_mujoco(robot)
    key = (xml, robot.frame, name, None if scene is None else scene.to_toml())
    if key not in _MODELS:  # one compile per robot and scene (mink only reads the model)
        _MODELS[key] = _with_site(robot, xml, name, scene)
    return _MODELS[key]


#: Compiled models with the task site, by (MJCF text, task frame, site name, scene TOML).
_MODELS: dict = {}


def _with_site(robot, xml: str, name: str, scene: Scene | None):
    mujoco = require_mujoco()
    model = compile_model(xml, robot.name)
    data = mujoco.MjData(model)
    data.qpos[:] = robot.q_ref
    mujoco.mj_forward(model, data)
    body = int(model.jnt_bodyid[model.njnt - 1])
    pin = robot._pin
    pdata = robot.model.createData()
    pin.framesForwardKinematics(robot.model, pdata, robot.configuration(robot.q_ref))
    tcp = pdata.oMf[robot.frame_id]
    rb = data.xmat[body].reshape(3, 3)
    pos = rb.T @ (tcp.translation - data.xpos[body])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, (rb.T @ tcp.rotation).ravel())
    spec = mujoco.MjSpec.from_string(xml)
    spec.body(model.body(body).name).add_site(name=name, pos=pos, quat=quat)
    if scene is not None:
        add_obstacles(spec, scene)
    return spec.compile()


def collision_limit(mj_model, scene: Scene, security: float, influence: float, gain: float):
    """mink's ``CollisionAvoidanceLimit`` on ``mj_model`` (from `model_with_task_site` with
    ``scene``): every arm geom against every obstacle geom, ``d_s = security`` and
    ``d_i = influence`` (m)."""
    import mink
    import mujoco

    d_s, d_i = check_positive("security", security), check_positive("influence", influence)
    if d_i <= d_s:
        raise InputError("influence", influence, f"a distance > security ({security:g} m)")
    if not 0.0 < gain <= 1.0:
        raise InputError("collision_gain", gain, "a number in (0, 1]")
    obstacles = [OBSTACLE_PREFIX + n for n in scene.names]
    geom = mujoco.mjtObj.mjOBJ_GEOM
    names = [mujoco.mj_id2name(mj_model, geom, g) for g in range(mj_model.ngeom)]
    arm = [g for g, n in enumerate(names) if n not in obstacles]
    return mink.CollisionAvoidanceLimit(mj_model, [(arm, obstacles)], gain=gain,
                                        minimum_distance_from_collisions=d_s,
                                        collision_detection_distance=d_i)  # fmt: skip


class MinkIK(VelocityIK):
    """mink's ``solve_ik`` on `model_with_task_site` (module docstring; gains as
    `VelocityIK`; with ``scene``, its obstacles under ``CollisionAvoidanceLimit``,
    ``security`` = ``d_s`` and ``influence`` = ``d_i`` in m, ``collision_gain`` mink's
    ``gain``)."""

    method = "mink"

    def __init__(self, model, task_gain: float = 1.0, kp: float = 1e4, kd: float = 200.0,
                 scene: Scene | None = None, security: float = SECURITY,
                 influence: float = INFLUENCE, collision_gain: float = 0.85):  # fmt: skip
        super().__init__(model, task_gain, kp, kd)
        self.scene = scene
        self.mj_model = model_with_task_site(model, scene=scene)
        self._collision = (None if scene is None else
                           collision_limit(self.mj_model, scene, security, influence,
                                           collision_gain))  # fmt: skip

    def start(self, q0: np.ndarray) -> None:
        import mink

        self._mink = mink
        self.config = mink.Configuration(self.mj_model, np.array(q0, dtype=float))
        self.frame = mink.FrameTask(SITE, "site", position_cost=POSITION_COST,
                                    orientation_cost=ORIENTATION_COST,
                                    gain=self.task_gain)  # fmt: skip
        self.posture = mink.PostureTask(self.mj_model, cost=POSTURE_COST)
        self.posture.set_target(np.array(q0, dtype=float))
        self.rotation = self.config.get_transform_frame_to_world(SITE, "site").rotation()
        self.tasks = [self.frame, self.posture]
        self.limits = [mink.ConfigurationLimit(self.mj_model)]
        if self._collision is not None:
            self.limits.append(self._collision)

    def velocity(self, x_next: np.ndarray, dt: float) -> np.ndarray:
        mink = self._mink
        self.frame.set_target(mink.SE3.from_rotation_and_translation(self.rotation, x_next))
        v = mink.solve_ik(self.config, self.tasks, dt, solver=SOLVER, limits=self.limits)
        self.config.integrate_inplace(v, dt)
        return v
