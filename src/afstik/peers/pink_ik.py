"""pink (differential IK on Pinocchio) as a [`VelocityIK`][afstik.peers.base.VelocityIK] peer.

pink works on the controller's own Pinocchio model: a FrameTask on the task
frame's position (gain ``task_gain``) and a PostureTask towards the start
posture, solved by daqp; its limits are pink's defaults (the model's
configuration and velocity limits), plus, with a ``scene``, a
``SelfCollisionBarrier`` on the obstacles
([`collision_model`][afstik.peers.pink_scene.collision_model]) with
``d_min = security`` (afstik's ``d_s``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from afstik.constraints.distance import SECURITY
from afstik.peers.base import ORIENTATION_COST, POSITION_COST, POSTURE_COST, SOLVER, VelocityIK
from afstik.peers.pink_scene import check_robot
from afstik.scene.scene import Scene

__all__ = ["PinkIK"]


class PinkIK(VelocityIK):
    """pink's ``solve_ik`` on ``model.model`` (module docstring; gains as `VelocityIK`)."""

    method = "pink"

    def __init__(self, model, task_gain: float = 1.0, kp: float = 1e4, kd: float = 200.0,
                 scene: Scene | None = None, security: float = SECURITY):  # fmt: skip
        super().__init__(model, task_gain, kp, kd)
        if scene is not None:
            check_robot(model, scene)
        self.scene, self.security = scene, security

    def start(self, q0: np.ndarray) -> None:
        import pink

        from afstik.peers.pink_scene import collision_model

        robot: Any = self.model  # a URDFRobot (its Pinocchio model and task frame)
        self._solve = pink.solve_ik
        gm = None if self.scene is None else collision_model(robot, self.scene, q0)
        self.config = pink.Configuration(robot.model, robot.model.createData(),
                                         robot.configuration(q0), collision_model=gm)  # fmt: skip
        self.barriers = [] if gm is None else [pink.barriers.SelfCollisionBarrier(
            n_collision_pairs=len(gm.collisionPairs), d_min=self.security)]  # fmt: skip
        self.frame = pink.tasks.FrameTask(robot.frame, position_cost=POSITION_COST,
                                          orientation_cost=ORIENTATION_COST,
                                          gain=self.task_gain)  # fmt: skip
        self.posture = pink.tasks.PostureTask(cost=POSTURE_COST)
        self.posture.set_target(robot.configuration(q0))
        self.target = self.config.get_transform_frame_to_world(robot.frame).copy()
        self.tasks = [self.frame, self.posture]

    def velocity(self, x_next: np.ndarray, dt: float) -> np.ndarray:
        self.target.translation = x_next
        self.frame.set_target(self.target)
        v = self._solve(self.config, self.tasks, dt, solver=SOLVER, barriers=self.barriers)
        self.config.integrate_inplace(v, dt)
        return v
