"""afstik: closed-loop inverse kinematics with fuzzy self-tuned gains.

Reproduces "An Adaptive Fuzzy Self-Tuning Inverse Kinematics Approach for
Robot Manipulators" (AFSTIK, RRB-AFSTIK, RRBSI-AFSTIK) with the CIK and
CSOSM-AIK baselines. SI units throughout: m, rad, s.

>>> import numpy as np, afstik
>>> arm = afstik.planar2()
>>> ctrl = afstik.make_controller("rrbsi-afstik", arm)
>>> res = afstik.simulate(ctrl, afstik.FigureEight(), [0.0, 0.9 * np.pi], duration=1.0)
>>> res.status, res.n_samples
('ok', 1001)
"""

from afstik import _moved
from afstik._version import __version__ as __version__
from afstik.constraints import ConstrainedStep  # also registers make_inverse("qp")
from afstik.controllers import METHODS, Controller, make_controller
from afstik.controllers.inverse import DampedLeastSquares, ExactInverse, make_inverse
from afstik.errors import AfstikError, InputError, UnreachablePathError
from afstik.fuzzy import FuzzySupervisor
from afstik.kinematics import Kinematics, PlanarArm, planar2, planar3
from afstik.paths.planar import (
    Butterfly,
    ButterflyPrinted,
    Circle,
    FigureEight,
    Rose,
    WithOrientation,
    make_trajectory,
)
from afstik.sim.actuators import ActuatorLimits, MeasurementDelay
from afstik.sim.result import SimulationResult
from afstik.sim.simulator import simulate
from afstik.studies.batch import Scenario, run_batch

_moved.install()

__all__ = [
    "METHODS",
    "Controller",
    "make_controller",
    "AfstikError",
    "InputError",
    "UnreachablePathError",
    "FuzzySupervisor",
    "DampedLeastSquares",
    "ExactInverse",
    "make_inverse",
    "ConstrainedStep",
    "Kinematics",
    "PlanarArm",
    "planar2",
    "planar3",
    "SimulationResult",
    "simulate",
    "Scenario",
    "run_batch",
    "Butterfly",
    "ButterflyPrinted",
    "Circle",
    "FigureEight",
    "Rose",
    "WithOrientation",
    "make_trajectory",
    "ActuatorLimits",
    "MeasurementDelay",
]
