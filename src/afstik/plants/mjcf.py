"""MuJoCo models of afstik's robots: a URDF made loadable, or a planar arm written as MJCF.

URDF robots ([`urdf_for_mujoco`][afstik.plants.mjcf.urdf_for_mujoco])
-------------------------------------
The robot's own URDF is loaded by MuJoCo's URDF importer after four edits:

* ``package://NAME/...`` mesh paths are resolved to files on disk (the
  folders above the URDF, then example-robot-data's installed share folder);
  relative paths are taken from the URDF's folder;
* every ``<visual>`` is dropped, and so is every ``<collision>`` mesh that is
  missing or in a format MuJoCo cannot read (anything but STL, OBJ, MSH);
  links left without geometry are drawn as a thin cylinder to each child
  joint (drawing only: collisions are off, below);
* joints the kinematic model locks (the Panda's fingers) become fixed joints
  at their locked value 0;
* an optional payload (a point mass, drawn as a sphere) is attached to the
  task frame by a fixed joint.

The compiler keeps the URDF's inertias as they are (``inertiafromgeom="false"``,
no balancing), so the MuJoCo model's rigid-body dynamics equal Pinocchio's for
the same URDF (``tests/plants/test_inverse_dynamics.py`` checks it to 1e-9).
Joint ``<dynamics damping friction>`` become MuJoCo's joint damping (N m s/rad)
and friction loss (N m); joint ``<limit lower upper>`` become joint limits.
Contacts are disabled: the arm moves in free space.

Planar arms ([`planar_mjcf`][afstik.plants.mjcf.planar_mjcf])
---------------------------------
The paper gives link lengths only. afstik's MuJoCo model of a planar arm
(``planar2``, ``planar3`` or any [`PlanarArm`][afstik.kinematics.planar.PlanarArm])
makes each link ``i`` a uniform solid rod of length ``a_i`` (m) and radius
``r = 0.02`` m with mass ``m_i = 1 kg/m * a_i`` (1 kg for the paper's 1 m
links), its centre of mass at ``a_i / 2`` along the link, and principal
inertias about the centre of mass

    I_axial = m_i r^2 / 2,    I_transverse = m_i (3 r^2 + a_i^2) / 12   (kg m^2)

The arm moves in the horizontal x-y plane about vertical hinge axes, so
gravity exerts no joint torque. Joint damping and friction are 0 unless given.
The task frame sits at the tip of the last link, x along the link.

Payloads
--------
A payload is a point mass ``M`` (kg) at ``c`` (m, task-frame axes) from the
task frame's origin, given the inertia of a solid sphere of radius 0.02 m,
``2/5 M r^2`` (kg m^2), so that MuJoCo accepts it.

Example
-------
>>> from afstik.kinematics import planar2
>>> from afstik.plants.mjcf import planar_mjcf
>>> xml = planar_mjcf(planar2(), payload=0.5)
>>> xml.count("<joint"), 'mass="0.5"' in xml
(2, True)
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from afstik._extras import require_extra
from afstik.errors import AfstikError, InputError, check_finite, check_vector
from afstik.kinematics.urdf import example_robot_data_root

__all__ = [
    "LINK_DENSITY",
    "LINK_RADIUS",
    "PAYLOAD_RADIUS",
    "MuJoCoModelError",
    "planar_mjcf",
    "urdf_for_mujoco",
    "compile_model",
    "link_inertia",
]

#: Mass per metre of a planar arm's links (kg/m).
LINK_DENSITY = 1.0
#: Radius of a planar arm's rod-shaped links (m).
LINK_RADIUS = 0.02
#: Radius of the sphere whose inertia a payload point mass is given (m).
PAYLOAD_RADIUS = 0.02
#: Mesh formats MuJoCo's compiler reads.
MESH_FORMATS = (".stl", ".obj", ".msh")


class MuJoCoModelError(AfstikError, ValueError):
    """MuJoCo cannot build or compile the robot's model."""


def link_inertia(length: float) -> tuple[float, np.ndarray]:
    """Mass (kg) and principal inertias (kg m^2, axial first) of a planar link of ``length`` m."""
    m = LINK_DENSITY * length
    r = LINK_RADIUS
    return m, np.array(
        [m * r * r / 2, m * (3 * r * r + length**2) / 12, m * (3 * r * r + length**2) / 12]
    )


def _payload_inertia(mass: float) -> float:
    return 0.4 * mass * PAYLOAD_RADIUS**2


def _check_payload(payload: float, payload_com) -> tuple[float, np.ndarray]:
    payload = check_finite("payload", payload)
    if payload < 0:
        raise InputError("payload", payload, "a mass >= 0 kg")
    com = check_vector("payload_com", payload_com if payload_com is not None else (0, 0, 0), 3)
    return payload, com


def _fmt(v) -> str:
    return " ".join(f"{float(x):.17g}" for x in np.atleast_1d(v))


def planar_mjcf(
    arm,
    *,
    payload: float = 0.0,
    payload_com=None,
    damping: float = 0.0,
    friction: float = 0.0,
) -> str:
    """MJCF text of a planar arm (see the module docstring for masses and inertias).

    Parameters
    ----------
    arm : PlanarArm
        Link lengths ``a_i`` (m); its joint offsets are ignored (the plant is
        the nominal arm).
    payload : float
        Point mass at the task frame (kg), 0 for none.
    payload_com : array_like (3,), optional
        Its position in the task frame (m, x along the last link).
    damping, friction : float
        Joint damping (N m s/rad) and friction loss (N m) of every joint.
    """
    payload, com = _check_payload(payload, payload_com)
    a = np.asarray(arm.a, dtype=float)
    reach = float(a.sum())
    lines = [
        f'<mujoco model="{arm.name}">',
        '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
        '  <option timestep="0.001"/>',
        '  <visual><global offwidth="1280" offheight="960"/></visual>',
        "  <worldbody>",
        f'    <light pos="0 0 {2 * reach:g}" dir="0 0 -1" directional="true"/>',
        f'    <geom name="floor" type="plane" size="{1.3 * reach:g} {1.3 * reach:g} 0.1" '
        'pos="0 0 -0.05" rgba="0.85 0.87 0.9 1"/>',
    ]
    indent = "    "
    for i, ai in enumerate(a):
        m, inertia = link_inertia(ai)
        pos = "0 0 0" if i == 0 else f"{a[i - 1]:.17g} 0 0"
        lines += [
            f'{indent}<body name="link{i + 1}" pos="{pos}">',
            f'{indent}  <joint name="joint{i + 1}" type="hinge" axis="0 0 1" '
            f'damping="{damping:.17g}" frictionloss="{friction:.17g}"/>',
            f'{indent}  <inertial pos="{ai / 2:.17g} 0 0" mass="{m:.17g}" '
            f'diaginertia="{_fmt(inertia)}"/>',
            f'{indent}  <geom type="capsule" fromto="0 0 0 {ai:.17g} 0 0" '
            f'size="{LINK_RADIUS:g}" rgba="0.35 0.45 0.7 1"/>',
        ]
        indent += "  "
    last = a[-1]
    lines.append(f'{indent}<site name="task_frame" pos="{last:.17g} 0 0" size="0.03"/>')
    if payload > 0:
        ip = _payload_inertia(payload)
        lines += [
            f'{indent}<body name="payload" pos="{last:.17g} 0 0">',
            f'{indent}  <inertial pos="{_fmt(com)}" mass="{payload:.17g}" '
            f'diaginertia="{_fmt([ip, ip, ip])}"/>',
            f'{indent}  <geom type="sphere" pos="{_fmt(com)}" size="{PAYLOAD_RADIUS * 2:g}" '
            'rgba="0.8 0.5 0.1 1"/>',
            f"{indent}</body>",
        ]
    for _ in a:
        indent = indent[:-2]
        lines.append(f"{indent}</body>")
    lines += ["  </worldbody>", "</mujoco>", ""]
    return "\n".join(lines)


# -- URDF ------------------------------------------------------------------
def _resolve_mesh(filename: str, urdf_dir: Path, roots: list[Path]) -> Path | None:
    if filename.startswith("package://"):
        rest = filename[len("package://") :]
        pkg, _, sub = rest.partition("/")
        for root in roots:
            for cand in (root / pkg / sub, root / sub):
                if cand.is_file():
                    return cand
        return None
    if filename.startswith("file://"):
        filename = filename[len("file://") :]
    p = Path(filename)
    p = p if p.is_absolute() else urdf_dir / p
    return p if p.is_file() else None


def _package_roots(urdf_path: Path) -> list[Path]:
    roots = list(urdf_path.resolve().parents)
    try:
        erd = example_robot_data_root()
        roots += [erd.parent.parent, erd.parent]  # .../share and .../share/example-robot-data
    except AfstikError:
        pass
    return roots


def _rpy_of_z(u: np.ndarray) -> str:
    """URDF ``rpy`` turning the z axis onto the unit vector ``u``."""
    pitch = math.atan2(math.hypot(u[0], u[1]), u[2])
    yaw = math.atan2(u[1], u[0])
    return f"0 {pitch:.17g} {yaw:.17g}"


def urdf_for_mujoco(robot, *, payload: float = 0.0, payload_com=None) -> str:
    """The robot's URDF text, edited as the module docstring says, for MuJoCo's importer.

    Parameters
    ----------
    robot : URDFRobot
        A robot from [`load_robot`][afstik.kinematics.urdf.load_robot] (which records
        its URDF file and locked joints).
    payload : float
        Point mass at the task frame (kg), 0 for none.
    payload_com : array_like (3,), optional
        Its position in the task frame's axes (m).
    """
    payload, com = _check_payload(payload, payload_com)
    path = getattr(robot, "urdf_path", None)
    if path is None:
        raise InputError(
            "robot", robot.name, "a robot from load_robot() (its URDF file must be known)"
        )
    path = Path(path)
    try:
        tree = ET.parse(path)
    except (ET.ParseError, OSError) as exc:
        raise MuJoCoModelError(f"cannot read URDF {path} for MuJoCo: {exc}") from None
    root = tree.getroot()
    roots = _package_roots(path)
    links = {lk.get("name"): lk for lk in root.findall("link")}
    for link in links.values():
        for v in link.findall("visual"):
            link.remove(v)
        for c in link.findall("collision"):
            mesh = c.find("geometry/mesh")
            if mesh is None:
                continue
            found = _resolve_mesh(mesh.get("filename", ""), path.parent, roots)
            if found is None or found.suffix.lower() not in MESH_FORMATS:
                link.remove(c)
            else:
                mesh.set("filename", str(found))
    joints = root.findall("joint")
    locked = set(getattr(robot, "locked_joints", ()) or ())
    for j in joints:
        if j.get("name") in locked:
            j.set("type", "fixed")
            for tag in ("limit", "dynamics", "axis", "mimic"):
                for el in j.findall(tag):
                    j.remove(el)
    # Links left bare: a thin cylinder from the link's origin to each child joint.
    for j in joints:
        parent_el = j.find("parent")
        bare = links.get(parent_el.get("link", "")) if parent_el is not None else None
        if bare is None or bare.find("collision") is not None:
            continue
        o = j.find("origin")
        xyz = np.array(
            [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
        )
        length = float(np.linalg.norm(xyz))
        if length < 1e-6:
            continue
        col = ET.SubElement(bare, "collision")
        ET.SubElement(col, "origin", {"xyz": _fmt(xyz / 2), "rpy": _rpy_of_z(xyz / length)})
        geo = ET.SubElement(col, "geometry")
        ET.SubElement(geo, "cylinder", {"radius": "0.02", "length": f"{length:.17g}"})
    if payload > 0:
        _add_payload(root, robot, joints, payload, com)
    mj = root.find("mujoco")
    if mj is None:
        mj = ET.SubElement(root, "mujoco")
    comp = mj.find("compiler")
    if comp is None:
        comp = ET.SubElement(mj, "compiler")
    for key, value in {
        "discardvisual": "true",
        "fusestatic": "true",
        "strippath": "false",
        "inertiafromgeom": "false",
        "balanceinertia": "false",
    }.items():
        comp.set(key, value)
    return ET.tostring(root, encoding="unicode")


def _add_payload(root, robot, joints, payload: float, com: np.ndarray) -> None:
    pin = robot._pin
    frame = robot.model.frames[robot.frame_id]
    j = frame.parentJoint
    if j == 0:
        raise InputError("payload", payload, f"a task frame that moves ({robot.frame} is fixed)")
    jname = robot.model.names[j]
    child = next((jt.find("child").get("link") for jt in joints if jt.get("name") == jname), None)
    if child is None:  # pragma: no cover - Pinocchio names joints after the URDF
        raise MuJoCoModelError(f"joint {jname} of the task frame is not in the URDF")
    M = frame.placement
    rpy = pin.rpy.matrixToRpy(M.rotation)
    ip = _payload_inertia(payload)
    link = ET.SubElement(root, "link", {"name": "afstik_payload"})
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "origin", {"xyz": _fmt(com), "rpy": "0 0 0"})
    ET.SubElement(inertial, "mass", {"value": f"{payload:.17g}"})
    ET.SubElement(
        inertial,
        "inertia",
        {
            "ixx": f"{ip:.17g}",
            "iyy": f"{ip:.17g}",
            "izz": f"{ip:.17g}",
            "ixy": "0",
            "ixz": "0",
            "iyz": "0",
        },
    )
    col = ET.SubElement(link, "collision")
    ET.SubElement(col, "origin", {"xyz": _fmt(com), "rpy": "0 0 0"})
    geo = ET.SubElement(col, "geometry")
    ET.SubElement(geo, "sphere", {"radius": f"{2 * PAYLOAD_RADIUS:g}"})
    joint = ET.SubElement(root, "joint", {"name": "afstik_payload_joint", "type": "fixed"})
    ET.SubElement(joint, "parent", {"link": child})
    ET.SubElement(joint, "child", {"link": "afstik_payload"})
    ET.SubElement(joint, "origin", {"xyz": _fmt(M.translation), "rpy": _fmt(rpy)})


def compile_model(xml: str, what: str):
    """Compile MJCF or URDF text into a ``mujoco.MjModel``; errors become one line.

    ``what`` names the source in the message (for example the URDF path).
    Contacts are disabled in the compiled model.
    """
    mujoco = require_mujoco()
    try:
        model = mujoco.MjModel.from_xml_string(xml)
    except ValueError as exc:
        reason = " ".join(str(exc).split())
        raise MuJoCoModelError(f"MuJoCo cannot compile {what}: {reason}") from None
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, 1280)
    model.vis.global_.offheight = max(model.vis.global_.offheight, 960)
    return model


def require_mujoco():
    """Import and return [`mujoco`][afstik.plants.mujoco], or explain how to install it."""
    return require_extra("mujoco", "mujoco", "the MuJoCo plant needs MuJoCo")
