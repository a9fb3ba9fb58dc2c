"""The kinematic plant: the commanded acceleration is realised exactly.

The command ``qdd_k`` is held over each sample (zero-order hold) and
integrated exactly:

    q_{k+1}  = q_k + dt qd_k + dt^2 / 2 qdd_k
    qd_{k+1} = qd_k + dt qdd_k

(q in rad or m, qd per s, qdd per s^2, dt in s). This is the paper's
integration as afstik reads it, and the default plant of
[`afstik.simulate`][afstik.sim.simulator.simulate]; the compiled kernels
([`afstik.fast`][afstik.fast]) compute the same update.

Example
-------
>>> import numpy as np
>>> from afstik.plants.kinematic import KinematicPlant
>>> KinematicPlant().step(np.array([1.0]), np.array([0.5]), np.array([-1.0]), 0.2)
(array([1.08]), array([0.3]))
"""

from __future__ import annotations

from afstik.kinematics.base import Kinematics
from afstik.plants.base import Plant

__all__ = ["KinematicPlant"]


class KinematicPlant(Plant):
    """Exact zero-order hold of the commanded joint acceleration.

    Parameters
    ----------
    kinematics : Kinematics, optional
        The robot ``x_e`` is measured on (for instance a model with link
        errors or a tool offset); default the controller's own model.
    """

    name = "kinematic"

    def __init__(self, kinematics: Kinematics | None = None):
        self.kinematics = kinematics

    def step(self, q, qd, qdd, dt):
        # The same floating-point operations as before plants existed, so runs
        # stay bit-identical (and equal the compiled kernels' update).
        h2 = 0.5 * dt * dt
        return q + dt * qd + h2 * qdd, qd + dt * qdd

    def __repr__(self) -> str:
        return "KinematicPlant()"
