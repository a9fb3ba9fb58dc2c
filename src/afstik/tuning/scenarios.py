"""Named, seeded scenario sets of ``afstik tune``: ``train``, ``test``, ``ood`` and ``paper``.

``train`` and ``test`` hold random smooth reachable paths (circles and Fay
butterflies with random centre, size, speed and phase; on planar3 also a random
constant ``phi_d``) with random start errors (the IK of ``x_d(0)`` plus a random
joint offset, at rest), in the classes of `CLASSES`, drawn from
`IN_RANGE`:

* ``nominal``: the controller's model is the plant;
* ``uncertainty``: link-length errors up to 5 cm, joint offsets up to 0.03 rad,
  a Jacobian error up to 15 %;
* ``noise``: Gaussian noise of std 0.2 to 2 mm (rad for phi) on the measured x_e
  (the metrics are on the true error, x_d against the plant's x_e without the
  noise; the batch reports the measured error's beside them);
* ``saturation``: joint limits |qd| <= 1 to 3 rad/s and |qdd| <= 2 to 10 rad/s^2;
* ``delay``: a measurement delay of 1 to 8 samples (untuned CIK diverges from 3 on).

``ood`` draws the same classes from `OOD`, outside the training
distribution: 3 to 10 times the training duration, circles up to twice as
fast as the fastest training circle, butterflies larger than the largest,
start offsets up to 3 times larger, and each class's perturbation beyond its
training range (link errors 5 to 10 cm, noise 2 to 6 mm, |qd| <= 0.5 to 1
rad/s, delays of 9 to 16 samples). A third of its paths (every third
scenario, `OOD_FAMILIES`) come from a family training never uses: rose curves
([`Rose`][afstik.paths.planar.Rose], 2 or 3 for ``k``: four or three petals 0.15 to
0.3 m long, one figure in 6 to 12 s); the others are circles and butterflies with
out-of-range parameters.

The sets draw from separate random streams (``SeedSequence([seed, set, robot])``),
every scenario carries its own noise / Jacobian seed from disjoint ranges
(``train``: 10_000 + i, ``test``: 20_000 + i, ``ood``: 30_000 + i), and a
held-out scenario is redrawn until it is apart from every training scenario of
the same seed: [`path_distance`][afstik.tuning.scenarios.path_distance] at least `MIN_PATH_DISTANCE`
and start postures at least `MIN_START_DISTANCE` rad apart
(``tests/tuning/test_tuning_scenarios.py`` checks it for several seeds).
``paper`` holds the paper's experiment for the robot:
``paper-planar2-figure-eight`` or ``paper-planar3-butterfly``, with the
paper's path, start, duration and dt.

Example
-------
>>> sc = scenario_set("train", "planar2", seed=0, quick=True)
>>> sc[0].name, sc[0].cls, sc[0].scenario.duration
('train-nominal-00', 'nominal', 2.0)
>>> [s.name for s in scenario_set("paper", "planar2")]
['paper-planar2-figure-eight']
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from afstik.errors import InputError, check_choice
from afstik.kinematics import ROBOTS, PlanarArm
from afstik.paths.planar import TRAJECTORIES, WithOrientation
from afstik.spec.config import PLANTS
from afstik.studies.batch import Scenario
from afstik.studies.scenarios import planar_ik
from afstik.tuning.spatial_scenarios import classes_for, spatial_set

__all__ = ["TunedScenario", "scenario_set", "CLASSES", "SETS", "available_classes", "SIZES",
           "IN_RANGE", "OOD", "path_distance", "start_distance", "MIN_PATH_DISTANCE",
           "MIN_START_DISTANCE", "check_target", "classes_of", "paper_keys", "FAMILIES",
           "OOD_FAMILIES"]  # fmt: skip

#: Scenario classes of ``train``, ``test`` and ``ood``.
CLASSES = ("nominal", "uncertainty", "noise", "saturation", "delay")
#: Scenario set names.
SETS = ("train", "test", "ood", "paper")
_SET_ID = {"train": 1, "test": 2, "ood": 3}
_SEED_BASE = {"train": 10_000, "test": 20_000, "ood": 30_000}
#: (scenarios per class, duration in s) per set, default and ``quick``; ``ood``
#: durations are the training duration times a draw from ``OOD["duration_factor"]``.
SIZES = {
    ("train", False): (3, 4.0),
    ("test", False): (30, 8.0),
    ("ood", False): (30, 4.0),
    ("train", True): (1, 2.0),
    ("test", True): (1, 4.0),
    ("ood", True): (1, 2.0),
}
#: The draws of ``train`` and ``test`` (lengths m, angles rad, rates rad/s, times s).
IN_RANGE = {
    "duration_factor": (1.0, 1.0),
    "period": (3.0, 10.0),
    "radius": (0.1, 0.35),
    "sx": (0.03, 0.06),
    "sy": (0.04, 0.08),
    "start_offset": (0.02, 0.1),
    "link_error": (0.0, 0.05),
    "joint_offset": (0.0, 0.03),
    "jacobian_error": (0.0, 0.15),
    "noise_std": (2e-4, 2e-3),
    "qd_max": (1.0, 3.0),
    "qdd_max": (2.0, 10.0),
    "delay_steps": (1, 8),
}
#: The draws of ``ood``: every range outside (or beyond the end of) the training one.
OOD = {
    "duration_factor": (3.0, 10.0),
    "period": (1.5, 3.0),
    "radius": (0.1, 0.35),
    "sx": (0.06, 0.09),
    "sy": (0.08, 0.12),
    "start_offset": (0.1, 0.3),
    "link_error": (0.05, 0.1),
    "joint_offset": (0.03, 0.06),
    "jacobian_error": (0.15, 0.3),
    "noise_std": (2e-3, 6e-3),
    "qd_max": (0.5, 1.0),
    "qdd_max": (1.0, 2.0),
    "delay_steps": (9, 16),
    # the rose curves, which only ood draws: petal length (m), k, one figure (s)
    "rose_radius": (0.15, 0.3),
    "rose_petals": (2, 3),
    "rose_period": (6.0, 12.0),
}
#: The path families of ``train`` and ``test`` (alternating) and of ``ood`` (in turn,
#: by scenario index): the rose curve is ``ood``'s alone.
FAMILIES = ("circle", "butterfly")
OOD_FAMILIES = ("circle", "butterfly", "rose")
#: Scale of each path parameter in [`path_distance`][afstik.tuning.scenarios.path_distance] (m,
#: rad/s, rad).
PATH_SCALES = {"cx": 1.0, "cy": 1.0, "radius": 0.25, "omega": 1.5, "phase": 2 * np.pi,
               "sx": 0.03, "sy": 0.04, "phi": 1.0, "petals": 0.5}  # fmt: skip
#: Least [`path_distance`][afstik.tuning.scenarios.path_distance] between a held-out scenario and
#: every training one.
MIN_PATH_DISTANCE = 0.05
#: Least start-posture distance ``max_j |q0_j - q0'_j|`` (rad) to every training scenario.
MIN_START_DISTANCE = 0.01
_PAPER = {"planar2": "paper-planar2-figure-eight", "planar3": "paper-planar3-butterfly"}


@dataclass(frozen=True)
class TunedScenario:
    """A scenario of a set: its ``name``, ``cls`` (class) and batch
    [`Scenario`][afstik.spec.run.RunSpec]."""

    name: str
    cls: str
    scenario: Scenario


def available_classes() -> tuple:
    """The classes this build can simulate (saturation and delay need plant limits)."""
    names = {f.name for f in fields(Scenario)}
    out = []
    for c in CLASSES:
        if c == "saturation" and not {"qd_max", "qdd_max"} <= names:
            continue
        if c == "delay" and "delay_steps" not in names:
            continue
        out.append(c)
    return tuple(out)


def classes_of(robot: str, plant: str = "kinematic") -> tuple:
    """The classes of the sets of ``robot`` on ``plant``."""
    if robot in ("planar2", "planar3"):
        return available_classes()
    return classes_for(plant)


def paper_keys(robot: str, seed: int = 0, quick: bool = False, task: str | None = None,
               plant: str = "kinematic") -> dict:  # fmt: skip
    """Experiment-file keys of the ``paper`` run that differ from a default spec, besides
    robot and method (what ``best_<method>.toml`` must carry to repeat it)."""
    (paper,) = scenario_set("paper", robot, seed, quick, task, plant)
    default = Scenario(robot=robot).to_config()
    return {k: v for k, v in paper.scenario.to_config().items()
            if k not in ("robot", "method") and default.get(k) != v}  # fmt: skip


def path_distance(a: Scenario, b: Scenario) -> float:
    """Distance of two scenarios' paths: inf for other families, else a scaled norm.

    ``sqrt(sum_p ((p_a - p_b) / scale_p)^2)`` over the path's parameters and
    ``phi`` (`PATH_SCALES`; the phase difference wrapped to [-pi, pi]). Two
    families (a circle and a rose, say) are infinitely far apart: ``ood``'s roses
    are apart from every training path, which are circles and butterflies.
    """
    if a.trajectory != b.trajectory:
        return math.inf
    pa, pb = {**a.trajectory_params, "phi": a.phi}, {**b.trajectory_params, "phi": b.phi}
    acc = 0.0
    for k, sc in PATH_SCALES.items():
        if k not in pa:
            continue
        d = float(pa[k]) - float(pb[k])
        if k == "phase":
            d = (d + math.pi) % (2 * math.pi) - math.pi
        acc += (d / sc) ** 2
    return math.sqrt(acc)


def start_distance(a: Scenario, b: Scenario) -> float:
    """``max_j |q0_j(a) - q0_j(b)|`` (rad)."""
    qa = np.asarray(a.q0 if a.q0 is not None else (), dtype=float)
    qb = np.asarray(b.q0 if b.q0 is not None else (), dtype=float)
    return float(np.max(np.abs(qa - qb)))


def _apart(s: Scenario, train: list) -> bool:
    return all(path_distance(s, t) >= MIN_PATH_DISTANCE
               and start_distance(s, t) >= MIN_START_DISTANCE for t in train)  # fmt: skip


def check_target(robot: str, task: str | None = None, plant: str = "kinematic") -> tuple:
    """``(robot, task, plant)`` checked for tuning (one-line errors naming the flag).

    ``robot``: planar2, planar3, panda, ur5 or a ``.urdf`` file; ``task``
    (``position``, the default, or ``pose``) only for a URDF robot; ``plant = "mujoco"``
    only for a URDF robot (the planar sets' model errors need the kinematic plant).
    """
    plant = check_choice("--plant", plant, PLANTS)
    if robot in ("planar2", "planar3"):
        if task is not None:
            raise InputError("--task", task, "only with a URDF robot (panda, ur5, PATH.urdf)")
        if plant != "kinematic":
            raise InputError("--plant", plant, f"kinematic with {robot} (mujoco: panda, ur5, "
                             "PATH.urdf)")  # fmt: skip
        return robot, None, plant
    task = check_choice("--task", task or "position", ("position", "pose"))
    if robot not in ("panda", "ur5") and not (str(robot).endswith(".urdf")
                                               and Path(robot).is_file()):  # fmt: skip
        raise InputError("--robot", robot, "planar2, planar3, panda, ur5 or an existing .urdf file")
    return robot, task, plant


def scenario_set(name: str, robot: str, seed: int = 0, quick: bool = False,
                 task: str | None = None, plant: str = "kinematic") -> list:  # fmt: skip
    """The scenarios of set ``name`` for ``robot`` (planar2, planar3, or a URDF robot:
    [`spatial_set`][afstik.tuning.spatial_scenarios.spatial_set] with ``task`` and ``plant``)."""
    check_choice("set", name, SETS)
    robot, task, plant = check_target(robot, task, plant)
    if robot not in ("planar2", "planar3"):
        return [TunedScenario(*t) for t in spatial_set(name, robot, seed, quick, task, plant)]
    if name == "paper":
        return [TunedScenario(_PAPER[robot], "paper", Scenario(robot=robot, method="cik"))]
    per_class, duration = SIZES[(name, bool(quick))]
    train = []
    if name != "train":
        train = [t.scenario for t in scenario_set("train", robot, seed, quick)]
    ranges = OOD if name == "ood" else IN_RANGE
    robot_id = list(ROBOTS).index(robot)
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), _SET_ID[name], robot_id]))
    out = []
    i = 0
    for cls in available_classes():
        for j in range(per_class):
            # train and test alternate circles and butterflies; ood takes a rose in turn
            family = OOD_FAMILIES[i % 3] if name == "ood" else FAMILIES[j % 2]
            for _ in range(100):
                sc = _draw(rng, robot, cls, duration, _SEED_BASE[name] + i, family, ranges)
                if _apart(sc, train):
                    break
            else:  # pragma: no cover
                raise RuntimeError(f"no {name} scenario apart from train in 100 draws")
            out.append(TunedScenario(f"{name}-{cls}-{j:02d}", cls, sc))
            i += 1
    return out


def _class_draw(rng, cls: str, n: int, noise_seed: int, r: dict) -> tuple:
    """``(uncertainty, plant fields)`` of class ``cls`` drawn from the ranges ``r``."""
    sign = lambda: rng.choice([-1.0, 1.0], n)  # noqa: E731
    if cls == "uncertainty":
        return {
            "link_errors": tuple((rng.uniform(*r["link_error"], n) * sign()).tolist()),
            "joint_offsets": tuple((rng.uniform(*r["joint_offset"], n) * sign()).tolist()),
            "jacobian_error": float(rng.uniform(*r["jacobian_error"])),
            "seed": noise_seed,
        }, {}
    if cls == "noise":
        lo, hi = np.log10(r["noise_std"])
        return {"noise_std": float(10 ** rng.uniform(lo, hi)), "seed": noise_seed}, {}
    if cls == "saturation":
        return None, {"qd_max": float(rng.uniform(*r["qd_max"])),
                      "qdd_max": float(rng.uniform(*r["qdd_max"]))}  # fmt: skip
    if cls == "delay":
        lo, hi = r["delay_steps"]
        return None, {"delay_steps": int(rng.integers(lo, hi + 1))}
    return None, {}


def _draw(rng, robot: str, cls: str, duration: float, noise_seed: int, traj_name: str,
          r: dict) -> Scenario:  # fmt: skip
    """One random reachable scenario of class ``cls`` on a path of family ``traj_name``
    (redrawn until reachable)."""
    nominal = ROBOTS[robot]()
    pose = nominal.task == "pose"
    n = nominal.n_joints
    for _ in range(1000):
        params = _path_params(rng, traj_name, pose, r)
        phi = float(rng.uniform(-0.5, 0.5)) if pose else 0.0
        unc, extra = _class_draw(rng, cls, n, noise_seed, r)
        plant = nominal
        if unc is not None and "link_errors" in unc:
            plant = PlanarArm(np.asarray(nominal.a) + np.asarray(unc["link_errors"]),
                              task=nominal.task)  # fmt: skip
        dur = float(duration * rng.uniform(*r["duration_factor"]))
        traj = TRAJECTORIES[traj_name](**params)
        if pose:
            traj = WithOrientation(traj, phi=phi)
        t = np.linspace(0.0, dur, max(401, int(100 * dur) + 1))
        x, _, _ = traj.evaluate(t)
        if not _inside(plant, x, margin=0.15) or not _inside(nominal, x, margin=0.15):
            continue
        elbow = 1 if rng.uniform() < 0.5 else -1
        q_path = planar_ik(nominal, x[0], elbow)
        q0 = q_path + rng.uniform(*r["start_offset"], n) * rng.choice([-1.0, 1.0], n)
        return Scenario(
            robot=robot,
            method="cik",
            q0=tuple(float(v) for v in q0),
            trajectory=traj_name,
            trajectory_params=params,
            phi=phi,
            duration=dur,
            uncertainty=unc,
            **extra,
        )
    raise RuntimeError(f"no reachable {cls} scenario for {robot} in 1000 draws")  # pragma: no cover


def _path_params(rng, name: str, pose: bool, r: dict) -> dict:
    """Random centre, size, speed and phase of a circle, butterfly or rose (m, rad/s)."""
    ang = rng.uniform(-np.pi, np.pi)
    dist = rng.uniform(0.6, 1.6) if pose else rng.uniform(0.6, 1.4)
    cx, cy = float(dist * np.cos(ang)), float(dist * np.sin(ang))
    if name == "circle":
        return {
            "cx": cx,
            "cy": cy,
            "radius": float(rng.uniform(*r["radius"])),
            "omega": float(2 * np.pi / rng.uniform(*r["period"])),
            "phase": float(rng.uniform(-np.pi, np.pi)),
        }
    if name == "rose":
        lo, hi = r["rose_petals"]
        return {
            "cx": cx,
            "cy": cy,
            "radius": float(rng.uniform(*r["rose_radius"])),
            "petals": int(rng.integers(lo, hi + 1)),
            "omega": float(2 * np.pi / rng.uniform(*r["rose_period"])),
            "phase": float(rng.uniform(-np.pi, np.pi)),
        }
    return {"sx": float(rng.uniform(*r["sx"])), "sy": float(rng.uniform(*r["sy"])),
            "cx": cx, "cy": cy}  # fmt: skip


def _inside(arm, x: np.ndarray, margin: float) -> bool:
    """True when every sample keeps ``margin`` (m) from the workspace's edges."""
    a = np.asarray(arm.a, dtype=float)
    if arm.task == "pose":
        w = x[:, :2] - a[2] * np.column_stack([np.cos(x[:, 2]), np.sin(x[:, 2])])
        a = a[:2]
    else:
        w = x[:, :2]
    r = np.hypot(w[:, 0], w[:, 1])
    return bool(np.all(r >= abs(a[0] - a[1]) + margin) and np.all(r <= a.sum() - margin))
