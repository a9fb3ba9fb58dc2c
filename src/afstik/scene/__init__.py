"""Obstacles the robot keeps clear of, and the robot's own collision spheres.

One concept per module:

* [`shapes`][afstik.scene.shapes]: spheres, capsules, boxes and half-spaces (m, world axes);
* [`scene`][afstik.scene.scene]: a `Scene`, named obstacles;
* [`file`][afstik.scene.file]: scene files (TOML) and their one reader;
* [`distance`][afstik.scene.distance]: sphere-to-obstacle distance, witness points, curvature;
* [`body`][afstik.scene.body]: the robot's spheres, from the URDF's collision primitives;
* [`pairs`][afstik.scene.pairs]: which of the robot's own spheres are checked against each other;
* [`mujoco`][afstik.scene.mujoco]: the obstacles as MuJoCo geoms, the arm's contacts with them.

The constrained step honours a scene through
[`DistanceLimit`][afstik.constraints.distance.DistanceLimit].

Example
-------
>>> scene = Scene([HalfSpace("table", [0, 0, 1], -0.1), Sphere("ball", [0.5, 0, 0.4], 0.05)])
>>> parse_scene(scene.to_toml()).names
('table', 'ball')
"""

from afstik.scene.body import RobotSpheres, panda_spheres
from afstik.scene.distance import Contact, sphere_distance
from afstik.scene.file import SceneFileError, parse_scene, read_scene
from afstik.scene.scene import Scene
from afstik.scene.shapes import SHAPES, Box, Capsule, HalfSpace, Shape, Sphere

__all__ = [
    "Shape",
    "Sphere",
    "Capsule",
    "Box",
    "HalfSpace",
    "SHAPES",
    "Scene",
    "read_scene",
    "parse_scene",
    "SceneFileError",
    "Contact",
    "sphere_distance",
    "RobotSpheres",
    "panda_spheres",
]
