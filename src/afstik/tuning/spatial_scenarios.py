"""Scenario sets of ``afstik tune`` for spatial arms (panda, ur5, PATH.urdf), either plant.

The sets ``train``, ``test`` and ``ood`` hold placed circles, figure-eights and
butterflies (in turn through the set) in a plane tilted by a random roll and pitch of up to
`IN_RANGE` ``tilt`` rad from the default vertical plane, of random size (a factor on the
default size of the path, `BASE_SIZE`; an arm afstik does not name scales it by its
reach over 1.2 m) and random period (times `PERIOD_FACTOR`). Each path starts where the
task frame is at a *path posture* ``q_p``: the reference posture (``q_ref``; the
[`working_posture`][afstik.kinematics.urdf.working_posture] of an unnamed arm)
plus a random joint offset of up to ``posture`` rad, so the paths lie at
different places in the workspace. The run starts at rest at ``q0 = q_p +``
a start error of ``start_offset`` rad on every joint, with a random sign.

A drawn scenario is kept only when it is reachable, cheaply: the batch's own check
([`check_reachable`][afstik.paths.planar.check_reachable], on the built run) and
[`follow_path`][afstik.paths.spatial.follow_path] from ``q_p`` at 20 ms (no
joint within 2 % of a position limit or over 80 % of a speed limit, no
tracking loss; both on the position task and the kinematic plant); otherwise it is
redrawn.

Classes (`CLASSES`), the kinematic plant:

* ``nominal``: the path at an in-range speed;
* ``start``: the start error of ``start_offset_large`` rad;
* ``speed``: the path at the ``fast_period`` periods;
* ``saturation``: ``|qd| <= qd_max`` rad/s and ``|qdd| <= qdd_max`` rad/s^2 on every joint;
* ``delay``: a measurement delay of ``delay_steps`` samples;
* ``model-error`` (either plant): the controller's model is wrong, as in the planar
  sets' ``uncertainty`` class: joint offsets of ``joint_offset`` rad on every joint
  (random signs), a Jacobian error of ``jacobian_error`` (its own seed) and an unknown
  tool of ``tool_offset`` m in a random direction
  ([`Uncertainty.miscalibrated`][afstik.sim.uncertainty.Uncertainty.miscalibrated]).

The MuJoCo plant (the URDF's torque limits in every class, the plant's default):

* ``nominal``: the model's own friction (``friction_scale = 1``);
* ``payload``: an unknown mass of ``payload`` kg, its centre ``payload_com`` m off
  the flange in a random direction;
* ``friction``: the URDF's damping and friction times ``friction_scale``;
* ``torque-noise``: Gaussian torque noise of std ``torque_noise`` N m on every joint;
* ``torque-limits``: the URDF's effort limits times ``torque_scale``;
* ``delay``: a measurement delay of ``delay_steps`` samples;
* ``model-error``: as on the kinematic plant.

Measurement noise and link-length errors exist for the planar arms only
(``build_run`` refuses them for URDF robots).
``ood`` draws from `OOD`: longer runs, faster paths, larger start errors,
heavier payloads further off the flange, more friction and noise, lower torque
limits, longer delays.

The sets are seeded as the planar ones (``SeedSequence([seed, set, robot])``,
the robot's id a CRC of its name, task and plant), every scenario carries its
own torque-noise / Jacobian-error seed (``train`` 10_000 + i, ``test`` 20_000 + i, ``ood``
30_000 + i), and a held-out scenario is redrawn until it is apart from every
training one: [`path_distance`][afstik.tuning.spatial_scenarios.path_distance]
at least `MIN_PATH_DISTANCE` and start postures at least
`MIN_START_DISTANCE` rad apart. ``paper`` holds the default run of ``afstik run
--robot R`` (its default path and start posture; the task and plant given),
``paper-<robot>-<plant>``, 2 s long with ``quick``.
"""

from __future__ import annotations

import functools
import math
import zlib
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from afstik.errors import AfstikError, InputError, check_choice
from afstik.paths.planar import check_reachable
from afstik.paths.spatial import DEFAULT_PLANE_RPY, follow_path
from afstik.spec.build import MUJOCO_FIELDS, build_run
from afstik.spec.run import RunSpec

__all__ = ["CLASSES", "IN_RANGE", "OOD", "SIZES", "BASE_SIZE", "PATH_SCALES", "MIN_PATH_DISTANCE",
           "MIN_START_DISTANCE", "spatial_set", "classes_for", "path_distance"]  # fmt: skip

#: Classes per plant.
CLASSES = {
    "kinematic": ("nominal", "start", "speed", "saturation", "delay", "model-error"),
    "mujoco": ("nominal", "payload", "friction", "torque-noise", "torque-limits", "delay",
               "model-error"),
}  # fmt: skip
#: (scenarios per class, duration in s) per (set, quick); ``ood`` durations are
#: multiplied by a draw of ``duration_factor``.
SIZES = {
    ("train", False): (2, 4.0),
    ("test", False): (10, 6.0),
    ("ood", False): (10, 4.0),
    ("train", True): (1, 1.0),
    ("test", True): (1, 1.0),
    ("ood", True): (1, 1.0),
}
#: Main size (m) of each path family: that of ``afstik run`` (the butterfly: 0.25 m, not its
#: 0.348 m, which moves the Panda's joints too fast at the ood speeds).
BASE_SIZE = {"circle": 0.1, "figure-eight": 0.2, "butterfly": 0.25}
_FAMILIES = ("circle", "figure-eight", "butterfly")
#: Factor on the drawn period per family: Fay's butterfly is a long curve (12 pi s at
#: its own speed against the 10 s of the others) that moves fast in places, so it is drawn
#: 3 pi times slower.
PERIOD_FACTOR = {"butterfly": 3 * math.pi}
#: The draws of ``train`` and ``test`` (rad, s, kg, m, N m, factors).
IN_RANGE = {
    "duration_factor": (1.0, 1.0),
    "size_factor": (0.5, 1.0),
    "period": (4.0, 10.0),
    "fast_period": (2.5, 4.0),
    "tilt": (-0.3, 0.3),
    "posture": (0.0, 0.15),
    "start_offset": (0.0, 0.05),
    "start_offset_large": (0.05, 0.12),
    "qd_max": (1.0, 2.0),
    "qdd_max": (5.0, 20.0),
    "delay_steps": (1, 4),
    "payload": (0.0, 3.0),
    "payload_com": (0.0, 0.1),
    "friction_scale": (1.5, 4.0),
    "torque_noise": (0.05, 0.5),
    "torque_scale": (0.3, 1.0),
    "joint_offset": (0.0, 0.03),
    "jacobian_error": (0.0, 0.15),
    "tool_offset": (0.0, 0.03),
}
#: The draws of ``ood``: beyond the end of each training range.
OOD = {
    "duration_factor": (1.5, 3.0),
    "size_factor": (1.0, 1.3),
    "period": (3.0, 4.0),
    "fast_period": (2.0, 2.5),
    "tilt": (-0.3, 0.3),
    "posture": (0.0, 0.15),
    "start_offset": (0.05, 0.1),
    "start_offset_large": (0.12, 0.2),
    "qd_max": (0.6, 1.0),
    "qdd_max": (2.0, 5.0),
    "delay_steps": (5, 8),
    "payload": (3.0, 5.0),
    "payload_com": (0.1, 0.2),
    "friction_scale": (4.0, 8.0),
    "torque_noise": (0.5, 2.0),
    "torque_scale": (0.15, 0.3),
    "joint_offset": (0.03, 0.06),
    "jacobian_error": (0.15, 0.3),
    "tool_offset": (0.03, 0.06),
}
#: Scale of each path field in `path_distance` (m, rad, s).
PATH_SCALES = {"plane_origin": 0.05, "plane_rpy": 0.3, "size": 0.05, "period": 2.0}
#: Least `path_distance` between a held-out scenario and every training one.
MIN_PATH_DISTANCE = 0.05
#: Least start-posture distance ``max_j |q0_j - q0'_j|`` (rad) to every training scenario.
MIN_START_DISTANCE = 0.01
_SET_ID = {"train": 1, "test": 2, "ood": 3}
_SEED_BASE = {"train": 10_000, "test": 20_000, "ood": 30_000}


def classes_for(plant: str) -> tuple:
    """The classes of the sets on ``plant`` (``kinematic`` or ``mujoco``)."""
    return CLASSES[check_choice("plant", plant, tuple(CLASSES))]


def path_distance(a: RunSpec, b: RunSpec) -> float:
    """inf for other path families; else ``sqrt(sum_f (|f_a - f_b| / scale_f)^2)`` over
    `PATH_SCALES` (vector fields by their Euclidean norm)."""
    if a.trajectory != b.trajectory:
        return math.inf
    acc = 0.0
    for k, sc in PATH_SCALES.items():
        d = np.asarray(getattr(a, k), dtype=float) - np.asarray(getattr(b, k), dtype=float)
        acc += float(np.sum(d**2)) / sc**2
    return math.sqrt(acc)


def _start_distance(a: RunSpec, b: RunSpec) -> float:
    return float(np.max(np.abs(np.asarray(a.q0) - np.asarray(b.q0))))


def _apart(s: RunSpec, train: list) -> bool:
    return all(path_distance(s, t) >= MIN_PATH_DISTANCE
               and _start_distance(s, t) >= MIN_START_DISTANCE for t in train)  # fmt: skip


def _robot_id(robot: str, task: str, plant: str) -> int:
    name = robot if robot in ("panda", "ur5") else Path(robot).name
    return zlib.crc32(f"{name}|{task}|{plant}".encode())


@functools.lru_cache(maxsize=8)
def _arm(robot: str, task: str) -> tuple:
    """``(URDFRobot, reference posture, size scale)`` of ``robot``."""
    from afstik.kinematics.urdf import BUNDLED, load_robot, working_posture
    from afstik.paths.spatial import fit_default_path

    arm = load_robot(robot, task=task)
    if robot in BUNDLED:
        return arm, arm.q_ref.copy(), 1.0
    q = working_posture(arm)
    return arm, q, fit_default_path(arm, q, "circle").reach / 1.2


@functools.lru_cache(maxsize=8)
def _effort(robot: str) -> tuple:
    """The URDF's effort limits (N m) of ``robot``, as the MuJoCo plant reads them."""
    from afstik.plants.mujoco import MujocoPlant

    arm, _, _ = _arm(robot, "position")
    return tuple(float(v) for v in MujocoPlant(arm).effort_limit)


def spatial_set(name: str, robot: str, seed: int = 0, quick: bool = False,
                task: str | None = None, plant: str = "kinematic") -> list:  # fmt: skip
    """``(name, class, RunSpec)`` of every scenario of set ``name`` for a URDF ``robot``
    (module docstring; [`scenario_set`][afstik.tuning.scenarios.scenario_set] wraps them)."""
    task = task or "position"
    classes = classes_for(plant)
    if name == "paper":
        sc = RunSpec(robot=robot, method="cik", task=task, plant=plant,
                     duration=2.0 if quick else None)  # fmt: skip
        short = robot if robot in ("panda", "ur5") else Path(robot).stem
        return [(f"paper-{short}-{plant}", "paper", sc)]
    per_class, duration = SIZES[(name, bool(quick))]
    train = []
    if name != "train":
        train = [t[2] for t in spatial_set("train", robot, seed, quick, task, plant)]
    ranges = OOD if name == "ood" else IN_RANGE
    ss = np.random.SeedSequence([int(seed), _SET_ID[name], _robot_id(robot, task, plant)])
    rng = np.random.default_rng(ss)
    out = []
    i = 0
    for cls in classes:
        for j in range(per_class):
            for _ in range(100):
                sc = _draw(rng, robot, task, plant, cls, duration, _SEED_BASE[name] + i, i,
                           ranges)  # fmt: skip
                if _apart(sc, train):
                    break
            else:  # pragma: no cover
                raise RuntimeError(f"no {name} scenario apart from train in 100 draws")
            out.append((f"{name}-{cls}-{j:02d}", cls, sc))
            i += 1
    return out


def _class_fields(rng, robot: str, cls: str, n: int, noise_seed: int, r: dict) -> dict:
    """The RunSpec fields of class ``cls`` drawn from the ranges ``r``."""
    u = lambda k: float(rng.uniform(*r[k]))  # noqa: E731
    if cls == "saturation":
        return {"qd_max": u("qd_max"), "qdd_max": u("qdd_max")}
    if cls == "delay":
        lo, hi = r["delay_steps"]
        return {"delay_steps": int(rng.integers(lo, hi + 1))}
    if cls == "payload":
        d = rng.normal(size=3)
        com = d / np.linalg.norm(d) * u("payload_com")
        return {"payload": u("payload"), "payload_com": tuple(float(v) for v in com)}
    if cls == "friction":
        return {"friction_scale": u("friction_scale")}
    if cls == "torque-noise":
        return {"torque_noise": u("torque_noise"), "uncertainty": {"seed": noise_seed}}
    if cls == "torque-limits":
        s = u("torque_scale")
        return {"torque_limits": tuple(s * v for v in _effort(robot))}
    if cls == "model-error":
        off = rng.uniform(*r["joint_offset"], n) * rng.choice([-1.0, 1.0], n)
        d = rng.normal(size=3)
        tool = d / np.linalg.norm(d) * u("tool_offset")
        unc = {"joint_offsets": tuple(float(v) for v in off),
               "jacobian_error": u("jacobian_error"), "seed": noise_seed}  # fmt: skip
        return {"tool_offset": tuple(float(v) for v in tool), "uncertainty": unc}
    return {}


def _draw(rng, robot: str, task: str, plant: str, cls: str, duration: float, noise_seed: int,
          i: int, r: dict) -> RunSpec:  # fmt: skip
    """One random reachable scenario of class ``cls``, the ``i``-th of its set (its path
    family in turn; redrawn until reachable)."""
    arm, q_ref, scale = _arm(robot, task)
    n = arm.n_joints
    family = _FAMILIES[i % 3]
    for _ in range(200):
        q_p = np.clip(q_ref + rng.uniform(-1, 1, n) * rng.uniform(*r["posture"]),
                      arm.lower, arm.upper)  # fmt: skip
        off = "start_offset_large" if cls == "start" else "start_offset"
        q0 = q_p + rng.uniform(*r[off], n) * rng.choice([-1.0, 1.0], n)
        period = float(rng.uniform(*r["fast_period" if cls == "speed" else "period"]))
        period *= PERIOD_FACTOR.get(family, 1.0)
        rpy = np.asarray(DEFAULT_PLANE_RPY) + np.array([*rng.uniform(*r["tilt"], 2), 0.0])
        size = float(BASE_SIZE[family] * scale * rng.uniform(*r["size_factor"]))
        dur = float(duration * rng.uniform(*r["duration_factor"]))
        extra = _class_fields(rng, robot, cls, n, noise_seed, r)
        if np.any(q0 < arm.lower) or np.any(q0 > arm.upper):
            continue
        origin = _centre(arm, q_p, family, rpy, size, period)
        sc = RunSpec(robot=robot, method="cik", task=task, plant=plant,
                     q0=tuple(float(v) for v in q0), trajectory=family,
                     plane_origin=tuple(float(v) for v in origin),
                     plane_rpy=tuple(float(v) for v in rpy), size=size, period=period,
                     duration=dur, **extra)  # fmt: skip
        if _reachable(sc, q_p):
            return sc
    raise RuntimeError(f"no reachable {cls} scenario for {robot} in 200 draws")  # pragma: no cover


def _centre(arm, q_p, family: str, rpy, size: float, period: float) -> np.ndarray:
    """The plane origin (m) of the path that starts where ``arm``'s frame is at ``q_p``."""
    from afstik.paths.spatial import make_path3d

    p0, _ = arm.placement(q_p)
    path = make_path3d(family, p0, rpy=rpy, size=size, period=period)
    return np.asarray(path.origin, dtype=float)  # type: ignore[attr-defined]  # a PlacedPath


def _reachable(sc: RunSpec, q_p) -> bool:
    """The batch's reachability check and a 20 ms `follow_path` from ``q_p`` both pass.

    On the kinematic plant and the position task: the path and the arm are the same
    on either plant, and a pose task holds the start orientation (of ``q0``, not ``q_p``).
    """
    bare: dict[str, Any] = dict.fromkeys(MUJOCO_FIELDS)
    kin = replace(sc, plant="kinematic", task="position", uncertainty=None, **bare)
    try:
        b = build_run(kin)
        t = np.arange(b.n_samples) * sc.dt
        check_reachable(b.plant or b.kinematics, b.trajectory, t)
    except (AfstikError, InputError):
        return False
    coarse = np.arange(0.0, b.duration + 1e-9, 0.02)
    return follow_path(b.kinematics, q_p, b.trajectory, coarse) is None
