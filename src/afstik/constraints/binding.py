"""The limits a run gives the constrained step, as data.

The controller never knows which robot it drives, so the step is handed
numbers: [`run_limits`][afstik.constraints.binding.run_limits] reads them from what the simulation
was given and [`afstik.simulate`][afstik.sim.simulator.simulate] passes them to a
[`ConstrainedStep`][afstik.constraints.step.ConstrainedStep] built without limits:

* joint limits ([`afstik.sim.limits.JointLimits`][afstik.sim.limits.JointLimits], handling
  ``enforce`` or ``avoid``; ``off`` gives none): a
  [`PositionLimit`][afstik.constraints.position.PositionLimit] on the finite position limits and a
  [`VelocityLimit`][afstik.constraints.velocity.VelocityLimit] on the finite velocity limits;
* actuator limits ([`ActuatorLimits`][afstik.sim.actuators.ActuatorLimits], ``--qd-max``,
  ``--qdd-max``): a [`VelocityLimit`][afstik.constraints.velocity.VelocityLimit] (the smaller of its
  bound and the joint limits') and an
  [`AccelerationLimit`][afstik.constraints.acceleration.AccelerationLimit];
* a plant with finite torque limits and a torque layer (the MuJoCo plant):
  a [`TorqueLimit`][afstik.constraints.torque.TorqueLimit] on its nominal model.

The position limit brakes at the acceleration limit where one is given and
at `DEFAULT_BRAKING` elsewhere, and follows the plant's integrator
(semi-implicit Euler for MuJoCo, the exact hold otherwise).

Example
-------
>>> from afstik.sim.actuators import ActuatorLimits
>>> from afstik.sim.limits import JointLimits
>>> lims = run_limits(2, joint_limits=JointLimits([-1, -1], [1, 1], [2, 2]),
...                   actuators=ActuatorLimits.from_values(qdd_max=5.0, n_joints=2))
>>> [lim.kind for lim in lims], lims[0].braking.tolist()
(['position', 'velocity', 'acceleration'], [5.0, 5.0])
"""

from __future__ import annotations

import numpy as np

from afstik.constraints.acceleration import AccelerationLimit
from afstik.constraints.limit import Limit
from afstik.constraints.position import PositionLimit
from afstik.constraints.torque import NominalDynamics, TorqueLimit
from afstik.constraints.velocity import VelocityLimit

__all__ = ["run_limits", "DEFAULT_BRAKING"]

#: Deceleration (rad/s^2) the position limit assumes where no acceleration limit is given.
DEFAULT_BRAKING = 10.0


def run_limits(n_joints: int, *, joint_limits=None, actuators=None, plant=None) -> list[Limit]:
    """The limits of a run of an ``n_joints`` robot (see the module docstring)."""
    inf = np.full(n_joints, np.inf)
    qd_max, qdd_max = inf.copy(), inf.copy()
    if actuators is not None:
        qd_max = np.minimum(qd_max, actuators.qd_max)
        qdd_max = np.minimum(qdd_max, actuators.qdd_max)
    out: list[Limit] = []
    if joint_limits is not None and joint_limits.handling != "off":
        qd_max = np.minimum(qd_max, joint_limits.velocity)
        lo, hi = joint_limits.lower, joint_limits.upper
        if np.any(np.isfinite(lo) | np.isfinite(hi)):
            braking = np.where(np.isfinite(qdd_max), qdd_max, DEFAULT_BRAKING)
            euler = getattr(plant, "name", "") == "mujoco"
            out.append(PositionLimit(lo, hi, braking, integrator="euler" if euler else "zoh"))
    if np.any(np.isfinite(qd_max)):
        out.append(VelocityLimit(qd_max))
    if np.any(np.isfinite(qdd_max)):
        out.append(AccelerationLimit(qdd_max))
    tau_max = getattr(plant, "effort_limit", None)
    if tau_max is not None and np.any(np.isfinite(tau_max)):
        out.append(TorqueLimit(tau_max, NominalDynamics(plant.inverse_dynamics)))
    return out
