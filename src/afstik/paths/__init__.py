"""Desired task-space paths: what the end effector should follow, and when.

* [`afstik.paths.planar`][afstik.paths.planar]: the paper's planar curves (figure-eight,
  butterfly, circle) and a rose curve, with analytic velocity and acceleration, and the
  ``Trajectory`` base every path derives from;
* [`afstik.paths.spatial`][afstik.paths.spatial]: 3-D paths for spatial robots (placed planar
  curves, lines, waypoint splines);
* [`afstik.paths.orientation`][afstik.paths.orientation]: orientation profiles and pose paths.
"""

from afstik.paths.planar import (
    TRAJECTORIES,
    Butterfly,
    ButterflyPrinted,
    Circle,
    FigureEight,
    Rose,
    Trajectory,
    WithOrientation,
    make_trajectory,
)

__all__ = [
    "TRAJECTORIES",
    "Butterfly",
    "ButterflyPrinted",
    "Circle",
    "FigureEight",
    "Rose",
    "Trajectory",
    "WithOrientation",
    "make_trajectory",
]
