"""The torque layer: joint torques that realise a commanded acceleration on a nominal model.

Computed torque (inverse dynamics) on the controller's NOMINAL model:

    tau = M(q) qdd_cmd + C(q, qd) qd + g(q)        (N m; N for prismatic joints)

with ``q`` (rad), ``qd`` (rad/s), ``qdd_cmd`` (rad/s^2). The nominal model is
the rigid-body model only: no payload, no joint damping or friction. What
the plant has beyond it (payload, damping, friction, torque noise, torque
limits) is what the controller does not know.

Two implementations:

* [`PinocchioRNEA`][afstik.plants.inverse_dynamics.PinocchioRNEA]: Pinocchio's recursive
  Newton-Euler algorithm on a URDF robot's Pinocchio model (the one its kinematics use).
* [`MujocoInverse`][afstik.plants.inverse_dynamics.MujocoInverse]: MuJoCo's ``mj_inverse`` on a
  nominal MuJoCo model with damping, friction loss and constraints removed; used for the planar
  arms, whose only dynamic model is the MJCF of [`afstik.plants.mjcf`][afstik.plants.mjcf].

For the same URDF the two agree to round-off (``tests/plants/test_inverse_dynamics.py``).

Example
-------
>>> import numpy as np
>>> from afstik.kinematics import planar2
>>> from afstik.plants.inverse_dynamics import nominal_inverse_dynamics
>>> rnea = nominal_inverse_dynamics(planar2())
>>> rnea(np.zeros(2), np.zeros(2), np.array([1.0, 0.0])).round(4)  # M(0)[:, 0], kg m^2
array([2.6669, 0.8334])
"""

from __future__ import annotations

import copy
from abc import ABC, abstractmethod

import numpy as np

from afstik.errors import InputError
from afstik.kinematics.planar import PlanarArm
from afstik.plants.mjcf import compile_model, planar_mjcf, require_mujoco

__all__ = ["InverseDynamics", "PinocchioRNEA", "MujocoInverse", "nominal_inverse_dynamics"]


class InverseDynamics(ABC):
    """``tau = ID(q, qd, qdd)`` on a nominal model; call the object."""

    #: Number of joints ``n``.
    n_joints: int
    #: Short description stored in the run's settings.
    name: str = "inverse dynamics"

    @abstractmethod
    def __call__(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """Joint torques (N m) giving acceleration ``qdd`` at state ``(q, qd)``."""


class PinocchioRNEA(InverseDynamics):
    """Pinocchio's RNEA on a URDF robot's model (its inertias from the URDF).

    Parameters
    ----------
    robot : URDFRobot
        The controller's nominal model; its ``model`` is used as is.
    """

    name = "pinocchio rnea (nominal model)"

    def __init__(self, robot):
        self._pin = robot._pin
        self.model = robot.model
        self.data = robot.model.createData()
        self.n_joints = robot.model.nv
        self.configuration = robot.configuration  # q (nv) -> Pinocchio's q (continuous joints)

    def __call__(self, q, qd, qdd):
        return np.array(self._pin.rnea(self.model, self.data, self.configuration(q), qd, qdd))


class MujocoInverse(InverseDynamics):
    """MuJoCo's ``mj_inverse`` on a nominal model without damping, friction or constraints.

    Parameters
    ----------
    model : mujoco.MjModel
        Compiled nominal model; a copy is modified, the argument is not.
    """

    name = "mujoco mj_inverse (nominal model)"

    def __init__(self, model):
        mujoco = require_mujoco()
        self._mj = mujoco
        m = copy.copy(model)
        m.dof_damping[:] = 0.0
        m.dof_frictionloss[:] = 0.0
        m.jnt_stiffness[:] = 0.0
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
        self.model = m
        self.data = mujoco.MjData(m)
        self.n_joints = m.nv

    def __call__(self, q, qd, qdd):
        d = self.data
        d.qpos[:] = q
        d.qvel[:] = qd
        d.qacc[:] = qdd
        self._mj.mj_inverse(self.model, d)
        return d.qfrc_inverse.copy()


def nominal_inverse_dynamics(robot) -> InverseDynamics:
    """The torque layer for a controller model: RNEA for URDF robots, mj_inverse for planar arms."""
    if isinstance(robot, PlanarArm):
        return MujocoInverse(compile_model(planar_mjcf(robot), robot.name))
    if hasattr(robot, "model") and hasattr(robot, "_pin"):
        return PinocchioRNEA(robot)
    raise InputError("robot", getattr(robot, "name", robot), "a planar arm or a URDF robot")
