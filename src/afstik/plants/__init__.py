"""Plants: the robot a controller drives, from its joint-acceleration command to its next state.

* [`Plant`][afstik.plants.base.Plant] ([`afstik.plants.base`][afstik.plants.base]): the interface,
  state and command in, next state out.
* [`KinematicPlant`][afstik.plants.kinematic.KinematicPlant]
  ([`afstik.plants.kinematic`][afstik.plants.kinematic]): the exact zero-order hold of the commanded
  acceleration, the default of [`afstik.simulate`][afstik.sim.simulator.simulate].
* [`MujocoPlant`][afstik.plants.mujoco.MujocoPlant] ([`afstik.plants.mujoco`][afstik.plants.mujoco],
  extra ``afstik[mujoco]``): rigid-body dynamics in MuJoCo, driven by joint
  torques from an inverse-dynamics layer
  ([`afstik.plants.inverse_dynamics`][afstik.plants.inverse_dynamics]) on the controller's nominal
  model, clipped to the effort limits.

The MuJoCo parts are imported on first use, so ``import afstik.plants`` does
not need MuJoCo.
"""

from afstik.plants.base import Plant
from afstik.plants.kinematic import KinematicPlant

__all__ = ["Plant", "KinematicPlant", "MujocoPlant"]


def __getattr__(name: str):
    # On first use: the MuJoCo modules (XML model building, the torque layer)
    # would add a noticeable share to ``import afstik``, which loads this package.
    if name == "MujocoPlant":
        from afstik.plants.mujoco import MujocoPlant

        return MujocoPlant
    raise AttributeError(f"module 'afstik.plants' has no attribute {name!r}")
