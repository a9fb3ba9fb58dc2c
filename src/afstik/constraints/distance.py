"""Distance rows: the robot's spheres keep clear of a scene's obstacles.

For each pair (robot sphere ``i``, obstacle ``o``) whose distance ``d`` (m,
[`afstik.scene.distance`][afstik.scene.distance]) is below the influence
distance ``d_i``, one row asks that the distance's rate at the next sample
obey the velocity damper of Faverjon and Tournassoud (as in mc_rtc/Tasks'
``CollisionConstr``):

    d_dot(t_k + dt) >= -xi (d - d_s) / (d_i - d_s)

With ``qdd`` (rad/s^2) held over ``dt`` (s), ``d_dot(t_k + dt) = d_dot + dt d_ddot``
and ``d_ddot = J_d qdd + Jdot_d qd``, so the row is

    J_d qdd >= -[xi (d - d_s) / (d_i - d_s) + d_dot] / dt - Jdot_d qd       (m/s^2)

    J_d       = n^T J_p(q)                              (1, n), m/rad
    d_dot     = J_d qd                                  m/s
    Jdot_d qd = n^T Jdot_p qd + pd^T K pd,  pd = J_p qd  m/s^2

with ``n`` the unit normal from the obstacle to the sphere, ``J_p`` and
``Jdot_p`` the linear rows of the Jacobian of the sphere's centre and its
time variation (Pinocchio, world axes) and ``K`` the curvature of the
distance field ([`afstik.scene.distance`][afstik.scene.distance]). The
obstacles are static. At ``d = d_s`` the damper allows no approach; the
distance settles towards ``d_s`` with time constant ``(d_i - d_s) / xi``.

Defaults (`INFLUENCE`, `SECURITY`, `DAMPING`): ``d_i = 0.10`` m,
``d_s = 0.02`` m, ``xi = 0.5`` m/s: a sphere entering the 10 cm band at up to
0.5 m/s (faster than the Panda's figure-eight moves any part of the arm) is
slowed without a jump in its approach speed, and settles 2 cm off the
obstacle within a few ``(d_i - d_s) / xi = 0.16`` s.

Rows that no joint can change (``|J_d| < 1e-9``: a sphere whose distance
only the base's own motion would change) are left out.

Self-collision (``self_collision=True``): the robot's own sphere pairs of
[`self_pairs`][afstik.scene.pairs.self_pairs] get the same rows, after the
obstacles', with ``d = |c_a - c_b| - r_a - r_b``, ``n`` from ``b`` towards ``a``,
``J_d = n^T (J_a - J_b)`` and ``Jdot_d qd = n^T (Jdot_a - Jdot_b) qd + v^T K v`` for
the relative velocity ``v = pd_a - pd_b`` and ``K = (I - n n^T) / |c_a - c_b|``.

What a run reports. ``min_distance`` is each obstacle's smallest distance over
the run, every sphere counted (a sphere no joint moves included: a scene that
cuts the base shows there). ``closest`` is, per obstacle, the closest pair that
had a row: its distance and the sphere's frame. A pair whose row could not keep
it at ``d_s``, closer than ``BREACH`` ``d_s`` (the solver fell back, say, or other
limits left no room), makes the run ``degraded``, and the reason names the
obstacle and the frame ([`breach`][afstik.constraints.distance.DistanceLimit.breach]).
A path that runs through an obstacle is held off by its rows: the run is off
its path rather than in a collision, and when it is judged so the reason adds
the obstacle that held it.

Example: a ball 12 cm below the Panda's hand at rest gives seven rows, one per
sphere of the hand and fingers within ``d_i``; at rest each allows an approach
of ``xi (d - d_s) / (d_i - d_s) / dt`` m/s^2 at most

>>> import numpy as np
>>> from afstik.kinematics.urdf import load_robot
>>> from afstik.scene import Scene, Sphere
>>> panda = load_robot("panda")
>>> lim = DistanceLimit(panda, Scene([Sphere("ball", [0.307, 0.0, 0.36], 0.05)]))
>>> rows = lim.rows(panda.q_ref, np.zeros(7), 1e-3)
>>> rows.G.shape, round(lim.min_distance["ball"], 4), round(float(rows.lower.min()), 1)
((7, 7), 0.061, -480.5)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from afstik.constraints.limit import Limit, Rows
from afstik.errors import InputError, check_finite
from afstik.scene.body import RobotSpheres, panda_spheres
from afstik.scene.distance import contacts, distances, radial, sphere_distance
from afstik.scene.pairs import self_pairs
from afstik.scene.scene import Scene

__all__ = [
    "DistanceLimit",
    "PairRow",
    "PairTerms",
    "INFLUENCE",
    "SECURITY",
    "DAMPING",
    "BREACH",
    "SELF",
    "scene_of",
]

#: Influence distance ``d_i`` (m): pairs farther apart give no row.
INFLUENCE = 0.10
#: Security distance ``d_s`` (m): the damper allows no approach there.
SECURITY = 0.02
#: Damping ``xi`` (m/s): the approach speed allowed at ``d = d_i``.
DAMPING = 0.5
#: The key of the self pairs in ``min_distance`` and ``closest``.
SELF = "self"
#: A pair with a row that comes closer than this share of ``d_s`` was not kept: the
#: damper settles at ``d_s`` and overshoots it by a few tenths of a millimetre on the
#: Panda's figure-eight, so half of it is well past what the rows allow.
BREACH = 0.5


#: The Levi-Civita symbol: ``(a x b)_i = EPS_ijk a_j b_k``.
_EPS = np.zeros((3, 3, 3))
_EPS[0, 1, 2] = _EPS[1, 2, 0] = _EPS[2, 0, 1] = 1.0
_EPS[0, 2, 1] = _EPS[2, 1, 0] = _EPS[1, 0, 2] = -1.0


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise ``a x b`` of (k, 3) arrays (``np.cross`` costs ten times more on small ones)."""
    return np.einsum("ijk,aj,ak->ai", _EPS, a, b)


class PairRow(NamedTuple):
    """One active pair at a state: ``d`` (m), ``J_d`` (n,), ``d_dot`` (m/s), ``Jdot_d qd``
    (m/s^2), the sphere and obstacle indices; ``other``: the second sphere of a self pair
    (whose obstacle index is the number of obstacles), else -1."""

    distance: float
    J_d: np.ndarray
    d_dot: float
    jdot_qd: float
    sphere: int
    obstacle: int
    other: int = -1


class PairTerms(NamedTuple):
    """The active pairs' terms, stacked: sphere and obstacle indices (a,), ``distance`` (a,) m,
    ``J_d`` (a, n) m/rad, ``d_dot`` (a,) m/s, ``jdot_qd`` (a,) m/s^2, ``other`` (a,): the
    second sphere of a self pair, else -1."""

    sphere: np.ndarray
    obstacle: np.ndarray
    distance: np.ndarray
    J_d: np.ndarray
    d_dot: np.ndarray
    jdot_qd: np.ndarray
    other: np.ndarray


class DistanceLimit(Limit):
    """Velocity-damper rows between a URDF robot's spheres and a scene (module docstring).

    Parameters
    ----------
    robot : URDFRobot
        The controller's robot model (its Pinocchio model and configuration map).
    scene : Scene
        The obstacles (m, world axes).
    spheres : RobotSpheres, optional
        The robot's collision spheres; default the Panda's
        ([`panda_spheres`][afstik.scene.body.panda_spheres]) for the Panda, else
        the URDF's collision primitives.
    influence, security : float
        ``d_i > d_s >= 0`` (m).
    damping : float
        ``xi > 0`` (m/s).
    self_collision : bool
        Also keep the robot's own spheres apart, the pairs of
        [`self_pairs`][afstik.scene.pairs.self_pairs] (recorded under ``"self"``).
    srdf : path, "default" or None
        The SRDF whose ``disable_collisions`` exempt link pairs (``"default"``: the
        bundled robot's).
    """

    kind = "distance"

    def __init__(
        self,
        robot,
        scene: Scene,
        spheres: RobotSpheres | None = None,
        *,
        influence: float = INFLUENCE,
        security: float = SECURITY,
        damping: float = DAMPING,
        self_collision: bool = False,
        srdf="default",
    ):
        import pinocchio as pin

        if not isinstance(scene, Scene):
            raise InputError("scene", repr(scene), "a Scene (afstik.scene)")
        if self_collision and SELF in scene.names:
            raise InputError("scene", SELF, "obstacle names other than 'self' with self_collision")
        self.scene, self.robot = scene, robot
        self.spheres = spheres if spheres is not None else _default_spheres(robot)
        self.self_pairs = self_pairs(robot, self.spheres, srdf) if self_collision else None
        #: the obstacles' names, then ``"self"`` with self-collision (the keys of the records)
        self.names = tuple(scene.names) + ((SELF,) if self_collision else ())
        self.influence, self.security, self.damping = _parameters(influence, security, damping)
        self.n_joints = robot.n_joints
        self._pin, self._LWA = pin, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        self._model = pin.Model(robot.model)
        self._fids = [self._add_frame(i) for i in range(len(self.spheres))]
        self._data = self._model.createData()
        frames = [self._model.frames[f] for f in self._fids]
        self._local = np.array([f.placement.translation for f in frames]).reshape(-1, 3)
        joints = np.array([f.parentJoint for f in frames], dtype=int)
        uniq, self._slot = np.unique(joints, return_inverse=True)
        self._joints = [int(j) for j in uniq]  # the moving joints; each sphere's slot in them
        self._local_h = np.hstack([self._local, np.ones((len(frames), 1))])
        self.reset()

    def _add_frame(self, i: int) -> int:
        """A frame at sphere ``i``'s centre on its link; its id."""
        pin, model = self._pin, self._model
        name = self.spheres.frames[i]
        if not model.existFrame(name):
            raise InputError("spheres", name, "frames of the robot's model")
        parent = model.frames[model.getFrameId(name)]
        at = parent.placement * pin.SE3(np.eye(3), self.spheres.centres[i])
        frame = pin.Frame(f"afstik_sphere_{i}", parent.parentJoint, at, pin.FrameType.OP_FRAME)
        return model.addFrame(frame, False)

    def centres(self) -> np.ndarray:
        """The spheres' centres (k, 3) in world axes (m) at the last kinematics pass."""
        oMi = self._data.oMi
        T = np.array([oMi[j].homogeneous for j in self._joints])  # (joints, 4, 4)
        return np.einsum("kij,kj->ki", T[self._slot, :3], self._local_h)

    def _kinematics(self, q, qd) -> None:
        self._pin.computeJointJacobiansTimeVariation(
            self._model, self._data, self.robot.configuration(q), np.asarray(qd, dtype=float)
        )

    def pairs(self, q: np.ndarray, qd: np.ndarray) -> list[PairRow]:
        """The pairs closer than ``d_i`` at ``(q, qd)`` (rad, rad/s), with their terms."""
        t = self.terms(q, qd)
        return [
            PairRow(float(t.distance[a]), t.J_d[a], float(t.d_dot[a]), float(t.jdot_qd[a]),
                    int(t.sphere[a]), int(t.obstacle[a]), int(t.other[a]))
            for a in range(len(t.distance))
        ]  # fmt: skip

    def terms(self, q: np.ndarray, qd: np.ndarray) -> PairTerms:
        """[`pairs`][afstik.constraints.distance.DistanceLimit.pairs] as stacked arrays."""
        qd = np.asarray(qd, dtype=float)
        self._kinematics(q, qd)
        P, radii = self.centres(), self.spheres.radii
        parts = []
        for o, ob in enumerate(self.scene.obstacles):
            c = contacts(P, radii, ob)
            self.min_distance[ob.name] = min(self.min_distance[ob.name], float(c.distance.min()))
            near = np.flatnonzero(c.distance < self.influence)
            parts.append((near, np.full(len(near), -1), np.full(len(near), o), c.distance[near],
                          c.normal[near], c.curvature[near]))  # fmt: skip
        if self.self_pairs is not None:
            parts.append(self._self_contacts(P, radii))
        sphere, other, obstacle, d, n, K = (np.concatenate([p[i] for p in parts]) for i in range(6))
        Jp, drift, pd = self._points(sphere, P[sphere], qd)
        mine = other >= 0  # self pairs: the rates of the other sphere taken off
        if mine.any():
            Jo, drift_o, pd_o = self._points(other[mine], P[other[mine]], qd)
            Jp[mine] -= Jo
            drift[mine] -= drift_o
            pd[mine] -= pd_o
        J_d = np.einsum("ai,aij->aj", n, Jp)
        curv = np.einsum("ai,aij,aj->a", pd, K, pd)
        jdot = np.einsum("ai,ai->a", n, drift) + curv
        return PairTerms(sphere, obstacle, d, J_d, J_d @ qd, jdot, other)

    def _self_contacts(self, P, radii):
        """The self pairs closer than ``d_i``: ``(a, b, obstacle index, d, n, K)``, ``n`` from
        ``b`` towards ``a``."""
        assert self.self_pairs is not None
        a, b = self.self_pairs.a, self.self_pairs.b
        diff = P[a] - P[b]
        rho = np.linalg.norm(diff, axis=1)
        d = rho - radii[a] - radii[b]
        if len(d):
            self.min_distance[SELF] = min(self.min_distance[SELF], float(d.min()))
        near = np.flatnonzero(d < self.influence)
        _, n, K = radial(diff[near])  # a point core: the field of a sphere obstacle
        o = np.full(len(near), len(self.scene.obstacles))
        return a[near], b[near], o, d[near], n, K

    def _points(self, sphere, p, qd):
        """``J_p`` (a, 3, n), ``Jdot_p qd`` (a, 3) and ``pd`` (a, 3) of the spheres' centres ``p``
        from their joints' Jacobians.

        A point ``p = o + r`` fixed to joint ``j`` (origin ``o``) moves with
        ``J_p = Jv - [r]x Jw`` and drifts by ``dJv qd + (dJw qd) x r + w x (w x r)``,
        ``w = Jw qd`` (Pinocchio's joint Jacobians in world axes at the joint origin).
        """
        pin, model, data = self._pin, self._model, self._data
        slots, which = np.unique(self._slot[sphere], return_inverse=True)  # one call per joint
        joints = [self._joints[k] for k in slots]
        J = np.array([pin.getJointJacobian(model, data, j, self._LWA) for j in joints])
        dJ = np.array(
            [pin.getJointJacobianTimeVariation(model, data, j, self._LWA) for j in joints]
        )
        J = J.reshape(-1, 6, self.n_joints)[which]
        dJ = dJ.reshape(-1, 6, self.n_joints)[which]
        origins = np.array([data.oMi[j].translation for j in joints]).reshape(-1, 3)
        r = p - origins[which]
        w = J[:, 3:] @ qd
        pd = J[:, :3] @ qd + _cross(w, r)
        Jp = J[:, :3] - np.einsum("ijk,aj,akc->aic", _EPS, r, J[:, 3:])
        drift = dJ[:, :3] @ qd + _cross(dJ[:, 3:] @ qd, r) + _cross(w, _cross(w, r))
        return Jp, drift, pd

    def _pair(self, i: int, o: int, p: np.ndarray, qd: np.ndarray) -> PairRow:
        """The terms of sphere ``i`` (centre ``p``, m) against obstacle ``o``."""
        pin, model, data, fid = self._pin, self._model, self._data, self._fids[i]
        c = sphere_distance(p, float(self.spheres.radii[i]), self.scene.obstacles[o])
        J = np.asarray(pin.getFrameJacobian(model, data, fid, self._LWA))[:3]
        Jd = np.asarray(pin.getFrameJacobianTimeVariation(model, data, fid, self._LWA))[:3]
        pd = J @ qd
        J_d = c.normal @ J
        jdot_qd = float(c.normal @ (Jd @ qd) + pd @ c.curvature @ pd)
        return PairRow(c.distance, J_d, float(J_d @ qd), jdot_qd, i, o)

    def reset(self) -> None:
        """Forget the smallest distances recorded."""
        self.min_distance = {name: np.inf for name in self.names}
        #: per obstacle (and ``"self"``), the closest pair that had a row:
        #: ``(distance in m, sphere, other sphere of a self pair or -1)``
        self.closest: dict[str, tuple[float, int, int]] = {n: (np.inf, -1, -1) for n in self.names}

    def keep_closest(self, obstacle: int, distance: float, sphere: int, other: int = -1) -> None:
        """Record a pair that had a row (its distance in m), if it is the obstacle's closest."""
        name = self.names[obstacle]
        if distance < self.closest[name][0]:
            self.closest[name] = (float(distance), int(sphere), int(other))

    def overlaps(self, q: np.ndarray) -> str:
        """The first pair that overlaps at ``q`` (rad) and that a joint can move apart
        (``d < 0``, ``|J_d| >= 1e-9``), in words, or ``""``: a start posture the rows cannot
        keep clear. The records are left as they were."""
        kept = self.min_distance.copy(), self.closest.copy()
        t = self.terms(q, np.zeros(self.n_joints))
        self.min_distance, self.closest = kept
        movable = np.linalg.norm(t.J_d, axis=1) >= 1e-9
        for a in np.flatnonzero(movable & (t.distance < 0.0)):
            frames, o, s = self.spheres.frames, int(t.other[a]), int(t.sphere[a])
            depth = f"{-t.distance[a] * 1e3:.1f} mm"
            if o >= 0:
                return f"the spheres on {frames[s]} and {frames[o]} overlap by {depth}"
            name = self.names[int(t.obstacle[a])]
            return f"the sphere on {frames[s]} is {depth} inside obstacle {name!r}"
        return ""

    def distances_along(self, Q: np.ndarray) -> np.ndarray:
        """The smallest distance (m) per name of ``names`` (the obstacles, then ``"self"``) at
        each row of ``Q`` (samples, n; rad), every sphere counted; the records are untouched."""
        pin, model, data = self._pin, self._model, self._data
        radii = self.spheres.radii
        out = np.empty((len(Q), len(self.names)))
        for k, q in enumerate(np.asarray(Q, dtype=float)):
            pin.forwardKinematics(model, data, self.robot.configuration(q))
            P = self.centres()
            for o, ob in enumerate(self.scene.obstacles):
                out[k, o] = distances(P, radii, ob).min()
            if self.self_pairs is not None:
                a, b = self.self_pairs.a, self.self_pairs.b
                gap = np.linalg.norm(P[a] - P[b], axis=1) - radii[a] - radii[b]
                out[k, -1] = gap.min() if len(gap) else np.inf
        return out

    def _words(self, name: str) -> str:
        """The closest recorded pair of ``name`` (an obstacle or ``"self"``) in words."""
        d, s, o = self.closest[name]
        frames = self.spheres.frames
        if o >= 0:
            return f"the spheres on {frames[s]} and {frames[o]} came to {d * 1e3:.1f} mm"
        return f"the sphere on {frames[s]} came to {d * 1e3:.1f} mm"

    def breach(self) -> str:
        """The obstacles a pair with a row came closer to than ``BREACH d_s``, and the frames."""
        out = []
        for name, (d, _, _) in self.closest.items():
            if d < BREACH * self.security:
                what = "self-collision" if name == SELF else f"obstacle {name!r}"
                out.append(f"{what} not kept at {self.security * 1e3:g} mm: {self._words(name)}")
        return "; ".join(out)

    def closest_pair(self) -> str:
        """The obstacle with the closest pair that had a row, as words (``""`` if none had)."""
        name, (_, s, _) = min(self.closest.items(), key=lambda kv: kv[1][0])
        if s < 0:
            return ""
        what = "self-collision" if name == SELF else f"obstacle {name!r}"
        return f"{what}: {self._words(name)}"

    def rows(self, q, qd, dt):
        t = self.terms(q, qd)
        keep = np.linalg.norm(t.J_d, axis=1) >= 1e-9
        for a in np.flatnonzero(keep):
            self.keep_closest(int(t.obstacle[a]), float(t.distance[a]), int(t.sphere[a]),
                              int(t.other[a]))  # fmt: skip
        band = self.influence - self.security
        damper = self.damping * (t.distance[keep] - self.security) / band
        lower = -(damper + t.d_dot[keep]) / dt - t.jdot_qd[keep]
        return Rows(t.J_d[keep], lower, np.full(len(lower), np.inf))

    def describe(self):
        return {
            "kind": self.kind,
            "influence": self.influence,
            "security": self.security,
            "damping": self.damping,
            "obstacles": list(self.scene.names),
            "spheres": len(self.spheres),
            "self_pairs": 0 if self.self_pairs is None else len(self.self_pairs),
            "min_distance": {k: float(v) for k, v in self.min_distance.items()},
            "closest": {k: self._closest_entry(k) for k in self.names},
        }

    def _closest_entry(self, name: str) -> dict | None:
        d, s, o = self.closest[name]
        if s < 0:
            return None
        frames = self.spheres.frames
        entry = {"distance": d, "frame": frames[s]}
        return entry if o < 0 else entry | {"other_frame": frames[o]}

    def __repr__(self):
        return f"DistanceLimit({self.scene!r}, {self.spheres!r})"


def scene_of(controller) -> Scene | None:
    """The scene of the controller's distance limit (its constrained step's), or None."""
    for lim in getattr(getattr(controller, "inverse", None), "limits", ()):
        if isinstance(lim, DistanceLimit) and lim.scene.obstacles:
            return lim.scene
    return None


def _parameters(influence: float, security: float, damping: float):
    """``(d_i, d_s, xi)`` checked: ``d_i > d_s >= 0`` (m), ``xi > 0`` (m/s)."""
    d_i, d_s = check_finite("influence", influence), check_finite("security", security)
    if d_s < 0:
        raise InputError("security", security, "a distance >= 0 (m)")
    if d_i <= d_s:
        raise InputError("influence", influence, f"a distance > security = {d_s} m")
    xi = check_finite("damping", damping)
    if xi <= 0:
        raise InputError("damping", damping, "a speed > 0 (m/s)")
    return d_i, d_s, xi


def _default_spheres(robot) -> RobotSpheres:
    """The Panda's spheres for the Panda, else the URDF's collision primitives."""
    if robot.name == "panda":
        return panda_spheres(robot)
    if robot.urdf_path is None:
        raise InputError("spheres", None, "RobotSpheres for a robot built without a URDF")
    spheres = RobotSpheres.from_urdf(robot.model, robot.urdf_path)
    if not len(spheres):
        raise InputError(
            "spheres", str(robot.urdf_path), "a URDF with collision spheres or cylinders"
        )
    return spheres
