"""The robot's collision spheres: a table of (link frame, local centre, radius).

Distances to obstacles are taken from spheres fixed to the robot's links.
[`RobotSpheres`][afstik.scene.body.RobotSpheres] is that table: for sphere
``i``, the name of a frame of the robot's Pinocchio model, the sphere's
centre in that frame (m) and its radius (m).

[`RobotSpheres.from_urdf`][afstik.scene.body.RobotSpheres.from_urdf] reads it
from a URDF's collision primitives (Pinocchio's ``buildGeomFromUrdf``):

* a ``<sphere>`` is taken as it is;
* a ``<cylinder>`` of radius ``r`` and length ``L`` is covered by ``k`` spheres
  on its axis from one end to the other (spacing ``s = L / (k - 1)``), of radius
  ``R = sqrt(r^2 + (s/2)^2)``, with the fewest ``k >= 2`` for which
  ``R - r <= excess`` (default 5 mm): every point of the cylinder is inside a
  sphere, and no sphere reaches more than ``excess`` beyond the cylinder's
  mantle (its end caps are over-covered by ``R`` at most);
* a mesh is left out (its file is never opened);
* a sphere inside another one of the table is dropped, and so is every
  sphere on a body that no joint moves (the base link: no joint can change
  its distance to anything).

For the Panda, example-robot-data ships ``panda_collision.urdf``: the same
kinematics as ``panda.urdf``, with each link's collision geometry a capsule
(a cylinder with a sphere of the same radius at each end).
[`panda_spheres`][afstik.scene.body.panda_spheres] reads it: 43 spheres on 10 frames,
each cylinder covered within 5 mm (the measured largest excess,
``max(R - r)``, is printed in ``docs/scene.md``).

Example
-------
>>> import numpy as np
>>> body = RobotSpheres(["link1", "link1"], [[0, 0, 0], [0, 0, 0.1]], [0.05, 0.05])
>>> len(body), body.radii.tolist()
(2, [0.05, 0.05])
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from afstik.errors import FileError, InputError

__all__ = ["RobotSpheres", "cylinder_spheres", "panda_spheres", "DEFAULT_EXCESS"]

#: Largest distance (m) a covering sphere may reach beyond a cylinder's mantle.
DEFAULT_EXCESS = 0.005


class RobotSpheres:
    """Spheres fixed to a robot's frames.

    Parameters
    ----------
    frames : sequence of str
        Frame of the robot's Pinocchio model each sphere moves with.
    centres : array_like (k, 3)
        Centre of each sphere in its frame (m).
    radii : array_like (k,)
        Radii (m), > 0.
    """

    def __init__(self, frames: Sequence[str], centres, radii):
        self.frames = tuple(str(f) for f in frames)
        k = len(self.frames)
        self.centres = np.asarray(centres, dtype=float).reshape(k, 3)
        self.radii = np.asarray(radii, dtype=float).reshape(k)
        if not np.all(np.isfinite(self.centres)):
            raise InputError("centres", self.centres.tolist(), "finite points (m)")
        if not np.all(np.isfinite(self.radii)) or np.any(self.radii <= 0):
            raise InputError("radii", self.radii.tolist(), "finite radii > 0 (m)")

    def __len__(self) -> int:
        return len(self.frames)

    @classmethod
    def from_urdf(cls, model, urdf, excess: float = DEFAULT_EXCESS) -> RobotSpheres:
        """The spheres of ``urdf``'s collision primitives on Pinocchio ``model`` (module
        docstring); meshes are ignored."""
        import pinocchio as pin

        text = _primitives_only(urdf)
        geom = pin.buildGeomFromUrdfString(model, text, pin.GeometryType.COLLISION)
        rows: list[tuple[str, np.ndarray, float]] = []
        for ob in geom.geometryObjects:
            if ob.parentJoint == 0:
                continue  # the base: no joint moves it
            frame = model.frames[ob.parentFrame]
            to_frame = frame.placement.inverse() * ob.placement  # geometry in its link frame
            for c, r in _primitive_spheres(ob.geometry, excess):
                rows.append((frame.name, to_frame.act(c), r))
        rows = _without_contained(rows)
        return cls([r[0] for r in rows], [r[1] for r in rows], [r[2] for r in rows])

    def describe(self) -> list[dict]:
        """Each sphere as plain values (frame, centre in m, radius in m)."""
        return [
            {"frame": f, "centre": c.tolist(), "radius": float(r)}
            for f, c, r in zip(self.frames, self.centres, self.radii, strict=True)
        ]

    def __repr__(self) -> str:
        return f"RobotSpheres({len(self)} spheres on {len(set(self.frames))} frames)"


def _primitives_only(urdf) -> str:
    """The URDF's text without its mesh collision elements (no mesh file is opened)."""
    import xml.etree.ElementTree as ET

    from afstik.io import read_input_text

    name = str(urdf)
    missing = InputError("urdf", name, "an existing URDF file")
    try:
        root = ET.fromstring(read_input_text(Path(name), missing, FileError))
    except ET.ParseError as exc:
        raise FileError(f"{name}: not valid URDF XML: {exc}") from None
    for link in root.iter("link"):
        for col in link.findall("collision"):
            if col.find("geometry/mesh") is not None:
                link.remove(col)
    return ET.tostring(root, encoding="unicode")


def cylinder_spheres(radius: float, length: float, excess: float = DEFAULT_EXCESS):
    """``(offsets, R)``: the covering spheres' positions along the axis (m, centred on
    the cylinder) and their radius ``R`` (m), as in the module docstring."""
    if length <= 0:
        return np.zeros(1), float(radius)
    half = np.sqrt((radius + excess) ** 2 - radius**2)  # largest s / 2
    k = max(2, int(np.ceil(length / (2.0 * half))) + 1)
    s = length / (k - 1)
    return np.linspace(-length / 2, length / 2, k), float(np.hypot(radius, s / 2))


def _primitive_spheres(shape, excess: float) -> list[tuple[np.ndarray, float]]:
    """The spheres of one coal primitive, in its own frame (cylinders along z)."""
    name = type(shape).__name__
    if name == "Sphere":
        return [(np.zeros(3), float(shape.radius))]
    if name in ("Cylinder", "Capsule"):
        r, half_length = float(shape.radius), float(shape.halfLength)
        offsets, R = cylinder_spheres(r, 2 * half_length, excess)  # a capsule's caps: inside
        return [(np.array([0.0, 0.0, z]), R) for z in offsets]
    return []


def _inside(a, b) -> bool:
    """Sphere ``a`` = (frame, centre, radius) lies inside sphere ``b`` on the same frame."""
    return a[0] == b[0] and float(np.linalg.norm(a[1] - b[1])) + a[2] <= b[2] + 1e-12


def _without_contained(rows):
    """Drop each sphere that lies inside another (of two equal ones, keep the first)."""
    return [
        a
        for i, a in enumerate(rows)
        if not any(
            j != i and _inside(a, b) and (j < i or not _inside(b, a)) for j, b in enumerate(rows)
        )
    ]


def panda_spheres(robot, excess: float = DEFAULT_EXCESS) -> RobotSpheres:
    """The Panda's spheres from example-robot-data's ``panda_collision.urdf`` on
    ``robot.model`` (a URDFRobot of ``load_robot("panda")``)."""
    from afstik.kinematics.urdf import example_robot_data_root

    path = Path(example_robot_data_root()) / "panda_description/urdf/panda_collision.urdf"
    return RobotSpheres.from_urdf(robot.model, path, excess)
