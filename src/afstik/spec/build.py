"""From a [`RunSpec`][afstik.spec.run.RunSpec] to the objects one run needs.

[`build_run`][afstik.spec.build.build_run] checks every value of a spec against the robot (joint
counts, limits, which options go with which robot and plant) and makes the
nominal model, the controller, the path, the true robot and its plant, the
initial state, the actuator limits and the noise: a [`BuiltRun`][afstik.spec.build.BuiltRun].
``afstik run``, [`afstik.run_batch`][afstik.studies.batch.run_batch] and the tuner build their runs
here.

Errors are one-line [`InputError`][afstik.errors.InputError]\\ s naming the field;
``names`` maps experiment-file keys (``"link-errors"``) to what the user
wrote (``"--link-errors"``, ``"exp.toml: link-errors"``), so that the error
names the flag or the file key.

Example
-------
>>> from afstik.spec.build import build_run
>>> from afstik.spec.run import RunSpec
>>> run = build_run(RunSpec(robot="planar2", method="cik", duration=1.0))
>>> run.trajectory_name, run.n_samples, run.q0.round(3).tolist()
('figure-eight', 1001, [0.0, 2.827])
>>> res = run.simulate()
>>> res.status
'ok'
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from afstik.controllers import FUZZY_METHODS, METHODS, Controller, make_controller
from afstik.controllers.inverse import INVERSES, make_inverse
from afstik.errors import InputError, check_choice, check_positive
from afstik.fast import BACKENDS
from afstik.fuzzy.spec import SupervisorSpec
from afstik.kinematics import ROBOTS, PlanarArm
from afstik.paths.planar import TRAJECTORIES, Trajectory, WithOrientation
from afstik.sim.actuators import ActuatorLimits, check_delay_steps
from afstik.sim.simulator import sample_times
from afstik.sim.uncertainty import URDF_ERRORS, Uncertainty
from afstik.spec.config import PLANTS, check_lengths
from afstik.spec.defaults import DEFAULTS, FUZZY_DEFAULTS, KD_MODES, OUTPUT_MODES, TNORMS
from afstik.spec.run import UNCERTAINTY_KEYS, RunSpec
from afstik.studies.experiments import EXPERIMENTS

__all__ = ["BuiltRun", "build_run", "with_controller", "controller_kwargs", "URDF_FIELDS",
           "MUJOCO_FIELDS", "CONTROLLER_FIELDS"]  # fmt: skip

#: Fields that only URDF robots take.
URDF_FIELDS = (
    "frame",
    "task",
    "waypoints",
    "plane_origin",
    "plane_rpy",
    "size",
    "period",
    "limits",
    "nullspace",
    "nullspace_gains",
    "limit_margin",
    "tool_offset",
    "orientation",
    "orientation_error",
    "scene",
    "self_collision",
)
#: Fields that only ``plant = "mujoco"`` takes.
MUJOCO_FIELDS = (
    "payload",
    "payload_com",
    "friction_scale",
    "torque_noise",
    "torque_limits",
    "substeps",
)
_KEY_OF_FIELD = {v: k for k, v in UNCERTAINTY_KEYS.items()}


@dataclass
class BuiltRun:
    """A checked spec and the objects the simulator needs for it.

    ``kinematics`` is the nominal model (the controller's ``model`` adds the
    Jacobian error and, on a URDF robot, the joint offsets); ``plant`` the true
    robot's kinematics (the nominal arm itself when exact; None for a URDF
    robot without a tool offset or joint offsets); ``dynamics`` the MuJoCo plant or None;
    ``limits`` the URDF joint limits (None for the planar arms); ``meta``
    what ``metrics.json`` records about the run besides the spec's values.
    """

    spec: RunSpec
    kinematics: Any
    controller: Controller
    trajectory: Trajectory
    trajectory_name: str
    plant: Any
    q0: np.ndarray
    qd0: np.ndarray
    duration: float
    n_samples: int
    noise: np.ndarray | None = None
    actuators: ActuatorLimits | None = None
    delay_steps: int = 0
    dynamics: Any = None
    limits: Any = None
    uncertainty: Uncertainty | None = None
    meta: dict = field(default_factory=dict)

    @property
    def scenario(self) -> RunSpec:
        """The spec (the name batch runs use)."""
        return self.spec

    @property
    def plant_limited(self) -> bool:
        """True when the plant has actuator limits or a measurement delay."""
        return self.actuators is not None or self.delay_steps > 0

    def simulate_kwargs(self) -> dict:
        """Keyword arguments of [`afstik.simulate`][afstik.sim.simulator.simulate] after
        ``(controller, trajectory, q0)``."""
        kw = {
            "dt": self.spec.dt,
            "duration": self.duration,
            "error_bound": self.spec.error_bound,
            "plant": self.dynamics or self.plant,
            "noise": self.noise,
            "backend": self.spec.backend,
            "actuators": self.actuators,
            "delay_steps": self.delay_steps,
        }
        if self.limits is not None:
            kw["limits"] = self.limits
        if np.any(self.qd0):
            kw["qd0"] = self.qd0
        return kw

    def simulate(self, **overrides):
        """Run it with [`afstik.simulate`][afstik.sim.simulator.simulate]; ``overrides`` replace
        keyword arguments."""
        from afstik.sim.simulator import simulate

        return simulate(
            self.controller, self.trajectory, self.q0, **{**self.simulate_kwargs(), **overrides}
        )


def _namer(names: dict | None):
    names = names or {}

    def name(f: str) -> str:
        key = _KEY_OF_FIELD.get(f, f.replace("_", "-"))
        return names.get(key, f)

    return name


@contextlib.contextmanager
def _naming(names: dict | None):
    """Re-raise an InputError on a spec field under the name the user wrote it with."""
    name = _namer(names)
    known = {f.replace("-", "_") for f in (names or {})} | set(_KEY_OF_FIELD)
    known |= set(RunSpec.__dataclass_fields__)
    try:
        yield name
    except InputError as exc:
        if exc.field in known:
            raise InputError(name(exc.field), exc.value, exc.allowed) from None
        raise


def build_run(spec: RunSpec, names: dict | None = None) -> BuiltRun:
    """Check ``spec`` and build its run (see the module docstring).

    Raises
    ------
    InputError
        For the first bad value, named as in ``names`` (else by its field).
    """
    with _naming(names):
        check_choice("backend", spec.backend, BACKENDS)
        if spec.robot in ROBOTS:
            return _planar(spec, names)
        return _urdf(spec, names)


#: The fields that make only the controller (what a tuning candidate changes).
CONTROLLER_FIELDS = ("method", "kp", "kd", "ki", "k1", "tnorm", "kd_mode", "kp_range",
                     "kd_range", "input_range", "output", "supervisor")  # fmt: skip


def with_controller(b: BuiltRun, spec: RunSpec) -> BuiltRun:
    """``b`` with the controller of ``spec``, which differs from ``b.spec`` only in
    `CONTROLLER_FIELDS`: the same path, start, model, plant (the MuJoCo model too), noise
    and limits, none of them built again.

    ``build_run(spec)`` gives the same run: the simulator resets every piece that has
    state (plant, limits, actuators, delay) at the start of a run. Runs that share
    ``b`` must not run at the same time.
    """
    old, new = b.spec.to_dict(), spec.to_dict()
    for f in old:
        if f not in CONTROLLER_FIELDS and old[f] != new[f]:
            raise InputError(f, new[f], f"{old[f]!r}, as in the built run (only the controller "
                             "may change)")  # fmt: skip
    kw = controller_kwargs(spec)
    ctrl = make_controller(model=b.controller.model, **kw)
    ctrl.secondary = b.controller.secondary
    _honour_scene(ctrl, b.kinematics, spec)
    return replace(b, spec=spec, controller=ctrl, meta={**b.meta, **fuzzy_meta(kw)})


def _honour_scene(ctrl: Controller, robot, spec: RunSpec) -> None:
    """With a ``scene`` or ``self_collision = "on"``: the constrained step honours the distance
    rows ([`DistanceLimit`][afstik.constraints.distance.DistanceLimit] on ``robot``, the nominal
    URDF robot; with self-collision the robot's own sphere pairs too) besides the run's own
    limits."""
    own = spec.self_collision == "on"
    if spec.scene is None and not own:
        return
    from afstik.constraints import ConstrainedStep, DistanceLimit
    from afstik.scene.file import scene_from_tables
    from afstik.scene.scene import Scene

    if not isinstance(ctrl.inverse, ConstrainedStep):
        if spec.scene is None:
            raise InputError("self_collision", "on", "only with inverse qp")
        raise InputError("scene", [t.get("name") for t in spec.scene], "only with inverse qp")
    scene = Scene([]) if spec.scene is None else scene_from_tables(list(spec.scene), "scene")
    ctrl.inverse.honour(DistanceLimit(robot, scene, self_collision=own))


def _check_q0_clear(ctrl: Controller, q0: np.ndarray) -> None:
    """Refuse a start posture that a distance limit's rows cannot keep clear (a sphere a joint
    moves already inside an obstacle, or two of the robot's spheres overlapping)."""
    for lim in getattr(ctrl.inverse, "extra", ()):
        why = lim.overlaps(q0) if hasattr(lim, "overlaps") else ""
        if why:
            raise InputError("q0", np.round(q0, 4).tolist(),
                             f"a start posture clear of the scene ({why})")  # fmt: skip


def _positive_gains(name: str, v):
    if v is None:
        return None
    if isinstance(v, tuple | list):
        return tuple(check_positive(name, x) for x in v)
    return check_positive(name, v)


def controller_kwargs(spec: RunSpec) -> dict:
    """Checked keyword arguments of [`afstik.make_controller`][afstik.controllers.make_controller]
    after the model."""
    method = check_choice("method", spec.method, METHODS)
    inverse = check_choice("inverse", spec.inverse, INVERSES)
    eps = check_positive("dls_eps", spec.dls_eps)
    lmax = check_positive("dls_lambda_max", spec.dls_lambda_max)
    kw: dict[str, Any] = {
        "method": method,
        "inverse": make_inverse(inverse, eps=eps, lambda_max=lmax),
        "kp": _positive_gains("kp", spec.kp),
        "kd": _positive_gains("kd", spec.kd),
        "tnorm": check_choice("tnorm", spec.tnorm, TNORMS),
        "kd_mode": check_choice("kd_mode", spec.kd_mode, KD_MODES),
        "kp_range": _range("kp_range", spec.kp_range),
        "kd_range": _range("kd_range", spec.kd_range),
        "input_range": check_positive("input_range", spec.input_range),
        "output": check_choice("output", spec.output, OUTPUT_MODES),
        "tau_in": _tau("tau_in", spec.tau_in),
        "tau_gain": _tau("tau_gain", spec.tau_gain),
    }
    for k in ("ki", "k1"):
        if getattr(spec, k) is not None:
            if method != "csosm-aik":
                raise InputError(k, getattr(spec, k), "only with method csosm-aik")
            kw[k] = _positive_gains(k, getattr(spec, k))
    if spec.supervisor is not None:
        kw = _with_supervisor(kw, spec.supervisor, method)
    return kw


def _tau(name: str, v) -> float:
    """A filter time constant: finite, >= 0 (s; 0: off)."""
    ok = not isinstance(v, bool) and isinstance(v, int | float) and math.isfinite(v) and v >= 0
    if not ok:
        raise InputError(name, v, "a finite number >= 0 (s; 0: no filter)")
    return float(v)


def _range(name: str, v) -> tuple[float, float]:
    try:
        lo, hi = (float(x) for x in v)
    except (TypeError, ValueError):
        raise InputError(name, v, "min,max with 0 < min < max") from None
    if not 0 < lo < hi < float("inf"):
        raise InputError(name, v, "min,max with 0 < min < max")
    return lo, hi


def _with_supervisor(kw: dict, sup, method: str) -> dict:
    """Replace the fuzzy options by a supervisor spec (a SupervisorSpec or its table)."""
    if method not in FUZZY_METHODS:
        allowed = "only with a fuzzy method: " + ", ".join(FUZZY_METHODS)
        raise InputError("supervisor", getattr(sup, "name", sup), allowed)
    for key, default in FUZZY_DEFAULTS.items():
        if kw[key] != default:
            raise InputError(key, kw[key], "its default with a supervisor (the spec sets it)")
    if isinstance(sup, dict):
        sup = SupervisorSpec.from_dict(sup, where="supervisor")
    elif not isinstance(sup, SupervisorSpec):
        raise InputError("supervisor", sup, "a SupervisorSpec or its table (docs/supervisors.md)")
    out = {k: v for k, v in kw.items() if k not in FUZZY_DEFAULTS}
    out["supervisor"] = sup
    return out


def fuzzy_meta(kw: dict) -> dict:
    """The fuzzy settings of a run for metrics.json: t-norm, kd mode, output, supervisor."""
    spec = kw.get("supervisor")
    if spec is None:
        return {k: kw[k] for k in ("tnorm", "kd_mode", "output", "tau_in", "tau_gain")}
    return {
        "tnorm": spec.tnorm,
        "kd_mode": spec.kd_mode,
        "output": spec.output,
        "tau_in": spec.tau_in,
        "tau_gain": spec.tau_gain,
        "supervisor": spec.to_dict(),
    }


def _refuse(spec: RunSpec, fields_: tuple, allowed: str) -> None:
    for f in fields_:
        if getattr(spec, f) is not None:
            raise InputError(f, getattr(spec, f), allowed)


def _start(spec: RunSpec, n: int, default) -> tuple[np.ndarray, np.ndarray]:
    """``(q0, qd0)``: checked against the joint count ``n``."""
    q0 = np.asarray(default if spec.q0 is None else spec.q0, dtype=float)
    qd0 = np.zeros(n) if spec.qd0 is None else np.asarray(spec.qd0, dtype=float)
    for f, v in (("q0", q0), ("qd0", qd0)):
        if v.shape != (n,) or not np.all(np.isfinite(v)):
            raise InputError(f, v.tolist(), f"{n} finite numbers (rad or rad/s)")
    return q0, qd0


def _timing(spec: RunSpec, default_duration: float) -> tuple[float, int]:
    """``(duration, n_samples)``."""
    dt = check_positive("dt", spec.dt)
    duration = default_duration
    if spec.duration is not None:
        duration = check_positive("duration", spec.duration)
    return duration, len(sample_times(dt, duration))


def _actuators(spec: RunSpec, n: int, qd0, joint_names=None):
    actuators = None
    if spec.qd_max is not None or spec.qdd_max is not None:
        actuators = ActuatorLimits.from_values(
            spec.qd_max, spec.qdd_max, n_joints=n, names=joint_names
        )
        actuators.check_start(qd0)
    return actuators, check_delay_steps("delay_steps", spec.delay_steps)


def _lengths(spec: RunSpec, names: dict | None, n: int) -> None:
    unc = spec.uncertainty or {}
    values = {
        "q0": spec.q0,
        "link-errors": unc.get("link_errors"),
        "joint-offsets": unc.get("joint_offsets"),
        "qd-max": spec.qd_max,
        "qdd-max": spec.qdd_max,
    }
    name = _namer(names)
    sources = {k: name(UNCERTAINTY_KEYS.get(k, k.replace("-", "_"))) for k in values}
    check_lengths(values, sources, n)


def _planar(spec: RunSpec, names: dict | None) -> BuiltRun:
    """A planar arm (planar2, planar3): the paper's defaults, plant vs model."""
    robot = check_choice("robot", spec.robot, ROBOTS)
    _refuse(spec, URDF_FIELDS, "only with URDF robots (panda, ur5, PATH.urdf)")
    exp = EXPERIMENTS[robot]
    nominal = ROBOTS[robot]()
    if spec.link_lengths is not None:
        nominal = PlanarArm(spec.link_lengths, task=nominal.task, name=nominal.name)
    n = nominal.n_joints
    _lengths(spec, names, n)
    unc = Uncertainty(**spec.uncertainty) if spec.uncertainty else Uncertainty()
    model = unc.model(nominal)
    plant = unc.plant(nominal) if unc.changes_plant else nominal
    traj_name = check_choice("trajectory", spec.trajectory or exp.trajectory, TRAJECTORIES)
    try:
        traj = TRAJECTORIES[traj_name](**dict(spec.trajectory_params))
    except TypeError as exc:
        allowed = f"fields of {traj_name}"
        raise InputError("trajectory_params", spec.trajectory_params, allowed) from exc
    if nominal.n_axes == 3:
        traj = WithOrientation(traj, phi=spec.phi)
    default = exp.duration if traj_name == exp.trajectory else traj.period
    duration, n_samples = _timing(spec, default)
    kw = controller_kwargs(spec)
    ctrl = make_controller(model=model, **kw)
    q0, qd0 = _start(spec, n, exp.q0)
    check_positive("error_bound", spec.error_bound)
    dynamics = _dynamics(spec, nominal, nominal)
    if dynamics is not None and unc.changes_plant:
        raise InputError(
            "plant", "mujoco", "kinematic with --link-errors, --tool-extension or --joint-offsets"
        )
    actuators, delay = _actuators(spec, n, qd0)
    return BuiltRun(
        spec, nominal, ctrl, traj, traj_name, plant, q0, qd0, duration, n_samples,
        noise=unc.noise(n_samples, nominal.n_axes), actuators=actuators, delay_steps=delay,
        dynamics=dynamics, uncertainty=unc,
        meta={**fuzzy_meta(kw), "uncertainty": unc.to_dict()},
    )  # fmt: skip


def _dynamics(spec: RunSpec, robot, kinematics):
    """The MuJoCo plant ``spec.plant`` asks for on the nominal ``robot``, or None."""
    kind = check_choice("plant", spec.plant, PLANTS)
    if kind == "kinematic":
        _refuse(spec, MUJOCO_FIELDS, "only with --plant mujoco")
        return None
    from afstik.plants.mujoco import MujocoPlant

    kw: dict[str, Any] = {
        f: getattr(spec, f) for f in MUJOCO_FIELDS if getattr(spec, f) is not None
    }
    if "payload" in kw and not kw["payload"] >= 0:
        raise InputError("payload", kw["payload"], "a mass >= 0 kg")
    for f, allowed in (("friction_scale", "a factor >= 0"),
                       ("torque_noise", "a standard deviation >= 0 N m")):  # fmt: skip
        if f in kw and not kw[f] >= 0:
            raise InputError(f, kw[f], allowed)
    if "payload_com" in kw:
        kw["payload_com"] = np.asarray(kw["payload_com"], dtype=float)
    lim = kw.get("torque_limits")
    if lim is not None and lim not in ("urdf", "off"):
        lim = np.asarray(lim, dtype=float)
        if lim.shape != (robot.n_joints,) or np.any(lim <= 0):
            allowed = f"urdf, off, or {robot.n_joints} limits > 0 N m"
            raise InputError("torque_limits", kw["torque_limits"], allowed)
        kw["torque_limits"] = lim
    if "substeps" in kw and (not isinstance(kw["substeps"], int) or kw["substeps"] < 1):
        raise InputError("substeps", kw["substeps"], "an integer >= 1")
    kw["seed"] = int((spec.uncertainty or {}).get("seed", 0))
    return MujocoPlant(robot, kinematics=kinematics, **kw)


def _urdf_options(spec: RunSpec) -> dict:
    """The checked URDF-only choices: limit handling, secondary task, orientation."""
    from afstik.controllers.nullspace import SECONDARY
    from afstik.kinematics.so3 import ORIENTATION_ERRORS
    from afstik.paths.orientation import ORIENTATIONS
    from afstik.paths.spatial import PATHS3D
    from afstik.sim.limits import HANDLINGS

    d = DEFAULTS
    traj_name = check_choice(
        "trajectory", spec.trajectory or d["urdf.trajectory"], (*PATHS3D, "bag")
    )
    if (spec.bag is not None or spec.topic is not None) and traj_name != "bag":
        field = "bag" if spec.bag is not None else "topic"
        raise InputError(field, getattr(spec, field), "only with trajectory bag")
    handling = check_choice("limits", spec.limits or d["urdf.limits"], HANDLINGS)
    secondary = check_choice("nullspace", spec.nullspace or d["urdf.nullspace"], SECONDARY)
    if handling == "avoid":
        if secondary == "centring":
            raise InputError(
                "nullspace",
                secondary,
                "limits or none with --limits avoid (the null space "
                "then holds the joint-limit avoidance task)",
            )
        secondary = "limits"
    orientation = spec.orientation or d["urdf.orientation"]
    err = spec.orientation_error or d["urdf.orientation_error"]
    return {
        "trajectory": traj_name,
        "handling": handling,
        "secondary": secondary,
        "orientation": check_choice("orientation", orientation, ORIENTATIONS),
        "orientation_error": check_choice("orientation_error", err, ORIENTATION_ERRORS),
    }


def _vector3(f: str, v):
    if v is None:
        return None
    a = np.asarray(v, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise InputError(f, list(v), "exactly 3 comma-separated numbers")
    return a


def _nullspace(spec: RunSpec, secondary: str) -> dict:
    ns = {}
    if spec.nullspace_gains is not None:
        g = spec.nullspace_gains
        if len(g) != 2:
            raise InputError("nullspace_gains", list(g), "exactly 2 comma-separated numbers")
        ns["kp"] = check_positive("nullspace_gains", g[0])
        ns["kd"] = check_positive("nullspace_gains", g[1])
    if spec.limit_margin is not None:
        margin = check_positive("limit_margin", spec.limit_margin)
        if margin >= 0.5:
            raise InputError("limit_margin", margin, "a fraction of the range in (0, 0.5)")
        if secondary != "limits":
            allowed = "only with --nullspace limits or --limits avoid"
            raise InputError("limit_margin", margin, allowed)
        ns["margin"] = margin
    return ns


def _check_q0_limits(robot, q0, handling: str) -> None:
    outside = (q0 < robot.lower - 1e-12) | (q0 > robot.upper + 1e-12)
    if handling != "off" and np.any(outside):
        i = int(np.argmax(outside))
        raise InputError(
            "q0",
            q0.tolist(),
            f"joint positions within the URDF limits ({robot.joint_names[i]} must lie in "
            f"[{robot.lower[i]:.4g}, {robot.upper[i]:.4g}])",
        )


def _bag_path(spec: RunSpec, robot):
    """The desired path of ``trajectory = "bag"``: the recorded ``topic`` of ``bag``."""
    from afstik.ros2.targets import bag_path

    if not spec.bag:
        raise InputError("bag", None, "a bag (--bag) with trajectory bag")
    if not spec.topic:
        raise InputError("topic", None, "a topic (--topic) with trajectory bag")
    return bag_path(robot, spec.bag, spec.topic)


def _urdf_uncertainty(spec: RunSpec) -> Uncertainty:
    """The model errors of a URDF run: joint offsets and Jacobian error (and the seed).

    The planar arms' link errors, tool extension and measurement noise are
    refused; a URDF robot's unknown tool is ``tool_offset``.
    """
    unc = dict(spec.uncertainty or {})
    for f, v in unc.items():
        if f in (*URDF_ERRORS, "seed") or v in (None, 0, 0.0, ()):
            continue
        allowed = "only with the planar robots (planar2, planar3)"
        if f == "tool_extension":
            allowed += "; a URDF robot's unknown tool is --tool-offset"
        raise InputError(f, v, allowed)
    return Uncertainty(**{k: v for k, v in unc.items() if k in (*URDF_ERRORS, "seed")})


def _urdf(spec: RunSpec, names: dict | None) -> BuiltRun:
    """A URDF robot (panda, ur5, PATH.urdf): joint limits, null space, model errors.

    The model errors: ``tool_offset`` on the plant, ``joint_offsets`` and
    ``jacobian_error`` on the controller's model
    ([`Uncertainty.miscalibrated`][afstik.sim.uncertainty.Uncertainty.miscalibrated]).
    """
    from afstik.controllers.nullspace import make_secondary
    from afstik.kinematics.urdf import BUNDLED, load_robot, with_tool_offset, working_posture
    from afstik.paths.spatial import DEFAULT_PLANE_RPY, FITTED, fit_default_path, path_for_robot
    from afstik.sim.limits import JointLimits

    for f in ("link_lengths",):
        if getattr(spec, f) is not None:
            raise InputError(f, getattr(spec, f), "only with the planar robots (planar2, planar3)")
    unc = _urdf_uncertainty(spec)
    if spec.trajectory_params:
        raise InputError("trajectory_params", spec.trajectory_params, "only with the planar robots")
    o = _urdf_options(spec)
    robot = load_robot(
        spec.robot,
        frame=spec.frame,
        task=spec.task or DEFAULTS["urdf.task"],
        orientation_error=o["orientation_error"],
    )
    n = robot.n_joints
    _lengths(spec, names, n)
    unnamed = spec.robot not in BUNDLED
    bent = unnamed and spec.q0 is None  # no --q0 for an arm afstik does not name
    q0, qd0 = _start(spec, n, working_posture(robot) if bent else robot.q_ref.copy())
    _check_q0_limits(robot, q0, o["handling"])
    rpy = _vector3("plane_rpy", spec.plane_rpy)
    path_options = {
        "rpy": DEFAULT_PLANE_RPY if rpy is None else rpy,
        "origin": _vector3("plane_origin", spec.plane_origin),
        "size": None if spec.size is None else check_positive("size", spec.size),
        "period": None if spec.period is None else check_positive("period", spec.period),
        "waypoints": spec.waypoints,
    }
    offset = _vector3("tool_offset", spec.tool_offset)
    plant = None if offset is None else with_tool_offset(robot, offset)
    model = unc.miscalibrated(robot)
    if plant is None and unc.joint_offsets is not None and np.any(unc.joint_offsets):
        plant = robot  # measured on the true robot, which the model no longer is
    # The path starts where the real tool is (the plant's frame, if any).
    if o["trajectory"] == "bag":
        traj = _bag_path(spec, plant or robot)
    elif (
        unnamed and o["trajectory"] in FITTED and (spec.size, rpy, spec.plane_origin) == (None,) * 3
    ):
        # An arm afstik does not name: start posture, size and plane from its reach and limits.
        fit = fit_default_path(plant or robot, q0, o["trajectory"], period=path_options["period"],
                               duration=spec.duration, dt=spec.dt,
                               orientation=o["orientation"])  # fmt: skip
        traj = fit.path
        path_options.update(size=fit.size, rpy=fit.rpy)
    else:
        traj = path_for_robot(plant or robot, q0, o["trajectory"], o["orientation"], **path_options)
    dynamics = _dynamics(spec, robot, plant)
    duration, n_samples = _timing(spec, traj.period)
    kw = controller_kwargs(spec)
    ctrl = make_controller(model=model, **kw)
    ctrl.secondary = make_secondary(o["secondary"], robot, **_nullspace(spec, o["secondary"]))
    _honour_scene(ctrl, robot, spec)
    _check_q0_clear(ctrl, q0)
    check_positive("error_bound", spec.error_bound)
    actuators, delay = _actuators(spec, n, qd0, robot.joint_names)
    meta = {
        **fuzzy_meta(kw),
        "frame": robot.frame,
        "task": robot.task,
        "urdf": None if spec.robot in ("panda", "ur5") else str(Path(spec.robot).resolve()),
        "nullspace": repr(ctrl.secondary) if ctrl.secondary is not None else "none",
        "joint_names": list(robot.joint_names),
        "path_options": {k: v for k, v in path_options.items() if v is not None},
        "tool_offset": None if offset is None else offset.tolist(),
        "orientation": o["orientation"],
        "orientation_error": o["orientation_error"],
        "scene": None if spec.scene is None else [t["name"] for t in spec.scene],
        "self_collision": spec.self_collision or "off",
        # Reference orientation of the rx, ry, rz coordinates (r = log(R R_ref^T)),
        # so that plots can draw the tool frames.
        "R_ref": robot.R_ref.tolist(),
    }
    if model is not robot:
        meta["uncertainty"] = unc.to_dict()
    return BuiltRun(
        spec, robot, ctrl, traj, o["trajectory"], plant, q0, qd0, duration, n_samples,
        actuators=actuators, delay_steps=delay, dynamics=dynamics,
        limits=JointLimits.from_robot(robot, o["handling"]), uncertainty=unc, meta=meta,
    )  # fmt: skip
