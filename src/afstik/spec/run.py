"""One run, in plain values: [`RunSpec`][afstik.spec.run.RunSpec].

A [`RunSpec`][afstik.spec.run.RunSpec] says everything a run needs, for the planar arms and the
URDF robots alike: the robot, the path and its parameters, the method and its
gains, the fuzzy supervisor, the inverse, the plant and its uncertainty, the
actuator limits, the delay and noise, the time step, the duration and the
backend. ``None`` means "the default for this robot" (the paper's path, q0 and
duration for the planar arms; [`afstik.cli.run_robot`][afstik.cli.run_robot] lists the URDF
robots'); every other default comes from `afstik.spec.defaults.DEFAULTS`.

``afstik run`` builds one spec from the command line, the ``--config`` file
and the defaults, in that order of precedence, and writes it beside its
results as ``run.toml`` ([`RunSpec.to_toml`][afstik.spec.run.RunSpec.to_toml]); ``afstik run
--config run.toml`` repeats the run. [`afstik.run_batch`][afstik.studies.batch.run_batch] takes a
list of specs (``afstik.Scenario`` is the same class), and
[`afstik.spec.build.build_run`][afstik.spec.build.build_run] turns one into the objects the
simulator needs, checking every value.

Units: m, rad, s; gains in 1/s^2 (``kp``, ``ki``, ``k1``) and 1/s (``kd``).

Two forms of plain data:

* [`RunSpec.to_dict`][afstik.spec.run.RunSpec.to_dict] /
  [`RunSpec.from_dict`][afstik.spec.run.RunSpec.from_dict]: the field names, with ``uncertainty`` a
  table of [`Uncertainty`][afstik.sim.uncertainty.Uncertainty] fields (what batch JSON files hold);
* [`RunSpec.to_config`][afstik.spec.run.RunSpec.to_config] /
  [`RunSpec.from_config`][afstik.spec.run.RunSpec.from_config]: the keys of an experiment file
  ([`afstik.spec.config`][afstik.spec.config], the long flags of ``afstik run``), with the
  uncertainty fields at the top level.

Example
-------
>>> from afstik.spec.run import RunSpec
>>> spec = RunSpec(robot="planar3", method="afstik", trajectory="circle", duration=2.0)
>>> print(*spec.to_toml().splitlines()[1:7], sep="\\n")
robot = "planar3"
method = "afstik"
trajectory = "circle"
phi = 0.0
dt = 0.001
duration = 2.0
>>> RunSpec.from_toml(spec.to_toml()) == spec
True
>>> RunSpec.from_dict(spec.to_dict()) == spec
True
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any

from afstik.errors import InputError
from afstik.fuzzy.spec import SupervisorSpec
from afstik.spec.config import parse_config
from afstik.spec.defaults import DEFAULTS, FUZZY_DEFAULTS
from afstik.spec.toml import dumps

__all__ = ["RunSpec", "UNCERTAINTY_KEYS", "OUTPUT_KEYS"]

#: Experiment-file keys that fill `RunSpec.uncertainty` (key -> field).
UNCERTAINTY_KEYS = {
    "link-errors": "link_errors",
    "tool-extension": "tool_extension",
    "joint-offsets": "joint_offsets",
    "jacobian-error": "jacobian_error",
    "noise-std": "noise_std",
    "seed": "seed",
}
#: Experiment-file keys that say where results go, not what is run.
OUTPUT_KEYS = ("out", "video")

_D = DEFAULTS
_F = FUZZY_DEFAULTS


@dataclass(frozen=True)
class RunSpec:
    """One run, in plain values; ``None`` means the robot's default.

    Planar arms: ``link_lengths`` replaces the nominal model's lengths (m);
    ``trajectory_params`` are the fields of the path's class (e.g. ``ax``,
    ``ay``, ``wx``, ``wy`` of the figure-eight, m and rad/s); ``phi`` the
    desired orientation of pose tasks (rad); ``uncertainty`` holds
    [`Uncertainty`][afstik.sim.uncertainty.Uncertainty] fields (the true robot and
    the measurement). URDF robots: ``frame``, ``task``, ``waypoints``,
    ``plane_origin`` (m), ``plane_rpy`` (rad), ``size`` (m), ``period`` (s),
    ``orientation``, ``orientation_error``, ``limits``, ``nullspace``,
    ``nullspace_gains`` (1/s^2, 1/s), ``limit_margin`` and ``tool_offset``
    (m), as the flags of ``afstik run``; their ``uncertainty`` takes
    ``joint_offsets`` (rad), ``jacobian_error`` and ``seed``, errors of the
    controller's model
    ([`Uncertainty.miscalibrated`][afstik.sim.uncertainty.Uncertainty.miscalibrated]).
    ``plant = "mujoco"`` takes
    ``payload`` (kg), ``payload_com`` (m), ``friction_scale``,
    ``torque_noise`` (N m), ``torque_limits`` and ``substeps``. ``scene`` holds
    obstacle tables (m; docs/scene.md) that ``inverse = "qp"`` keeps the arm clear of, and
    ``self_collision = "on"`` its own links apart (the SRDF's pairs exempted). ``qd_max``
    (rad/s), ``qdd_max`` (rad/s^2) and ``delay_steps`` (samples) limit the
    actuators ([`afstik.sim.actuators`][afstik.sim.actuators]). ``backend`` is the backend of
    ``afstik run``; [`afstik.run_batch`][afstik.studies.batch.run_batch] takes its own.
    """

    robot: str = _D["run.robot"]
    method: str = _D["run.method"]
    q0: tuple | None = None
    qd0: tuple | None = None
    link_lengths: tuple | None = None
    trajectory: str | None = None
    trajectory_params: dict = field(default_factory=dict)
    phi: float = _D["run.phi"]
    dt: float = _D["run.dt"]
    duration: float | None = None
    inverse: str = _D["inverse.name"]
    dls_eps: float = _D["inverse.dls_eps"]
    dls_lambda_max: float = _D["inverse.dls_lambda_max"]
    kp: float | tuple | None = None
    kd: float | tuple | None = None
    ki: float | tuple | None = None
    k1: float | tuple | None = None
    tnorm: str = _F["tnorm"]
    kd_mode: str = _F["kd_mode"]
    kp_range: tuple = _F["kp_range"]
    kd_range: tuple = _F["kd_range"]
    input_range: float = _F["input_range"]
    output: str = _F["output"]
    tau_in: float = _F["tau_in"]
    tau_gain: float = _F["tau_gain"]
    supervisor: Any = None  # a SupervisorSpec or its dict (docs/supervisors.md)
    error_bound: float = _D["run.error_bound"]
    uncertainty: dict | None = None
    qd_max: float | tuple | None = None
    qdd_max: float | tuple | None = None
    delay_steps: int = _D["actuators.delay_steps"]
    backend: str = _D["run.backend"]
    plant: str = _D["plant.kind"]
    payload: float | None = None
    payload_com: tuple | None = None
    friction_scale: float | None = None
    torque_noise: float | None = None
    torque_limits: str | tuple | None = None
    substeps: int | None = None
    frame: str | None = None
    task: str | None = None
    waypoints: str | None = None
    bag: str | None = None  # with trajectory "bag": the recorded bag (folder or .mcap)
    topic: str | None = None  # with trajectory "bag": the topic holding the path
    plane_origin: tuple | None = None
    plane_rpy: tuple | None = None
    size: float | None = None
    period: float | None = None
    orientation: str | None = None
    orientation_error: str | None = None
    limits: str | None = None
    nullspace: str | None = None
    nullspace_gains: tuple | None = None
    limit_margin: float | None = None
    tool_offset: tuple | None = None
    scene: tuple | None = None  # obstacle tables (docs/scene.md), with inverse "qp"
    self_collision: str | None = None  # "on": also keep the robot's own links apart (qp)

    # -- field names (batch JSON files, tuning) ---------------------------------
    @classmethod
    def from_dict(cls, d: dict) -> RunSpec:
        """Build from [`to_dict`][afstik.spec.run.RunSpec.to_dict]'s plain data; unknown keys raise
        [`InputError`][afstik.errors.InputError]."""
        names = _field_names()
        bad = sorted(set(d) - names)
        if bad:
            raise InputError("scenario", bad[0], "one of " + ", ".join(sorted(names)))
        d = {k: tuple(v) if isinstance(v, list) else v for k, v in d.items()}
        if isinstance(d.get("uncertainty"), dict):
            d["uncertainty"] = {
                k: tuple(v) if isinstance(v, list) else v for k, v in d["uncertainty"].items()
            }
        return cls(**d)

    def to_dict(self) -> dict:
        """Plain fields (a shallow copy; ``dataclasses.asdict`` costs 0.3 ms a run)."""
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        for k in ("trajectory_params", "uncertainty"):
            if isinstance(d[k], dict):
                d[k] = dict(d[k])
        if isinstance(d["supervisor"], SupervisorSpec):
            d["supervisor"] = d["supervisor"].to_dict()
        return d

    # -- experiment-file keys (afstik run --config, run.toml) ---------------------
    @classmethod
    def from_config(cls, values: dict) -> RunSpec:
        """Build from checked experiment-file values
        ([`load_config`][afstik.spec.config.load_config]).

        The output keys (`OUTPUT_KEYS`) are not part of a run and are
        left out; the uncertainty keys fill `uncertainty`.
        """
        kw: dict[str, Any] = {}
        unc: dict[str, Any] = {}
        for key, v in values.items():
            if key in OUTPUT_KEYS:
                continue
            if key in UNCERTAINTY_KEYS:
                unc[UNCERTAINTY_KEYS[key]] = v
            else:
                kw[key.replace("-", "_")] = v
        if unc:
            kw["uncertainty"] = unc
        return cls.from_dict(kw)

    def to_config(self) -> dict:
        """Experiment-file keys and values: what
        [`from_config`][afstik.spec.run.RunSpec.from_config] takes back.

        ``None`` values and an empty ``trajectory_params`` are left out.
        """
        out: dict[str, Any] = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "uncertainty":
                for key, name in UNCERTAINTY_KEYS.items():
                    if v and v.get(name) is not None:
                        out[key] = _plain(v[name])
                continue
            if v is None or (f.name == "trajectory_params" and not v):
                continue
            if isinstance(v, SupervisorSpec):
                v = v.to_dict()
            out[f.name.replace("_", "-")] = _plain(v)
        return out

    def to_toml(self) -> str:
        """The spec as an experiment file (TOML); floats are written losslessly."""
        head = "# afstik run spec: afstik run --config run.toml --out DIR repeats this run\n"
        return head + dumps(self.to_config())

    @classmethod
    def from_toml(cls, text: str, name: str = "<run.toml>") -> RunSpec:
        """Parse and check experiment-file text; errors are prefixed with ``name``."""
        return cls.from_config(parse_config(text, name, "toml"))


def _plain(v):
    """Tuples as lists and dicts copied, for TOML and JSON."""
    if isinstance(v, tuple | list):
        return [_plain(x) for x in v]
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    return v


_NAMES: set[str] = set()


def _field_names() -> set[str]:
    if not _NAMES:
        _NAMES.update(f.name for f in fields(RunSpec))
    return _NAMES
