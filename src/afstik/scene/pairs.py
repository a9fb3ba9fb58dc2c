"""Which of the robot's own spheres are checked against each other (self-collision).

Two spheres of [`RobotSpheres`][afstik.scene.body.RobotSpheres] form a pair when

* they move with different joints (spheres on one rigid body keep their distance);
* those joints are not parent and child (adjacent links touch at their joint by
  design);
* their links are not exempted by the robot's SRDF (``<disable_collisions link1=...
  link2=...>``: pairs that MoveIt's setup found adjacent, always in collision in the
  default posture, or never able to collide).

A sphere's link is the frame it is fixed to (the URDF link's frame). For the Panda,
example-robot-data's ``panda.srdf`` leaves links 1 and 2 against link 5 to the
fingers, and link 5 against the fingers: 285 sphere pairs of the 43 spheres.

Example
-------
>>> from afstik.kinematics.urdf import load_robot
>>> from afstik.scene.body import panda_spheres
>>> panda = load_robot("panda")
>>> pairs = self_pairs(panda, panda_spheres(panda))
>>> len(pairs), sorted(pairs.links)[:2]
(285, [('panda_link1', 'panda_hand'), ('panda_link1', 'panda_leftfinger')])
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from afstik.errors import FileError, InputError

__all__ = ["SelfPairs", "self_pairs", "srdf_exemptions", "default_srdf"]


class SelfPairs(NamedTuple):
    """Sphere pairs ``(a[i], b[i])`` (indices into the spheres), and the link pairs they span."""

    a: np.ndarray
    b: np.ndarray
    links: frozenset[tuple[str, str]]

    def __len__(self) -> int:
        return len(self.a)


def default_srdf(robot) -> Path | None:
    """The SRDF that ships with a bundled robot (example-robot-data), or None."""
    from afstik.kinematics.urdf import BUNDLED, example_robot_data_root

    spec = BUNDLED.get(getattr(robot, "name", ""))
    if spec is None or spec.srdf is None:
        return None
    return Path(example_robot_data_root()) / spec.srdf


def srdf_exemptions(path) -> set[frozenset[str]]:
    """The link pairs an SRDF's ``disable_collisions`` elements exempt."""
    import xml.etree.ElementTree as ET

    from afstik.io import read_input_text

    name = str(path)
    text = read_input_text(Path(name), InputError("srdf", name, "an existing SRDF file"), FileError)
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise FileError(f"{name}: not valid SRDF XML: {exc}") from None
    out = set()
    for el in root.iter("disable_collisions"):
        a, b = el.get("link1"), el.get("link2")
        if not a or not b:
            raise FileError(f"{name}: a disable_collisions element without link1 and link2")
        out.add(frozenset((a, b)))
    return out


def self_pairs(robot, spheres, srdf="default") -> SelfPairs:
    """The self-collision pairs of ``spheres`` on ``robot`` (module docstring).

    ``srdf``: a path, ``"default"`` (the bundled robot's, none for others) or None (no
    exemptions beyond the joints').
    """
    model = robot.model
    path = default_srdf(robot) if srdf == "default" else srdf
    exempt = srdf_exemptions(path) if path is not None else set()
    joint = [model.frames[model.getFrameId(f)].parentJoint for f in spheres.frames]
    a, b, links = [], [], set()
    for i in range(len(spheres)):
        for j in range(i + 1, len(spheres)):
            ji, jj = joint[i], joint[j]
            if ji == jj or model.parents[ji] == jj or model.parents[jj] == ji:
                continue
            fi, fj = spheres.frames[i], spheres.frames[j]
            if frozenset((fi, fj)) in exempt:
                continue
            a.append(i)
            b.append(j)
            links.add((fi, fj))
    return SelfPairs(np.array(a, dtype=np.int64), np.array(b, dtype=np.int64), frozenset(links))
