"""mink (differential IK on MuJoCo) as a [`VelocityIK`][afstik.peers.base.VelocityIK] peer.

mink works on the plant's nominal MuJoCo model of the robot (the same
``urdf_for_mujoco`` import as [`MujocoPlant`][afstik.plants.mujoco.MujocoPlant], without a
payload) plus a site at the task frame
([`model_with_task_site`][afstik.peers.mink_ik.model_with_task_site]): a FrameTask on
that site's position (gain ``task_gain``) and a PostureTask towards the start
posture, solved by daqp; its limits are mink's defaults (the model's
configuration limits).
"""

from __future__ import annotations

import numpy as np

from afstik.peers.base import ORIENTATION_COST, POSITION_COST, POSTURE_COST, SOLVER, VelocityIK
from afstik.plants.mjcf import compile_model, require_mujoco, urdf_for_mujoco

__all__ = ["MinkIK", "model_with_task_site", "SITE"]

#: The name of the task frame's site.
SITE = "task_frame"


def model_with_task_site(robot, name: str = SITE):
    """The plant's nominal MuJoCo model of ``robot`` plus a site ``name`` at its task frame.

    MuJoCo fuses the URDF's fixed links (the Panda's hand and TCP) into the
    last moving body; the site puts the task frame back, at the pose
    Pinocchio gives it relative to that body at ``robot.q_ref``.
    """
    xml = urdf_for_mujoco(robot)
    key = (xml, robot.frame, name)
    if key not in _MODELS:  # one compile per robot (mink only reads the model)
        _MODELS[key] = _with_site(robot, xml, name)
    return _MODELS[key]


#: Compiled models with the task site, by (MJCF text, task frame, site name).
_MODELS: dict = {}


def _with_site(robot, xml: str, name: str):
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
    return spec.compile()


class MinkIK(VelocityIK):
    """mink's ``solve_ik`` on `model_with_task_site` (module docstring; gains as
    `VelocityIK`)."""

    method = "mink"

    def __init__(self, model, task_gain: float = 1.0, kp: float = 1e4, kd: float = 200.0):
        super().__init__(model, task_gain, kp, kd)
        self.mj_model = model_with_task_site(model)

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

    def velocity(self, x_next: np.ndarray, dt: float) -> np.ndarray:
        mink = self._mink
        self.frame.set_target(mink.SE3.from_rotation_and_translation(self.rotation, x_next))
        v = mink.solve_ik(self.config, self.tasks, dt, solver=SOLVER)
        self.config.integrate_inplace(v, dt)
        return v
