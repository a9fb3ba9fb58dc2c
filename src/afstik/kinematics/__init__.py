"""Robot kinematics behind one interface (:class:`Kinematics`)."""

from afstik.kinematics.base import Kinematics, numerical_jacobian, numerical_jacobian_dot
from afstik.kinematics.planar import PlanarArm, planar2, planar3

ROBOTS = {"planar2": planar2, "planar3": planar3}

__all__ = [
    "Kinematics",
    "PlanarArm",
    "planar2",
    "planar3",
    "ROBOTS",
    "numerical_jacobian",
    "numerical_jacobian_dot",
]
