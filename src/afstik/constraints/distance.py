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
only the base's own motion would change) are left out. Only robot against
obstacle pairs are rows; the robot's own links are not checked against
each other.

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
from afstik.scene.distance import distances, sphere_distance
from afstik.scene.scene import Scene

__all__ = ["DistanceLimit", "PairRow", "INFLUENCE", "SECURITY", "DAMPING"]

#: Influence distance ``d_i`` (m): pairs farther apart give no row.
INFLUENCE = 0.10
#: Security distance ``d_s`` (m): the damper allows no approach there.
SECURITY = 0.02
#: Damping ``xi`` (m/s): the approach speed allowed at ``d = d_i``.
DAMPING = 0.5


class PairRow(NamedTuple):
    """One active pair at a state: ``d`` (m), ``J_d`` (n,), ``d_dot`` (m/s), ``Jdot_d qd``
    (m/s^2), the sphere and obstacle indices."""

    distance: float
    J_d: np.ndarray
    d_dot: float
    jdot_qd: float
    sphere: int
    obstacle: int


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
    """

    kind = "distance"

    def __init__(self, robot, scene: Scene, spheres: RobotSpheres | None = None, **params):
        import pinocchio as pin

        if not isinstance(scene, Scene):
            raise InputError("scene", repr(scene), "a Scene (afstik.scene)")
        self.scene, self.robot = scene, robot
        self.spheres = spheres if spheres is not None else _default_spheres(robot)
        self.influence, self.security, self.damping = _parameters(**params)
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
        self.min_distance = {name: np.inf for name in scene.names}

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
        qd = np.asarray(qd, dtype=float)
        self._kinematics(q, qd)
        P, radii = self.centres(), self.spheres.radii
        out = []
        for o, ob in enumerate(self.scene.obstacles):
            d = distances(P, radii, ob)
            self.min_distance[ob.name] = min(self.min_distance[ob.name], float(d.min()))
            for i in np.flatnonzero(d < self.influence):
                out.append(self._pair(int(i), o, P[i], qd))
        return out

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
        self.min_distance = {name: np.inf for name in self.scene.names}

    def rows(self, q, qd, dt):
        pairs = [r for r in self.pairs(q, qd) if np.linalg.norm(r.J_d) >= 1e-9]
        G = np.array([r.J_d for r in pairs]).reshape(len(pairs), self.n_joints)
        band = self.influence - self.security
        lower = np.array(
            [
                -(self.damping * (r.distance - self.security) / band + r.d_dot) / dt - r.jdot_qd
                for r in pairs
            ]
        )
        return Rows(G, lower, np.full(len(pairs), np.inf))

    def describe(self):
        return {
            "kind": self.kind,
            "influence": self.influence,
            "security": self.security,
            "damping": self.damping,
            "obstacles": list(self.scene.names),
            "spheres": len(self.spheres),
            "min_distance": {k: float(v) for k, v in self.min_distance.items()},
        }

    def __repr__(self):
        return f"DistanceLimit({self.scene!r}, {self.spheres!r})"


def _parameters(influence=INFLUENCE, security=SECURITY, damping=DAMPING):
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
