"""Experiment files for ``afstik run --config FILE``: schema, loader and checks.

An experiment file is TOML (``.toml``) or JSON (``.json``) holding one flat
table whose keys are the long flags of ``afstik run`` without the leading
dashes; ``kd-mode`` may also be spelled ``kd_mode``. Flags given on the
command line override the file. Example:

    robot = "planar2"
    trajectory = "circle"
    method = "rrbsi-afstik"
    duration = 10.0              # s
    q0 = [0.3, "0.6*pi"]         # rad; numbers or strings with pi
    tool-extension = 0.1         # m, an unknown grasped object
    link-errors = [0.02, -0.01]  # m, true minus nominal link lengths
    joint-offsets = [0.01, 0.0]  # rad, true joint zeros minus nominal
    jacobian-error = 0.05        # relative error of the Jacobian estimate
    noise-std = 0.001            # m (rad for phi), std of the noise on x_e
    seed = 7
    qdd-max = [20.0, 40.0]       # rad/s^2 per joint, or one number for all
    qd-max = 2.0                 # rad/s
    delay-steps = 5              # samples of measurement delay
    out = "runs/tool"

Every value is checked against `RUN_SCHEMA`. A bad file raises
[`InputError`][afstik.errors.InputError] naming the file, the key, the value and
what is allowed, e.g. ``exp.toml: dt: got -1; allowed: a finite number > 0``.
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from afstik.controllers import METHODS
from afstik.controllers.inverse import INVERSES
from afstik.controllers.nullspace import SECONDARY
from afstik.errors import FileError, InputError
from afstik.fast import BACKENDS
from afstik.io import MAX_INPUT_BYTES, read_input_text
from afstik.kinematics import ROBOTS
from afstik.kinematics.so3 import ORIENTATION_ERRORS
from afstik.parsing import parse_number
from afstik.paths.orientation import ORIENTATIONS
from afstik.paths.planar import TRAJECTORIES
from afstik.paths.spatial import PATHS3D
from afstik.sim.limits import HANDLINGS
from afstik.spec.defaults import KD_MODES, OUTPUT_MODES, TNORMS

#: Values of ``plant``: exact integration of qdd, or MuJoCo dynamics.
PLANTS = ("kinematic", "mujoco")

__all__ = [
    "Key",
    "RUN_SCHEMA",
    "ConfigError",
    "load_config",
    "parse_config",
    "check_value",
    "check_lengths",
    "robot_joints",
    "scene_tables",
]

#: Largest experiment file read, in bytes.
MAX_FILE_BYTES = MAX_INPUT_BYTES


class ConfigError(FileError):
    """An experiment file cannot be read or parsed (not a value problem)."""


@dataclass(frozen=True)
class Key:
    """One key of an experiment file.

    ``kind`` is one of ``choice``, ``positive`` (> 0), ``nonneg`` (>= 0),
    ``finite``, ``vector`` (a list of numbers; lengths are checked once the
    robot is known), ``range`` (min, max), ``limits`` (a number > 0 or one
    per joint), ``gains`` (a number > 0 or one per task axis), ``torques``
    (``urdf``, ``off`` or limits per joint), ``count`` (integer >= 0),
    ``seed`` (integer in [0, 2**63)), ``robot`` (a robot name or a .urdf
    file), ``table`` (numbers by name), ``text`` and ``path`` (non-empty
    strings), ``supervisor`` (a spec file or table) and ``scene`` (a scene file
    or obstacle tables, docs/scene.md).
    """

    kind: str
    choices: tuple[str, ...] = ()
    unit: str = ""
    help: str = ""

    def allowed(self) -> str:
        """What the key accepts, with its unit, for error messages."""
        unit = f" ({self.unit})" if self.unit else ""
        return {
            "choice": "one of " + ", ".join(self.choices),
            "positive": f"a finite number > 0{unit}",
            "nonneg": f"a finite number >= 0{unit}",
            "finite": f"a finite number{unit}",
            "vector": f"a list of finite numbers{unit}, one per joint",
            "range": f"two numbers min, max{unit} with 0 < min < max",
            "seed": "an integer from 0 to 2**63 - 1",
            "limits": f"a number > 0{unit} or a list of them, one per joint",
            "count": f"an integer >= 0{unit}",
            "path": "a non-empty string (a folder)",
            "robot": "planar2, planar3, panda, ur5, or the path of a .urdf file",
            "text": "a non-empty string",
            "gains": f"a finite number > 0{unit} or a list of them, one per task axis",
            "torques": f"urdf, off, or a list of limits > 0{unit}, one per joint",
            "table": "a table of finite numbers",
            "supervisor": "a .toml/.fll/.fis file name (relative to this file) or a table "
            "with the keys of docs/supervisors.md",
            "scene": "a scene file name (relative to this file) or [[scene]] tables with the "
            "keys of docs/scene.md",
        }[self.kind]


#: Robots named by ``afstik run --robot`` besides the planar arms and URDF files.
BUNDLED_ROBOTS = ("panda", "ur5")
#: Every path name: the planar arms' and the URDF robots'.
# "bag": a recorded ROS 2 topic (URDF robots; with the bag and topic keys)
PATH_NAMES = tuple(dict.fromkeys((*TRAJECTORIES, *PATHS3D, "bag")))

#: Keys of an experiment file (= the long flags of ``afstik run``).
RUN_SCHEMA: dict[str, Key] = {
    "robot": Key("robot", help="robot: planar2, planar3, panda, ur5 or a .urdf file"),
    "trajectory": Key("choice", PATH_NAMES, help="desired path"),
    "method": Key("choice", METHODS, help="IK method"),
    "dt": Key("positive", unit="s", help="time step"),
    "duration": Key("positive", unit="s", help="length of the run"),
    "kp": Key("gains", unit="1/s^2", help="fixed Kp of cik/csosm-aik"),
    "kd": Key("gains", unit="1/s", help="fixed Kd of cik/csosm-aik"),
    "ki": Key("gains", unit="1/s^2", help="super-twisting integral gain of csosm-aik"),
    "k1": Key("gains", unit="1/s^2", help="super-twisting root gain of csosm-aik"),
    "inverse": Key("choice", INVERSES, help="how J qdd = b is solved"),
    "dls-eps": Key("positive", help="DLS threshold on sigma_min"),
    "dls-lambda-max": Key("positive", help="DLS largest damping"),
    "q0": Key("vector", unit="rad", help="initial joints"),
    "qd0": Key("vector", unit="rad/s", help="initial joint rates"),
    "phi": Key("finite", unit="rad", help="desired phi of pose tasks"),
    "tnorm": Key("choice", TNORMS, help="fuzzy conjunction"),
    "kd-mode": Key("choice", KD_MODES, help="fuzzy Kd mapping"),
    "kp-range": Key("range", unit="1/s^2", help="fuzzy Kp universe"),
    "kd-range": Key("range", unit="1/s", help="fuzzy Kd universe"),
    "input-range": Key("positive", unit="m or rad", help="fuzzy input half-width"),
    "output": Key("choice", OUTPUT_MODES, help="fuzzy output: absolute or increment (K0 + dK)"),
    "tau-in": Key("nonneg", unit="s", help="low-pass of the fuzzy supervisor's inputs (0: off)"),
    "tau-gain": Key("nonneg", unit="s", help="low-pass of the fuzzy supervisor's gains (0: off)"),
    "supervisor": Key("supervisor", help="fuzzy supervisor spec: a file or an inline table"),
    "scene": Key("scene", help="obstacles the qp step keeps clear of: a scene file or tables"),
    "self-collision": Key("choice", ("off", "on"), help="the qp step keeps the links apart"),
    "error-bound": Key("positive", unit="m or rad", help="divergence bound on |e|"),
    "backend": Key("choice", BACKENDS, help="compiled kernels or the readable loop"),
    "out": Key("path", help="output folder"),
    "link-lengths": Key("vector", unit="m", help="nominal link lengths of a planar arm"),
    "trajectory-params": Key("table", unit="m, rad/s", help="fields of the planar path"),
    "link-errors": Key("vector", unit="m", help="true minus nominal link lengths"),
    "tool-extension": Key("finite", unit="m", help="extra length of the last true link"),
    "joint-offsets": Key("vector", unit="rad", help="true minus nominal joint zeros"),
    "jacobian-error": Key("nonneg", help="relative error of the Jacobian estimate"),
    "noise-std": Key("nonneg", unit="m or rad", help="std of the noise on measured x_e"),
    "seed": Key("seed", help="seed of the Jacobian error and the noise"),
    "plant": Key("choice", PLANTS, help="what moves the robot"),
    "payload": Key("nonneg", unit="kg", help="unknown mass at the task frame (mujoco)"),
    "payload-com": Key("vector", unit="m", help="payload position in the task frame (mujoco)"),
    "friction-scale": Key("nonneg", help="factor on joint damping and friction (mujoco)"),
    "torque-noise": Key("nonneg", unit="N m", help="std of joint-torque noise (mujoco)"),
    "torque-limits": Key("torques", unit="N m", help="effort limits: urdf, off or per joint"),
    "substeps": Key("count", help="MuJoCo steps per control period (mujoco)"),
    "video": Key("text", help="OUT.mp4: render the run (mujoco)"),
    "qd-max": Key("limits", unit="rad/s", help="actuator velocity limit per joint"),
    "qdd-max": Key("limits", unit="rad/s^2", help="actuator acceleration limit per joint"),
    "delay-steps": Key("count", unit="samples", help="measurement delay"),
    "frame": Key("text", help="task frame of a URDF robot"),
    "task": Key("text", help="position, pose or a subset of x,y,z,rx,ry,rz"),
    "waypoints": Key("text", help="CSV file of t,x,y,z rows for the waypoints path"),
    "bag": Key("text", help="with trajectory bag: the recorded bag (folder or .mcap)"),
    "topic": Key("text", help="with trajectory bag: the pose, path or joint-state topic"),
    "orientation": Key("choice", ORIENTATIONS, help="orientation along planar paths"),
    "orientation-error": Key("choice", ORIENTATION_ERRORS, help="rate of log(R_d R^T)"),
    "plane-origin": Key("vector", unit="m", help="centre of the path's plane"),
    "plane-rpy": Key("vector", unit="rad", help="roll, pitch, yaw of the path's plane"),
    "size": Key("positive", unit="m", help="main size of the URDF path"),
    "period": Key("positive", unit="s", help="period of the URDF path"),
    "limits": Key("choice", HANDLINGS, help="joint-limit handling"),
    "nullspace": Key("choice", SECONDARY, help="secondary task of redundant robots"),
    "nullspace-gains": Key("vector", unit="1/s^2, 1/s", help="KP, KD of the null-space task"),
    "limit-margin": Key("positive", help="fraction of each range where avoidance pushes"),
    "tool-offset": Key("vector", unit="m", help="unknown tool offset on the real robot"),
}

#: Keys whose vectors have one entry per joint of the robot.
JOINT_VECTORS = ("q0", "link-errors", "joint-offsets")
#: Keys that hold one number for every joint or a list of one per joint.
JOINT_LIMITS = ("qd-max", "qdd-max")


def _number(field: str, value, allowed: str) -> float:
    if isinstance(value, bool):
        raise InputError(field, value, allowed)
    if isinstance(value, str):
        try:
            v = parse_number(field, value)
        except InputError:
            raise InputError(field, value, allowed) from None
    elif isinstance(value, int | float):
        try:
            v = float(value)
        except OverflowError:
            raise InputError(field, value, allowed) from None
    else:
        raise InputError(field, value, allowed)
    if not math.isfinite(v):
        raise InputError(field, value, allowed)
    return v


def check_value(field: str, key: Key, value):
    """Check and normalise one value; ``field`` names it in errors.

    Returns a str (choice, path), float (numbers), int (seed) or a tuple of
    floats (vector). Vector lengths are checked later, once the robot is known
    ([`check_lengths`][afstik.spec.config.check_lengths]).
    """
    allowed = key.allowed()
    if key.kind == "choice":
        if not isinstance(value, str) or value not in key.choices:
            raise InputError(field, value, allowed)
        return value
    if key.kind == "robot":
        ok = isinstance(value, str) and "\x00" not in value and value.strip()
        if not ok or not (
            value in ROBOTS or value in BUNDLED_ROBOTS or value.lower().endswith(".urdf")
            or Path(value).is_file()
        ):  # fmt: skip
            raise InputError(field, value, allowed)
        return value
    if key.kind == "text":
        if not isinstance(value, str) or not value.strip() or "\x00" in value:
            raise InputError(field, value, allowed)
        return value
    if key.kind == "table":
        if not isinstance(value, dict):
            raise InputError(field, value, allowed)
        return {str(k): _number(f"{field}.{k}", v, allowed) for k, v in value.items()}
    if key.kind == "torques":
        if isinstance(value, str) and value.strip() in ("urdf", "off"):
            return value.strip()
        v = check_value(field, Key("vector"), value)
        if any(x <= 0 for x in v):
            raise InputError(field, value, allowed)
        return v
    if key.kind == "path":
        if not isinstance(value, str) or not value.strip() or "\x00" in value:
            raise InputError(field, value, allowed)
        return value
    if key.kind == "seed":
        if isinstance(value, str):
            try:
                value = int(value.strip(), 10)
            except ValueError:
                raise InputError(field, value, allowed) from None
        if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < 2**63:
            raise InputError(field, value, allowed)
        return int(value)
    if key.kind == "count":
        if isinstance(value, str) and value.strip().isdigit():
            value = int(value.strip())
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= 10**6:
            raise InputError(field, value, allowed)
        return int(value)
    if key.kind in ("limits", "gains"):
        if isinstance(value, list | tuple) or (isinstance(value, str) and "," in value):
            v = check_value(field, Key("vector"), value)
            if any(x <= 0 for x in v):
                raise InputError(field, value, allowed)
            return v if len(v) > 1 else v[0]
        v = _number(field, value, allowed)
        if v <= 0:
            raise InputError(field, value, allowed)
        return v
    if key.kind == "range":
        lo_hi = check_value(field, Key("vector"), value)
        if len(lo_hi) != 2 or not 0 < lo_hi[0] < lo_hi[1]:
            raise InputError(field, value, allowed)
        return lo_hi
    if key.kind == "vector":
        items = value
        if isinstance(value, str):
            items = value.split(",")
            if any(not p.strip() for p in items):
                raise InputError(field, value, allowed)
        if not isinstance(items, list | tuple) or not items:
            raise InputError(field, value, allowed)
        try:
            return tuple(_number(field, v, allowed) for v in items)
        except InputError:
            raise InputError(field, value, allowed) from None
    v = _number(field, value, allowed)
    if key.kind == "positive" and v <= 0:
        raise InputError(field, value, allowed)
    if key.kind == "nonneg" and v < 0:
        raise InputError(field, value, allowed)
    return v


def _canonical(key: str) -> str:
    return key.replace("_", "-")


def load_config(path) -> dict:
    """Read and check an experiment file; returns ``{key: value}`` (canonical keys).

    Raises [`ConfigError`][afstik.spec.config.ConfigError] when the file cannot be read or parsed
    and [`InputError`][afstik.errors.InputError] for a bad key or value.
    """
    name = str(path)
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in (".toml", ".json") or "\x00" in name:
        raise InputError("--config", name, "a .toml or .json experiment file")
    text = read_input_text(p, ConfigError(f"{name}: no such file"), ConfigError)
    if not text.strip():  # a run.toml cut to nothing is damage, not "all defaults"
        raise ConfigError(f"{name}: an empty file; allowed: an experiment file with its keys")
    return parse_config(text, name, "json" if suffix == ".json" else "toml")


def parse_config(text: str, name: str = "<config>", fmt: str = "toml") -> dict:
    """Parse and check experiment-file ``text`` (``fmt`` is ``toml`` or ``json``)."""
    try:
        if fmt == "json":
            doc = json.loads(text)
        else:
            doc = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError, RecursionError, ValueError) as exc:
        what = "JSON" if fmt == "json" else "TOML"
        msg = " ".join(str(exc).split())[:200]
        raise ConfigError(f"{name}: not valid {what}: {msg}") from None
    if not isinstance(doc, dict):
        raise InputError(f"{name}: top level", doc, "a table of keys (a JSON object)")
    out: dict = {}
    for raw_key, value in doc.items():
        key = _canonical(str(raw_key))
        if key not in RUN_SCHEMA:
            raise InputError(f"{name}: key {raw_key!r}", value, "keys " + ", ".join(RUN_SCHEMA))
        if key in out:
            raise InputError(f"{name}: {raw_key}", value, "each key once (- and _ are the same)")
        if key == "supervisor":
            out[key] = _supervisor(name, raw_key, value)
            continue
        if key == "scene":
            out[key] = _scene(name, raw_key, value)
            continue
        out[key] = check_value(f"{name}: {raw_key}", RUN_SCHEMA[key], value)
    return out


def _supervisor(name: str, raw_key: str, value):
    """The ``supervisor`` key: a spec file (relative to the experiment file) or a table."""
    from afstik.fuzzy import formats
    from afstik.fuzzy.spec import SupervisorSpec

    if isinstance(value, dict):
        return SupervisorSpec.from_dict(value, where=f"{name}: {raw_key}")
    if not isinstance(value, str) or not value.strip() or "\x00" in value:
        raise InputError(f"{name}: {raw_key}", value, RUN_SCHEMA["supervisor"].allowed())
    p = Path(value)
    if not p.is_absolute() and not name.startswith("<"):
        p = Path(name).parent / p
    return formats.load(p)


def _scene(name: str, raw_key: str, value) -> tuple:
    """The ``scene`` key: a scene file (relative to the experiment file) or obstacle tables,
    as the checked scene's tables ([`scene_tables`][afstik.spec.config.scene_tables])."""
    from afstik.scene.file import read_scene, scene_from_tables

    if isinstance(value, list):
        return scene_tables(scene_from_tables(value, f"{name}: {raw_key}"))
    if not isinstance(value, str) or not value.strip() or "\x00" in value:
        raise InputError(f"{name}: {raw_key}", value, RUN_SCHEMA["scene"].allowed())
    p = Path(value)
    if not p.is_absolute() and not name.startswith("<"):
        p = Path(name).parent / p
    return scene_tables(read_scene(p))


def scene_tables(scene) -> tuple:
    """A [`Scene`][afstik.scene.scene.Scene] as `RunSpec.scene` holds it: one plain table per
    obstacle (``name``, ``shape`` and its keys), written to ``run.toml`` as ``[[scene]]``."""
    return tuple(scene.describe())


def check_lengths(values: dict, sources: dict, n_joints: int | None) -> None:
    """Check the joint vectors against the robot's joint count; ``sources`` names them."""
    if n_joints is None:
        return
    for key in JOINT_VECTORS:
        v = values.get(key)
        if v is not None and len(v) != n_joints:
            allowed = f"{n_joints} numbers, one per joint of the robot"
            raise InputError(sources.get(key, key), list(v), allowed)
    for key in JOINT_LIMITS:
        v = values.get(key)
        if isinstance(v, tuple) and len(v) != n_joints:
            allowed = f"one number > 0, or {n_joints}, one per joint of the robot"
            raise InputError(sources.get(key, key), list(v), allowed)


def robot_joints(robot: str | None) -> int | None:
    """Joint count of a named built-in robot, or None if unknown."""
    if robot in ROBOTS:
        return ROBOTS[robot]().n_joints
    return None
