"""Limits the step honours: an acceleration-level QP instead of clip-then-track.

One concept per module, after pink's ``limits/``:

* [`limit`][afstik.constraints.limit]: what a limit is (rows
  ``lower <= G qdd <= upper`` at acceleration level);
* [`acceleration`][afstik.constraints.acceleration], [`velocity`][afstik.constraints.velocity],
  [`position`][afstik.constraints.position] (with the braking-distance term),
  [`torque`][afstik.constraints.torque] (on the nominal model),
  [`distance`][afstik.constraints.distance] (a scene's obstacles, velocity damper): one limit each;
* [`step`][afstik.constraints.step]: the QP step, ``inverse="qp"``;
* [`binding`][afstik.constraints.binding]: the limits a run hands the step.

Example: any method with the QP step; ``simulate`` gives it the run's limits

>>> import numpy as np
>>> from afstik import make_controller, simulate
>>> from afstik.kinematics import planar2
>>> from afstik.paths.planar import FigureEight
>>> from afstik.sim.actuators import ActuatorLimits
>>> ctrl = make_controller("rrbsi-afstik", planar2(), inverse="qp")
>>> res = simulate(ctrl, FigureEight(), [0.0, 2.8], duration=0.5,
...                actuators=ActuatorLimits.from_values(qdd_max=20.0, n_joints=2))
>>> res.constraints["active_steps"]["acceleration"] > 0, res.actuators["qdd_saturations"]
(True, {'q1': 0, 'q2': 0})
"""

from afstik.constraints.acceleration import AccelerationLimit
from afstik.constraints.binding import DEFAULT_BRAKING, run_limits
from afstik.constraints.distance import DistanceLimit
from afstik.constraints.limit import Limit, Rows
from afstik.constraints.position import PositionLimit
from afstik.constraints.step import FALLBACK, ConstrainedStep
from afstik.constraints.torque import NominalDynamics, TorqueLimit
from afstik.constraints.velocity import VelocityLimit

__all__ = [
    "Limit",
    "Rows",
    "AccelerationLimit",
    "VelocityLimit",
    "PositionLimit",
    "TorqueLimit",
    "DistanceLimit",
    "NominalDynamics",
    "ConstrainedStep",
    "FALLBACK",
    "run_limits",
    "DEFAULT_BRAKING",
]
