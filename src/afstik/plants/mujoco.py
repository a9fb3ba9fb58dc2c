"""The MuJoCo plant: rigid-body dynamics driven by computed torque, with torque limits.

Each control period ``dt`` (s), from the state ``(q_k, qd_k)`` and the
commanded acceleration ``qdd_k``:

1. torque layer on the controller's nominal model
   ([`afstik.plants.inverse_dynamics`][afstik.plants.inverse_dynamics]):
   ``tau_cmd = M(q) qdd_k + C(q, qd) qd + g(q)`` (N m);
2. torque noise, seeded: ``tau_cmd += w_k``, ``w_k ~ N(0, sigma^2)`` per joint;
3. torque limits: ``tau = clip(tau_cmd, -tau_max, tau_max)``, the URDF's
   effort limits by default; every clip is recorded;
4. MuJoCo integrates the true robot (payload, joint damping and friction
   scaled by ``friction_scale``) with ``tau`` applied as a generalized force
   held over ``substeps`` MuJoCo steps of ``dt / substeps`` each
   (``mj_step``, MuJoCo's default semi-implicit Euler integrator).

The plant is told the state it starts each period from (``qpos = q``,
``qvel = qd``), so the loop's joint-limit clamps and delays act on it too.

With the exact model (no payload, ``friction_scale = 0``, no noise, no
limits) MuJoCo realises ``qdd_k`` exactly (to round-off) over each step, and
the runs differ from the kinematic plant only by the integrator: MuJoCo's
semi-implicit Euler moves ``q`` by ``dt qd_{k+1} = dt qd_k + dt^2 qdd_k``,
the exact zero-order hold by ``dt qd_k + dt^2 / 2 qdd_k``. Summed over a run
the two position updates differ by ``dt / 2 (qd_N - qd_0)``, so the joint
trajectories agree to about ``dt / 2 max |qd - qd_0|`` (the hand check in
``tests/plants/test_plant_mujoco.py``).

Models: a URDF robot is loaded from its own URDF, a planar arm is built as
MJCF from its link lengths with the masses and inertias stated in
[`afstik.plants.mjcf`][afstik.plants.mjcf].

Other loops (a peer IK library, a user's own controller) drive the plant by
acceleration through [`MujocoPlant.step`][afstik.plants.mujoco.MujocoPlant.step] (the same torque
layer and limits), or by torque through
[`MujocoPlant.step_torque`][afstik.plants.mujoco.MujocoPlant.step_torque].

Example
-------
>>> import numpy as np
>>> from afstik.kinematics import planar2
>>> from afstik.plants.mujoco import MujocoPlant
>>> plant = MujocoPlant(planar2(), payload=0.5, torque_limits=[20.0, 10.0])
>>> q, qd = np.array([0.3, 1.2]), np.zeros(2)
>>> q, qd = plant.step(q, qd, np.array([10.0, 0.0]), 1e-3)
>>> plant.clip_count(), qd.round(4)        # joint 1 needed more than 20 N m
(1, array([ 0.0075, -0.0046]))
"""

from __future__ import annotations

import numpy as np

from afstik.errors import InputError, check_choice, check_finite, check_positive, check_vector
from afstik.kinematics.base import Kinematics
from afstik.kinematics.planar import PlanarArm
from afstik.plants.base import Plant
from afstik.plants.inverse_dynamics import InverseDynamics, nominal_inverse_dynamics
from afstik.plants.mjcf import compile_model, planar_mjcf, require_mujoco, urdf_for_mujoco

__all__ = ["MujocoPlant", "TORQUE_LIMITS"]

#: Values of ``torque_limits`` besides a list of per-joint limits (N m).
TORQUE_LIMITS = ("urdf", "off")


class MujocoPlant(Plant):
    """A robot simulated by MuJoCo under computed torque from the nominal model.

    Parameters
    ----------
    robot : Kinematics
        The controller's nominal model: a [`PlanarArm`][afstik.kinematics.planar.PlanarArm]
        or a [`URDFRobot`][afstik.kinematics.urdf.URDFRobot] from ``load_robot``.
    substeps : int
        MuJoCo steps per control period (timestep ``dt / substeps``).
    payload : float
        Mass (kg) the real robot carries at its task frame; unknown to the
        torque layer.
    payload_com : array_like (3,), optional
        Where, in the task frame's axes (m); default its origin.
    friction_scale : float
        Factor (>= 0) on the model's joint damping and friction loss
        (from the URDF; 0 for planar arms unless ``damping`` / ``friction``).
    torque_noise : float
        Standard deviation (N m, >= 0) of the Gaussian noise added to every
        joint torque each period.
    seed : int
        Seed of the torque noise.
    torque_limits : "urdf", "off" or array_like (n,)
        Effort limits (N m): the URDF's (default for URDF robots), none
        (default for planar arms), or given per joint.
    damping, friction : float
        Planar arms only: joint damping (N m s/rad) and friction loss (N m).
    inverse_dynamics : InverseDynamics, optional
        The torque layer; default
        [`nominal_inverse_dynamics`][afstik.plants.inverse_dynamics.nominal_inverse_dynamics] of
        ``robot``.
    kinematics : Kinematics, optional
        The robot ``x_e`` is measured on (default ``robot``).

    Attributes
    ----------
    model, data : the MuJoCo model and data of the true robot
    xml : the MJCF or URDF text it was compiled from
    effort_limit : (n,) torque limits applied (N m; inf where none)
    joint_index : (n,) MuJoCo ``qpos``/``qvel`` index of each of the robot's joints
    """

    name = "mujoco"

    def __init__(
        self,
        robot: Kinematics,
        *,
        substeps: int = 1,
        payload: float = 0.0,
        payload_com=None,
        friction_scale: float = 1.0,
        torque_noise: float = 0.0,
        seed: int = 0,
        torque_limits="urdf_or_off",
        damping: float = 0.0,
        friction: float = 0.0,
        inverse_dynamics: InverseDynamics | None = None,
        kinematics: Kinematics | None = None,
    ):
        mujoco = require_mujoco()
        self._mj = mujoco
        self._check_settings(substeps, friction_scale, torque_noise)
        self.seed = int(seed)
        self.payload = check_finite("payload", payload)
        self.payload_com = check_vector(
            "payload_com", payload_com if payload_com is not None else (0, 0, 0), 3
        )
        self.robot = robot
        self.kinematics = kinematics
        n = robot.n_joints
        planar = isinstance(robot, PlanarArm)
        self.xml, what = self._model_text(robot, planar, payload, payload_com, damping, friction)
        self.model = compile_model(self.xml, what)
        m = self.model
        if m.nv != n or m.nq != n:
            raise InputError(
                "robot",
                robot.name,
                f"a robot MuJoCo sees with {n} hinge or slide joints (it sees {m.nv})",
            )
        self.joint_index = self._joint_order(robot, planar)
        m.dof_damping[:] *= self.friction_scale
        m.dof_frictionloss[:] *= self.friction_scale
        self.data = mujoco.MjData(m)
        self.effort_limit, self.torque_limits = self._limits(robot, torque_limits, planar, n)
        self.inverse_dynamics = inverse_dynamics or nominal_inverse_dynamics(robot)
        self.dt: float | None = None
        self.reset(0, n)

    # -- set-up -----------------------------------------------------------
    def _check_settings(self, substeps, friction_scale: float, torque_noise: float) -> None:
        """Check and keep the MuJoCo step count, friction scale and torque noise (N m)."""
        if isinstance(substeps, bool) or not isinstance(substeps, int | np.integer) or substeps < 1:
            raise InputError("substeps", substeps, "an integer >= 1")
        self.substeps = int(substeps)
        self.friction_scale = check_finite("friction_scale", friction_scale)
        if self.friction_scale < 0:
            raise InputError("friction_scale", friction_scale, "a factor >= 0")
        self.torque_noise = check_finite("torque_noise", torque_noise)
        if self.torque_noise < 0:
            raise InputError("torque_noise", torque_noise, "a standard deviation >= 0 N m")

    @staticmethod
    def _model_text(robot, planar: bool, payload, payload_com, damping, friction):
        """``(xml, what)``: the true robot's MJCF (planar) or URDF text, and its name for errors.

        Planar arms are built with the given joint ``damping`` (N m s/rad) and
        ``friction`` (N m); URDF robots take both from their URDF.
        """
        if planar:
            for field, v in (("damping", damping), ("friction", friction)):
                if check_finite(field, v) < 0:
                    raise InputError(field, v, "a value >= 0")
            xml = planar_mjcf(
                robot, payload=payload, payload_com=payload_com, damping=damping, friction=friction
            )
            return xml, f"the {robot.name} model"
        if damping or friction:
            raise InputError(
                "damping", damping, "0 for URDF robots (their URDF gives damping and friction)"
            )
        xml = urdf_for_mujoco(robot, payload=payload, payload_com=payload_com)
        return xml, f"URDF {getattr(robot, 'urdf_path', None) or robot.name}"

    def _joint_order(self, robot, planar: bool) -> np.ndarray:
        """MuJoCo qpos index of each of the robot's joints (by name for URDF robots)."""
        m, mj = self.model, self._mj
        if planar:
            return np.arange(robot.n_joints)
        idx = []
        for name in robot.joint_names:
            jid = mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, name)
            if jid < 0:  # pragma: no cover - same URDF on both sides
                raise InputError("robot", robot.name, f"a URDF whose joint {name} MuJoCo keeps")
            idx.append(int(m.jnt_qposadr[jid]))
        order = np.array(idx)
        if not np.array_equal(np.sort(order), np.arange(m.nq)):  # pragma: no cover
            raise InputError("robot", robot.name, "joints MuJoCo maps one to one")
        return order

    @staticmethod
    def _limits(robot, torque_limits, planar: bool, n: int):
        if isinstance(torque_limits, str):
            if torque_limits == "urdf_or_off":
                torque_limits = "off" if planar else "urdf"
            check_choice("torque_limits", torque_limits, TORQUE_LIMITS + ("a list of N m",))
            if torque_limits == "off":
                return np.full(n, np.inf), "off"
            if planar:
                raise InputError(
                    "torque_limits", "urdf", "off or a list of limits (N m) for a planar arm"
                )
            lim = np.array(robot.model.effortLimit, dtype=float)
            lim = np.where(lim > 0, lim, np.inf)  # URDFs give 0 for "no limit"
            return lim, "urdf"
        lim = check_vector("torque_limits", torque_limits, n)
        if np.any(lim <= 0):
            raise InputError("torque_limits", list(lim), f"{n} limits > 0 N m")
        return lim.copy(), [float(v) for v in lim]

    # -- the plant interface ------------------------------------------------
    def reset(self, n_samples: int = 0, n_joints: int | None = None) -> None:
        """Forget recorded torques and clips; restart the torque noise from ``seed``."""
        self._rng = np.random.default_rng(self.seed)
        self._tau: list[np.ndarray] = []
        self._clips: list[tuple[int, int, float, float]] = []
        self.qacc = np.zeros(self.robot.n_joints)
        self._mj.mj_resetData(self.model, self.data)

    def step(self, q, qd, qdd, dt):
        """Advance one control period of ``dt`` s under the commanded acceleration ``qdd``.

        ``tau = clip(ID(q, qd, qdd) + noise)``; see the module docstring.
        """
        return self.step_torque(q, qd, self.inverse_dynamics(q, qd, qdd), dt)

    def step_torque(self, q, qd, tau, dt):
        """Advance one control period under the joint torques ``tau`` (N m), noise and limits added.

        Returns the new ``(q, qd)``; non-finite values if MuJoCo's
        acceleration went bad (the loop then reports a divergence).
        """
        mj, m, d = self._mj, self.model, self.data
        self.set_period(dt)
        tau_cmd = np.asarray(tau, dtype=float)
        if self.torque_noise > 0:
            tau_cmd = tau_cmd + self._rng.normal(0.0, self.torque_noise, tau_cmd.shape)
        lim = self.effort_limit
        tau = np.clip(tau_cmd, -lim, lim)
        k = len(self._tau)
        if np.any(tau != tau_cmd) and np.all(np.isfinite(tau_cmd)):
            for j in np.flatnonzero(tau != tau_cmd):
                self._clips.append((k, int(j), float(tau_cmd[j]), float(lim[j])))
        self._tau.append(tau)
        o = self.joint_index
        d.qpos[o] = q
        d.qvel[o] = qd
        d.qfrc_applied[o] = tau
        bad = d.warning[mj.mjtWarning.mjWARN_BADQACC].number
        for i in range(self.substeps):
            mj.mj_step(m, d)
            if i == 0:
                self.qacc = d.qacc[o].copy()  # the acceleration over the first sub-step
        if d.warning[mj.mjtWarning.mjWARN_BADQACC].number != bad or not np.all(np.isfinite(tau)):
            nan = np.full(len(o), np.nan)
            return nan, nan.copy()
        return d.qpos[o].copy(), d.qvel[o].copy()

    def set_period(self, dt: float) -> None:
        """Take ``dt`` (s, > 0) as the control period: MuJoCo's timestep is ``dt / substeps``."""
        if dt != self.dt:
            dt = check_positive("dt", dt)
            self.model.opt.timestep = dt / self.substeps
            self.dt = dt

    def noise_draws(self, n_steps: int) -> np.ndarray:
        """The torque noise (N m) of the next ``n_steps`` periods, shape (n_steps, n).

        The very draws `step_torque` would make one period at a time (the
        generator's stream is the same in one block); zeros without noise.
        """
        n = self.robot.n_joints
        if self.torque_noise > 0:
            return self._rng.normal(0.0, self.torque_noise, (n_steps, n))
        return np.zeros((0, n))

    def load_records(self, tau: np.ndarray, clips: np.ndarray, qacc: np.ndarray) -> None:
        """Take a compiled loop's records as this plant's own.

        ``tau`` (steps, n): applied torques (N m); ``clips`` (K, 4): rows
        ``(k, joint, commanded tau, limit)``; ``qacc`` (n,): MuJoCo's
        acceleration over the last period's first sub-step (rad/s^2).
        """
        self._tau = list(np.array(tau, dtype=float))
        self._clips = [(int(k), int(j), float(c), float(lim)) for k, j, c, lim in clips]
        self.qacc = np.array(qacc, dtype=float)

    # -- records ------------------------------------------------------------
    def clip_count(self) -> int:
        """Number of (step, joint) torque clips so far."""
        return len(self._clips)

    def clips(self) -> np.ndarray:
        """Every clip as rows ``(step k, joint index, commanded tau, limit)``, shape (K, 4)."""
        return np.array(self._clips, dtype=float).reshape(-1, 4)

    def torques(self) -> np.ndarray:
        """Applied torques so far (N m), one row per step, shape (steps, n)."""
        return np.array(self._tau, dtype=float).reshape(-1, self.robot.n_joints)

    def finish(self, last: int) -> dict:
        n = self.robot.n_joints
        tau = np.full((last, n), np.nan)
        got = self.torques()[:last]
        tau[: len(got)] = got
        clips = self.clips()
        clips = clips[clips[:, 0] < last]
        per_joint = (
            np.bincount(clips[:, 1].astype(int), minlength=n) if len(clips) else np.zeros(n, int)
        )
        finite = np.isfinite(tau)
        peak = np.where(finite, np.abs(tau), 0.0).max(axis=0) if last else np.zeros(n)
        asked = peak.copy()  # before clipping: the clipped commands raise it
        if len(clips):
            np.maximum.at(asked, clips[:, 1].astype(int), np.abs(clips[:, 2]))
        report = {
            "torque_limits": [None if not np.isfinite(v) else float(v) for v in self.effort_limit],
            "torque_clips": int(len(clips)),
            "torque_clips_per_joint": [int(v) for v in per_joint],
            "max_abs_tau": [float(v) for v in peak],
            "max_abs_tau_commanded": [float(v) for v in asked],
        }
        return {"tau": tau, "torque": report, "tau_clips": clips}

    def settings(self) -> dict:
        return {
            "plant": "mujoco",
            "mujoco": {
                "version": self._mj.__version__,
                "timestep": None if self.dt is None else self.dt / self.substeps,
                "substeps": self.substeps,
                "integrator": "euler (semi-implicit)",
                "payload_kg": self.payload,
                "payload_com_m": self.payload_com.tolist(),
                "friction_scale": self.friction_scale,
                "torque_noise_Nm": self.torque_noise,
                "seed": self.seed,
                "torque_limits": self.torque_limits,
                "inverse_dynamics": self.inverse_dynamics.name,
            },
        }

    def __repr__(self) -> str:
        return (
            f"MujocoPlant({self.robot.name}, payload={self.payload:g} kg, "
            f"friction_scale={self.friction_scale:g}, torque_limits={self.torque_limits!r})"
        )
