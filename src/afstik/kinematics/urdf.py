"""URDF robots through Pinocchio: a spatial [`Kinematics`][afstik.kinematics.base.Kinematics]
backend.

Needs the optional extra ``afstik[robots]`` (``pin``, ``example-robot-data``,
``scipy``). The robot is a URDF file, or a bundled example robot by name
(``panda``, ``ur5``, from the URDFs example-robot-data ships).

Task space
----------
The six candidate task axes are ``x, y, z, rx, ry, rz``:

* ``x, y, z`` (m): the position ``p`` of the chosen frame's origin in the
  world frame.
* ``rx, ry, rz`` (rad): the rotation vector ``r = log(R R_ref^T)`` of the
  frame's orientation ``R`` relative to a reference orientation ``R_ref``, in
  world axes. ``R_ref`` is the frame's orientation at the robot's reference
  posture (so plots stay away from the ``|r| = pi`` branch cut of the log
  map, where e.g. the Panda's downward-pointing hand sits).

A task is ``"position"`` (x, y, z), ``"pose"`` (all six) or any subset of
the six names.

Jacobians are Pinocchio's frame Jacobian and its time variation in the
``LOCAL_WORLD_ALIGNED`` frame: the rows are the linear velocity of the frame
origin (m/s) and the angular velocity ``w`` (rad/s), both in world axes, per
joint velocity. So for the angular rows the task "velocity" ``J qd`` is
``w``, and trajectories give the desired angular velocity ``w_d`` and
acceleration ``dw_d/dt`` (rad/s, rad/s^2) in those rows.

Orientation error
-----------------
With all three angular axes in the task, the error is the log map

    e_R = log(R_d R^T)          (rad, world axes; R_d = exp(r_d) R_ref)

which is independent of ``R_ref``. ``orientation_error`` chooses its rate
([`afstik.kinematics.so3`][afstik.kinematics.so3] has the equations):

* ``"exact"`` (default): ``e_R' = Jlog3(E) (E^T w_d - w)`` with
  ``E = R_d R^T``, and the closed-loop step asks for the angular acceleration
  that gives exactly ``e_R'' = -v`` (Pinocchio's ``log3``, ``Jlog3``,
  ``Hlog3``, ``Jexp3``).
* ``"approx"``: ``e_R' ~ w_d - w`` and ``dw/dt = dw_d/dt + v``; the two agree
  to first order in ``|e_R|``, and their components along ``e_R`` agree
  exactly (so ``d|e_R|/dt`` is exact). The PD law ``Kd (w_d - w) + Kp e_R``
  is then the standard geodesic PD on SO(3), whose energy
  ``Kp |e_R|^2 / 2 + |w_d - w|^2 / 2`` does not increase for a constant
  ``R_d``.

With only one or two of ``rx, ry, rz`` the components of a rotation vector
no longer separate; the error is then the plain difference ``r_d - r`` of
the selected components, accurate while ``|r|`` (the rotation away from
``R_ref``) stays small.

Example
-------
>>> import numpy as np
>>> from afstik.kinematics.urdf import load_robot
>>> panda = load_robot("panda", task="position")        # doctest: +SKIP
>>> panda.fk(panda.q_ref).round(3)                      # doctest: +SKIP
array([0.307, 0.   , 0.487])
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, distribution
from pathlib import Path

import numpy as np

from afstik._extras import require_extra
from afstik.errors import AfstikError, InputError, check_choice, check_vector
from afstik.kinematics.base import ErrorTerms, Kinematics
from afstik.kinematics.so3 import ORIENTATION_ERRORS, exact_error_terms

__all__ = [
    "URDFRobot",
    "RobotModelError",
    "BUNDLED",
    "TASK_AXES",
    "load_robot",
    "with_tool_offset",
    "parse_task",
    "example_robot_data_root",
    "require_pinocchio",
    "working_posture",
    "example_arms",
]

#: The six task axes of a spatial robot, in row order of the LWA Jacobian.
TASK_AXES = ("x", "y", "z", "rx", "ry", "rz")


class RobotModelError(AfstikError, ValueError):
    """A robot description cannot be loaded (parse error, unsupported joints)."""


def require_pinocchio():
    """Import and return `pinocchio`, or explain how to install it."""
    return require_extra(
        "pinocchio", "robots", "URDF robots need Pinocchio", "pin, example-robot-data, scipy"
    )


def example_robot_data_root() -> Path:
    """Folder holding example-robot-data's ``*_description`` robot folders."""
    try:
        dist = distribution("example-robot-data")
    except PackageNotFoundError:
        raise AfstikError(
            "the bundled robots need example-robot-data: pip install 'afstik[robots]'"
        ) from None
    root = Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))
    if not root.is_dir():  # pragma: no cover - older packagings with a Python module
        try:
            from example_robot_data.path import EXAMPLE_ROBOT_DATA_MODEL_DIR

            root = Path(EXAMPLE_ROBOT_DATA_MODEL_DIR)
        except ImportError:
            pass
    if not root.is_dir():  # pragma: no cover
        raise AfstikError(f"example-robot-data is installed but {root} does not exist")
    return root


@dataclass(frozen=True)
class Bundled:
    """An example robot: URDF, default frame, locked joints, reference posture."""

    urdf: str
    frame: str
    locked: tuple[str, ...] = ()
    srdf: str | None = None
    posture: str | None = None  # name of the SRDF group_state
    q_ref: tuple[float, ...] | None = None  # used when there is no SRDF posture
    note: str = ""


#: Example robots by name. Reference postures: the Panda's is the SRDF
#: ``default`` state of example-robot-data, ``[0, -pi/4, 0, -3pi/4, 0, pi/2,
#: pi/4]`` rad (fingers locked at 0 m). The UR5's SRDF has none, and its zero
#: posture is a stretched-out singular arm, so afstik uses the common "home"
#: posture ``[0, -pi/2, pi/2, -pi/2, -pi/2, 0]`` rad (elbow bent, tool down).
BUNDLED = {
    "panda": Bundled(
        urdf="panda_description/urdf/panda.urdf",
        frame="panda_hand_tcp",
        locked=("panda_finger_joint1", "panda_finger_joint2"),
        srdf="panda_description/srdf/panda.srdf",
        posture="default",
        note="Franka Emika Panda, 7 joints, fingers locked",
    ),
    "ur5": Bundled(
        urdf="ur_description/urdf/ur5_robot.urdf",
        frame="tool0",
        q_ref=(0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, -np.pi / 2, 0.0),
        note="Universal Robots UR5, 6 joints",
    ),
}


def parse_task(task) -> tuple[str, ...]:
    """Task axes from ``"position"``, ``"pose"``, or names such as ``"x,y,z,rz"``.

    The axes come back in the canonical order x, y, z, rx, ry, rz.
    """
    if isinstance(task, str):
        if task == "position":
            return TASK_AXES[:3]
        if task == "pose":
            return TASK_AXES
        names = [s.strip() for s in task.split(",")]
    else:
        names = [str(s).strip() for s in task]
    allowed = "position, pose, or a comma-separated subset of x, y, z, rx, ry, rz"
    if not names or any(n not in TASK_AXES for n in names) or len(set(names)) != len(names):
        raise InputError("task", task, allowed)
    return tuple(a for a in TASK_AXES if a in names)


@contextlib.contextmanager
def _captured_stderr():
    """Capture what C++ code writes to file descriptor 2 (urdfdom's messages)."""
    box = {"text": ""}
    try:
        fd = os.dup(2)
    except OSError:  # pragma: no cover - no stderr
        yield box
        return
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield box
        finally:
            os.dup2(fd, 2)
            os.close(fd)
            tmp.seek(0)
            box["text"] = tmp.read().decode("utf-8", "replace")


def _parser_reason(stderr_text: str, exc: Exception) -> str:
    """One line from urdfdom's 'Error: ...' messages, else the exception text."""
    reasons = []
    for line in stderr_text.splitlines():
        m = re.match(r"\s*Error:\s*(.*)", line)
        if m and m.group(1).strip():
            reasons.append(m.group(1).strip())
    text = "; ".join(reasons) if reasons else str(exc)
    return " ".join(text.split())


def _build_model(pin, path: Path):
    if not path.is_file():
        raise InputError("robot", str(path), "panda, ur5, or the path of an existing URDF file")
    with _captured_stderr() as box:
        try:
            model = pin.buildModelFromUrdf(str(path))
            err = None
        except (ValueError, RuntimeError) as exc:
            model, err = None, exc
    if err is not None:
        raise RobotModelError(
            f"cannot parse URDF {path}: {_parser_reason(box['text'], err)}"
        ) from None
    return model


class URDFRobot(Kinematics):
    """A fixed-base serial robot from a Pinocchio model, with one task frame.

    Parameters
    ----------
    model : pinocchio.Model
        Kinematic model; every joint has one degree of freedom: revolute,
        prismatic, or continuous (an unbounded revolute joint, which
        Pinocchio stores as ``(cos q, sin q)``; afstik's ``q`` keeps its
        angle, see [`URDFRobot.configuration`][afstik.kinematics.urdf.URDFRobot.configuration]).
    frame : str
        Name of the task frame (a link, joint or fixed frame of the model).
    task : str or sequence of str
        ``"position"``, ``"pose"`` or a subset of ``x, y, z, rx, ry, rz``.
    q_ref : array_like, optional
        Reference posture (rad or m); default the neutral configuration,
        moved to mid-range on joints whose limits exclude 0.
    name : str, optional
        Identifier used in results.
    orientation_error : {"exact", "approx"}
        Rate of the full-orientation error (module docstring); default
        ``"exact"``. Ignored unless rx, ry and rz are all task axes.

    Attributes
    ----------
    q_ref : reference posture; ``R_ref`` is the frame orientation there.
    lower, upper : joint position limits from the URDF (rad or m); ``-inf, inf``
        on continuous joints (no position limit).
    continuous : (n,) bool, which joints are continuous.
    velocity_limit : joint speed limits from the URDF (rad/s or m/s).
    """

    #: Where the model came from (set by [`load_robot`][afstik.kinematics.urdf.load_robot]), for
    #: plants that load the same URDF elsewhere (MuJoCo); None for a model built in memory.
    urdf_path: Path | None = None
    locked_joints: tuple[str, ...] = ()

    def __init__(
        self,
        model,
        frame: str,
        task="position",
        q_ref=None,
        name: str | None = None,
        orientation_error: str = "exact",
    ):
        pin = require_pinocchio()
        self.orientation_error = check_choice(
            "orientation_error", orientation_error, ORIENTATION_ERRORS
        )
        self._pin = pin
        many = [str(model.names[j]) for j in range(1, model.njoints) if model.joints[j].nv != 1]
        if many:
            raise RobotModelError(
                f"robot {model.name!r} has joints with more than one degree of freedom "
                f"({', '.join(many)}: spherical, planar or free-flyer); afstik supports "
                "revolute, continuous and prismatic joints only"
            )
        if model.nv < 1:
            raise RobotModelError(f"robot {model.name!r} has no movable joint")
        self.model = model
        self.data = model.createData()
        names = [f.name for f in model.frames]
        if not model.existFrame(frame):
            raise InputError("frame", frame, "one of the frames of the robot: " + ", ".join(names))
        self.frame = frame
        self.frame_id = model.getFrameId(frame)
        self.axes = parse_task(task)
        self.task = (
            "position"
            if self.axes == TASK_AXES[:3]
            else "pose"
            if self.axes == TASK_AXES
            else ",".join(self.axes)
        )
        self.n_joints = model.nv
        self.name = name or model.name
        self.joint_names = tuple(model.names[1:])
        joints = [model.joints[j] for j in range(1, model.njoints)]
        self._iv = np.array([jm.idx_v for jm in joints], dtype=np.int64)
        self._iq = np.array([jm.idx_q for jm in joints], dtype=np.int64)
        two = np.array([jm.nq == 2 for jm in joints], dtype=bool)
        self.continuous = np.zeros(model.nv, dtype=bool)
        self.continuous[self._iv[two]] = True
        # (v index, q index) of the one-coordinate joints and of the continuous ones
        self._plain = (self._iv[~two], self._iq[~two])
        self._unbounded = (self._iv[two], self._iq[two]) if two.any() else None
        lower_q = np.array(model.lowerPositionLimit, dtype=float)
        upper_q = np.array(model.upperPositionLimit, dtype=float)
        self.lower = np.full(model.nv, -np.inf)
        self.upper = np.full(model.nv, np.inf)
        self.lower[self._plain[0]] = lower_q[self._plain[1]]
        self.upper[self._plain[0]] = upper_q[self._plain[1]]
        self.velocity_limit = np.array(model.velocityLimit, dtype=float)
        if q_ref is None:
            q_ref = np.zeros(self.n_joints)
            bad = (q_ref < self.lower) | (q_ref > self.upper)
            q_ref[bad] = 0.5 * (self.lower[bad] + self.upper[bad])
        self.q_ref = check_vector("q_ref", q_ref, self.n_joints).copy()
        self._rows = np.array([TASK_AXES.index(a) for a in self.axes])
        self._rot = [i for i, a in enumerate(self.axes) if a.startswith("r")]
        self._rot_full = len(self._rot) == 3
        self._rot_sl = slice(self._rot[0], self._rot[0] + 3) if self._rot_full else None
        self._LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        self.R_ref = np.eye(3)
        self.R_ref = self.placement(self.q_ref)[1]
        self._reach_centre, self._reach = self._reach_sphere()
        self._check_task_axes()

    def _check_task_axes(self, samples: int = 8) -> None:
        """Refuse task axes that no joint can move (a Jacobian row zero everywhere)."""
        rng = np.random.default_rng(0)
        lo = np.clip(np.nan_to_num(self.lower, neginf=-np.pi), -np.pi, np.pi)
        hi = np.maximum(np.clip(np.nan_to_num(self.upper, posinf=np.pi), -np.pi, np.pi), lo)
        qs = [self.q_ref] + [rng.uniform(lo, hi) for _ in range(samples)]
        moving = np.zeros(self.n_axes, dtype=bool)
        for q in qs:
            moving |= np.abs(self.jacobian(q)).max(axis=1) > 1e-9
        if not moving.all():
            dead = [a for a, ok in zip(self.axes, moving, strict=True) if not ok]
            alive = [a for a, ok in zip(self.axes, moving, strict=True) if ok]
            raise InputError(
                "task",
                self.task,
                f"axes this robot can move; no joint moves {', '.join(dead)} of frame "
                f"{self.frame} (try --task {','.join(alive) or 'a subset of x,y,z,rx,ry,rz'})",
            )

    # -- Pinocchio calls --------------------------------------------------
    def configuration(self, q) -> np.ndarray:
        """Pinocchio's configuration vector (size ``model.nq``) of joint coordinates ``q``.

        afstik's state keeps one coordinate per joint (``q`` of size ``nv``: rad
        or m). Pinocchio stores a continuous joint's angle ``q_j`` as the pair
        ``(cos q_j, sin q_j)``; every other joint's coordinate is copied. With
        no continuous joint this is ``q`` itself (as a float array), so every
        Pinocchio call of afstik (this class and the compiled step) goes
        through here.

        >>> from afstik.kinematics.urdf import load_robot               # doctest: +SKIP
        >>> kinova = load_robot("kinova.urdf")                          # doctest: +SKIP
        >>> kinova.configuration(np.zeros(6)).size                      # doctest: +SKIP
        9
        """
        q = np.asarray(q, dtype=float)
        if self._unbounded is None:
            return q
        out = np.empty(self.model.nq)
        out[self._plain[1]] = q[self._plain[0]]
        iv, iq = self._unbounded
        out[iq] = np.cos(q[iv])
        out[iq + 1] = np.sin(q[iv])
        return out

    def coordinates(self, q_pin) -> np.ndarray:
        """Joint coordinates ``q`` (size ``nv``; angles in (-pi, pi] on continuous joints)
        of a Pinocchio configuration ``q_pin`` (size ``nq``): the inverse of `configuration`."""
        q_pin = np.asarray(q_pin, dtype=float)
        q = np.empty(self.n_joints)
        q[self._plain[0]] = q_pin[self._plain[1]]
        if self._unbounded is not None:
            iv, iq = self._unbounded
            q[iv] = np.arctan2(q_pin[iq + 1], q_pin[iq])
        return q

    def placement(self, q) -> tuple[np.ndarray, np.ndarray]:
        """Frame position ``p`` (m) and rotation ``R`` (world axes) at ``q``."""
        pin = self._pin
        pin.forwardKinematics(self.model, self.data, self.configuration(q))
        M = pin.updateFramePlacement(self.model, self.data, self.frame_id)
        return M.translation.copy(), M.rotation.copy()

    def _coords(self, p, R) -> np.ndarray:
        if not self._rot:
            return p[self._rows]
        r = self._pin.log3(R @ self.R_ref.T)
        return np.concatenate([p, r])[self._rows]

    def fk(self, q):
        p, R = self.placement(q)
        return self._coords(p, R)

    def _six(self, J) -> np.ndarray:
        """A Pinocchio 6 x nv matrix as such: with one joint, eigenpy returns shape (6,)."""
        return np.asarray(J).reshape(6, self.n_joints)

    def jacobian(self, q):
        J = self._pin.computeFrameJacobian(
            self.model, self.data, self.configuration(q), self.frame_id, self._LWA
        )
        return self._six(J)[self._rows]

    def jacobian_dot(self, q, qd):
        return self.evaluate(q, qd)[2]

    def evaluate(self, q, qd):
        pin, model, data, fid = self._pin, self.model, self.data, self.frame_id
        # One pass: joint placements, joint Jacobians and their time variation.
        pin.computeJointJacobiansTimeVariation(
            model, data, self.configuration(q), np.asarray(qd, dtype=float)
        )
        M = pin.updateFramePlacement(model, data, fid)
        J = self._six(pin.getFrameJacobian(model, data, fid, self._LWA))
        Jdot = self._six(pin.getFrameJacobianTimeVariation(model, data, fid, self._LWA))
        rows = self._rows
        return self._coords(M.translation, M.rotation), J[rows], Jdot[rows]

    # -- task error -------------------------------------------------------
    def task_error(self, x_d, x):
        e = np.asarray(x_d, dtype=float) - np.asarray(x, dtype=float)
        if self._rot_full:
            pin, s = self._pin, self._rot_sl
            # exp(r_d) exp(r)^T = R_d R_ref^T R_ref R^T = R_d R^T
            e[s] = pin.log3(pin.exp3(np.asarray(x_d[s], dtype=float)) @ pin.exp3(x[s]).T)
        return e

    @property
    def exact_orientation(self) -> bool:
        """True when `error_terms` uses the exact SO(3) rates (full orientation task).

        A compiled step that implements only ``e_dot = xd_d - J qd`` must not
        stand in for this model's readable step when this is True.
        """
        return self._rot_full and self.orientation_error == "exact"

    def error_terms(self, x_d, xd_d, xdd_d, x, J, qd):
        if not self.exact_orientation:
            return super().error_terms(x_d, xd_d, xdd_d, x, J, qd)
        pin, s = self._pin, self._rot_sl
        # Positions: plain differences. Orientation: eqs. (1)-(5) of afstik.kinematics.so3,
        # with R_d R^T = exp(r_d) exp(r)^T (R_ref cancels) and w = J_ang qd.
        e = np.asarray(x_d, dtype=float) - np.asarray(x, dtype=float)
        e_dot = xd_d - J @ qd
        offset = np.array(xdd_d, dtype=float)
        R_d = pin.exp3(np.asarray(x_d[s], dtype=float))
        R = pin.exp3(np.asarray(x[s], dtype=float))
        w = J[s] @ qd
        e[s], e_dot[s], G, offset[s] = exact_error_terms(R_d, R, xd_d[s], xdd_d[s], w)
        gain = np.eye(e.size)
        gain[s, s] = G
        return ErrorTerms(e, e_dot, offset, gain)

    @property
    def rows(self) -> tuple[int, ...]:
        """Indices of the task axes among x, y, z, rx, ry, rz."""
        return tuple(int(i) for i in self._rows)

    def rotation_vector(self, R) -> np.ndarray:
        """Task coordinates ``r = log(R R_ref^T)`` (rad) of a world orientation ``R``."""
        return self._pin.log3(np.asarray(R, dtype=float) @ self.R_ref.T)

    def rotation(self, r) -> np.ndarray:
        """World orientation ``R = exp(r) R_ref`` of rotation-vector coordinates ``r`` (rad)."""
        return self._pin.exp3(np.asarray(r, dtype=float)) @ self.R_ref

    # -- workspace --------------------------------------------------------
    def _reach_sphere(self):
        """Centre (first joint, m) and radius (m) of a sphere holding the workspace.

        The radius is the sum of the distances between consecutive joint
        origins on the chain to the task frame, plus the frame's offset from
        its joint (prismatic strokes added): a necessary condition only.
        """
        pin, model = self._pin, self.model
        data = model.createData()
        pin.forwardKinematics(model, data, self.configuration(self.q_ref))
        pin.updateFramePlacement(model, data, self.frame_id)
        chain, j = [], model.frames[self.frame_id].parentJoint
        while j > 0:
            chain.append(j)
            j = model.parents[j]
        chain = chain[::-1]
        if not chain:
            return np.zeros(3), 0.0
        pts = [data.oMi[j].translation for j in chain] + [data.oMf[self.frame_id].translation]
        reach = float(sum(np.linalg.norm(b - a) for a, b in zip(pts[:-1], pts[1:], strict=True)))
        for j in chain:
            if "P" in model.joints[j].shortname():
                i = model.joints[j].idx_v
                reach += float(abs(self.upper[i] - self.lower[i]))
        return np.array(pts[0], dtype=float), reach

    @property
    def reach(self) -> float:
        """Radius (m) of the sphere around the first joint that holds the workspace."""
        return self._reach

    def reachable(self, x_d):
        x_d = np.atleast_2d(np.asarray(x_d, dtype=float))
        if not all(a in self.axes for a in ("x", "y", "z")):
            return np.ones(x_d.shape[0], dtype=bool), "no workspace bound is known"
        p = x_d[:, [self.axes.index(a) for a in ("x", "y", "z")]]
        d = np.linalg.norm(p - self._reach_centre, axis=1)
        ok = d <= self._reach + 1e-9
        c = ", ".join(f"{v:.3g}" for v in self._reach_centre)
        reason = (
            f"the {self.frame} frame must stay within {self._reach:.4g} m of the first "
            f"joint at ({c}) m"
        )
        if not np.all(ok):
            reason += f", but is {d[int(np.argmin(ok))]:.4g} m away"
        return ok, reason

    def describe(self):
        return (
            f"{self.name}: URDF robot, {self.n_joints} joints, frame {self.frame}, "
            f"task {', '.join(self.axes)}"
        )


def example_arms(fewest: int = 5, most: int = 7) -> list[Path]:
    """example-robot-data's URDFs with ``fewest`` to ``most`` movable joints, all revolute or
    continuous (the arms, and a biped's two legs); a file that is not XML is listed too.

    Read from the URDF text, not through Pinocchio, so that a file Pinocchio
    cannot load is still listed (and its load error shows).
    """
    found = []
    for path in sorted(example_robot_data_root().rglob("*.urdf")):
        try:
            kinds = [j.get("type") for j in ET.parse(path).getroot().findall("joint")]
        except ET.ParseError:
            found.append(path)
            continue
        moving = [k for k in kinds if k != "fixed"]
        if fewest <= len(moving) <= most and set(moving) <= {"revolute", "continuous"}:
            found.append(path)
    return found


def working_posture(robot: URDFRobot, samples: int = 256, seed: int = 0) -> np.ndarray:
    """A start posture (rad or m) where the frame moves freely, for an arm afstik does not name.

    ``robot.q_ref`` when the smallest singular value ``s_min`` of its position
    Jacobian (m/rad) is at least ``0.1 r`` (``r`` the arm's reach sphere
    radius, m); otherwise the posture of largest ``s_min`` among ``q_ref``
    and ``samples`` postures drawn (seeded, so the choice is repeatable)
    from the central half of every joint range (``[-pi/2, pi/2]`` on a
    continuous joint). Mid-range or zero postures of many URDFs are
    stretched out or folded flat (singular); this one is bent.
    """
    rows = [i for i, a in enumerate(robot.axes) if a in ("x", "y", "z")]

    def s_min(q) -> float:
        if not rows:
            return 0.0
        return float(np.linalg.svd(robot.jacobian(q)[rows], compute_uv=False)[-1])

    best, score = robot.q_ref.copy(), s_min(robot.q_ref)
    if score >= 0.1 * robot.reach or not rows:
        return best
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    mid, half = 0.5 * (lo + hi), 0.25 * (hi - lo)
    rng = np.random.default_rng(seed)
    for _ in range(samples):
        q = mid + rng.uniform(-half, half)
        s = s_min(q)
        if s > score:
            best, score = q, s
    return best


def load_robot(
    robot: str,
    frame: str | None = None,
    task="position",
    locked_joints=None,
    q_ref=None,
    orientation_error: str = "exact",
) -> URDFRobot:
    """Load a bundled robot (``"panda"``, ``"ur5"``) or a URDF file path.

    Parameters
    ----------
    robot : str
        ``"panda"``, ``"ur5"`` or the path of a ``.urdf`` file.
    frame : str, optional
        Task frame; default ``panda_hand_tcp`` (Panda), ``tool0`` (UR5), or the
        last frame of a URDF file (usually its tip link).
    task : str or sequence of str
        See [`parse_task`][afstik.kinematics.urdf.parse_task].
    locked_joints : sequence of str, optional
        Joints to freeze at their reference value (the Panda's fingers are
        locked by default).
    q_ref : array_like, optional
        Reference posture of the (reduced) robot.
    orientation_error : {"exact", "approx"}
        Rate of the full-orientation error; see [`URDFRobot`][afstik.kinematics.urdf.URDFRobot].
    """
    pin = require_pinocchio()
    spec = BUNDLED.get(robot)
    if spec is not None:
        root = example_robot_data_root()
        source = root / spec.urdf
        model = _build_model(pin, source)
        locked = tuple(locked_joints) if locked_joints is not None else spec.locked
        frame = frame or spec.frame
        name = robot
    else:
        path = Path(robot)
        if path.suffix.lower() != ".urdf" and not path.is_file():
            raise InputError(
                "robot", robot, "panda, ur5, planar2, planar3, or the path of a .urdf file"
            )
        source = path
        model = _build_model(pin, path)
        locked = tuple(locked_joints or ())
        frame = frame or model.frames[len(model.frames) - 1].name
        name = model.name or path.stem
    full_q = None
    if spec is not None and spec.srdf and spec.posture:
        pin.loadReferenceConfigurations(model, str(root / spec.srdf), False)
        full_q = np.array(model.referenceConfigurations[spec.posture], dtype=float)
    if locked:
        ids = []
        for jn in locked:
            if not model.existJointName(jn):
                raise InputError(
                    "locked_joints", jn, "joints of the robot: " + ", ".join(list(model.names)[1:])
                )
            ids.append(model.getJointId(jn))
        q_lock = pin.neutral(model)
        reduced = pin.buildReducedModel(model, ids, q_lock)
        if full_q is not None:
            full_q = np.array(
                [full_q[model.joints[model.getJointId(n)].idx_q] for n in list(reduced.names)[1:]]
            )
        model = reduced
    if q_ref is None:
        q_ref = full_q if full_q is not None else (spec.q_ref if spec is not None else None)
    loaded = URDFRobot(
        model, frame, task=task, q_ref=q_ref, name=name, orientation_error=orientation_error
    )
    # Where the model came from, for plants that load the same URDF elsewhere (MuJoCo).
    loaded.urdf_path, loaded.locked_joints = Path(source).resolve(), locked
    return loaded


def with_tool_offset(robot: URDFRobot, offset, name: str | None = None) -> URDFRobot:
    """The same robot with its task frame moved by ``offset`` (m, in the frame's own axes).

    Models a tool or grasped object the controller does not know about: use
    the result as the ``plant`` of [`afstik.simulate`][afstik.sim.simulator.simulate] while the
    controller keeps ``robot`` as its model. The orientation coordinates keep
    ``robot``'s reference ``R_ref`` (a pure translation does not rotate the
    frame), so model and plant coordinates compare directly.
    """
    pin = require_pinocchio()
    offset = check_vector("tool offset", offset, 3)
    model = pin.Model(robot.model)
    parent = model.frames[robot.frame_id]
    placement = parent.placement * pin.SE3(np.eye(3), offset)
    frame = f"{robot.frame}_offset"
    model.addFrame(
        pin.Frame(frame, parent.parentJoint, robot.frame_id, placement, pin.FrameType.OP_FRAME)
    )
    plant = URDFRobot(
        model,
        frame,
        task=robot.axes,
        q_ref=robot.q_ref,
        name=name or robot.name,
        orientation_error=robot.orientation_error,
    )
    plant.R_ref = robot.R_ref.copy()
    return plant
