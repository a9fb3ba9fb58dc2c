"""What a plant is: the robot that turns a command into motion.

A plant advances the joint state over one control period ``dt`` (s):

    (q_{k+1}, qd_{k+1}) = plant.step(q_k, qd_k, qdd_k, dt)

with ``q`` in rad (revolute) or m (prismatic), ``qd`` per second, and the
command ``qdd_k`` the joint acceleration (rad/s^2 or m/s^2) the controller
asks for at sample ``t_k = k dt``. The command is held over the period
``[t_k, t_{k+1})``. A plant is told the state it starts each step from, so a
loop may clamp or otherwise edit the state between steps and the plant
follows.

[`KinematicPlant`][afstik.plants.kinematic.KinematicPlant] realises the command
exactly; a dynamic plant ([`MujocoPlant`][afstik.plants.mujoco.MujocoPlant])
converts it to joint torques through an inverse-dynamics model and realises
whatever those torques produce on the "true" robot. A plant that records
per-step signals (torques, clips) returns them from
[`Plant.finish`][afstik.plants.base.Plant.finish], and
[`afstik.simulate`][afstik.sim.simulator.simulate] stores them in the
[`SimulationResult`][afstik.sim.result.SimulationResult].

Example
-------
>>> import numpy as np
>>> from afstik.plants import KinematicPlant
>>> plant = KinematicPlant()
>>> plant.step(np.zeros(2), np.zeros(2), np.array([2.0, 0.0]), 0.1)
(array([0.01, 0.  ]), array([0.2, 0. ]))
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from afstik.kinematics.base import Kinematics

__all__ = ["Plant"]


class Plant(ABC):
    """Abstract plant: joint state and acceleration command in, next joint state out.

    Attributes
    ----------
    name : str
        ``"kinematic"``, ``"mujoco"``, ...; stored in the run's settings.
    kinematics : Kinematics or None
        The robot the task coordinates ``x_e`` are measured on; ``None``
        means the controller's own model.
    """

    name: str = "plant"
    kinematics: Kinematics | None = None

    def reset(self, n_samples: int, n_joints: int) -> None:
        """Prepare for a run of ``n_samples`` steps of an ``n_joints`` robot."""
        return None

    @abstractmethod
    def step(
        self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, dt: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Advance ``(q, qd)`` over ``dt`` s under the commanded ``qdd``; return the new state."""

    def finish(self, last: int) -> dict:
        """Per-run records for [`SimulationResult`][afstik.sim.result.SimulationResult], rows ``0 ..
        last - 1``.

        Keys are result fields (``tau``, ``torque``); the default records nothing.
        """
        return {}

    def settings(self) -> dict:
        """What the run's ``metrics.json`` should say about this plant."""
        return {"plant": self.name}
