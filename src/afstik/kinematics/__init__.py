"""Robot kinematics behind one interface ([`Kinematics`][afstik.kinematics.base.Kinematics]).

URDF robots ([`afstik.kinematics.urdf`][afstik.kinematics.urdf],
[`load_robot`][afstik.kinematics.urdf.load_robot]) need the optional extra ``afstik[robots]``;
Pinocchio is imported only when one is built.
"""

from afstik.kinematics.base import Kinematics, numerical_jacobian, numerical_jacobian_dot
from afstik.kinematics.planar import PlanarArm, planar2, planar3
from afstik.kinematics.urdf import URDFRobot, load_robot

ROBOTS = {"planar2": planar2, "planar3": planar3}

__all__ = [
    "Kinematics",
    "PlanarArm",
    "planar2",
    "planar3",
    "ROBOTS",
    "URDFRobot",
    "load_robot",
    "numerical_jacobian",
    "numerical_jacobian_dot",
]
