"""Named, seeded scenario sets of ``afstik tune``: ``train``, ``test`` and ``paper``.

``train`` and ``test`` hold random smooth reachable paths (circles and Fay
butterflies with random centre, size, speed and phase; on planar3 also a random
constant ``phi_d``) with random start errors (the IK of ``x_d(0)`` plus a random
joint offset, at rest), in the classes of :data:`CLASSES`:

* ``nominal``: the controller's model is the plant;
* ``uncertainty``: link-length errors up to 5 cm, joint offsets up to 0.03 rad,
  a Jacobian error up to 15 %;
* ``noise``: Gaussian noise of std 0.2 to 2 mm (rad for phi) on the measured x_e
  (the metrics are on the measured error, as the batch kernel reports them);
* ``saturation``: joint limits |qd| <= 1 to 3 rad/s and |qdd| <= 2 to 10 rad/s^2;
* ``delay``: a measurement delay of 1 to 8 samples (untuned CIK diverges from 3 on).

The two sets draw from separate random streams (``SeedSequence([seed, set, robot])``),
and every scenario carries its own noise / Jacobian seed from disjoint ranges
(``train``: 10_000 + i, ``test``: 20_000 + i), so no path, seed or start posture
is shared (``tests/tuning/test_scenarios.py`` checks it). ``paper`` holds the
paper's experiment for the robot: ``paper-planar2-figure-eight`` or
``paper-planar3-butterfly``, with the paper's path, start, duration and dt.

Example
-------
>>> sc = scenario_set("train", "planar2", seed=0, quick=True)
>>> sc[0].name, sc[0].cls, sc[0].scenario.duration
('train-nominal-00', 'nominal', 2.0)
>>> [s.name for s in scenario_set("paper", "planar2")]
['paper-planar2-figure-eight']
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from afstik.errors import check_choice
from afstik.kinematics import ROBOTS, PlanarArm
from afstik.paths.planar import TRAJECTORIES, WithOrientation
from afstik.studies.batch import Scenario
from afstik.studies.scenarios import planar_ik

__all__ = ["TunedScenario", "scenario_set", "CLASSES", "SETS", "available_classes", "SIZES"]

#: Scenario classes of ``train`` and ``test``.
CLASSES = ("nominal", "uncertainty", "noise", "saturation", "delay")
#: Scenario set names.
SETS = ("train", "test", "paper")
_SET_ID = {"train": 1, "test": 2}
_SEED_BASE = {"train": 10_000, "test": 20_000}
#: (scenarios per class, duration in s) per set, default and ``quick``.
SIZES = {
    ("train", False): (3, 4.0),
    ("test", False): (4, 8.0),
    ("train", True): (1, 2.0),
    ("test", True): (1, 4.0),
}
_PAPER = {"planar2": "paper-planar2-figure-eight", "planar3": "paper-planar3-butterfly"}


@dataclass(frozen=True)
class TunedScenario:
    """A scenario of a set: its ``name``, ``cls`` (class) and batch :class:`Scenario`."""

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


def scenario_set(name: str, robot: str, seed: int = 0, quick: bool = False) -> list:
    """The scenarios of set ``name`` for ``robot`` (``planar2`` or ``planar3``)."""
    check_choice("set", name, SETS)
    check_choice("robot", robot, ("planar2", "planar3"))
    if name == "paper":
        return [TunedScenario(_PAPER[robot], "paper", Scenario(robot=robot, method="cik"))]
    per_class, duration = SIZES[(name, bool(quick))]
    robot_id = list(ROBOTS).index(robot)
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), _SET_ID[name], robot_id]))
    out = []
    i = 0
    for cls in available_classes():
        for j in range(per_class):
            sc = _draw(rng, robot, cls, duration, _SEED_BASE[name] + i, j)
            out.append(TunedScenario(f"{name}-{cls}-{j:02d}", cls, sc))
            i += 1
    return out


def _draw(rng, robot: str, cls: str, duration: float, noise_seed: int, j: int) -> Scenario:
    """One random reachable scenario of class ``cls`` (redrawn until reachable)."""
    nominal = ROBOTS[robot]()
    pose = nominal.task == "pose"
    for _ in range(1000):
        traj_name = "circle" if j % 2 == 0 else "butterfly"
        params = _path_params(rng, traj_name, pose)
        phi = float(rng.uniform(-0.5, 0.5)) if pose else 0.0
        extra: dict = {}
        unc = None
        plant = nominal
        if cls == "uncertainty":
            n = nominal.n_joints
            unc = {
                "link_errors": tuple(rng.uniform(-0.05, 0.05, n).tolist()),
                "joint_offsets": tuple(rng.uniform(-0.03, 0.03, n).tolist()),
                "jacobian_error": float(rng.uniform(0.0, 0.15)),
                "seed": noise_seed,
            }
            plant = PlanarArm(
                np.asarray(nominal.a) + np.asarray(unc["link_errors"]), task=nominal.task
            )
        elif cls == "noise":
            unc = {"noise_std": float(10 ** rng.uniform(np.log10(2e-4), np.log10(2e-3))),
                   "seed": noise_seed}  # fmt: skip
        elif cls == "saturation":
            extra = {"qd_max": float(rng.uniform(1.0, 3.0)),
                     "qdd_max": float(rng.uniform(2.0, 10.0))}  # fmt: skip
        elif cls == "delay":
            extra = {"delay_steps": int(rng.integers(1, 9))}
        traj = TRAJECTORIES[traj_name](**params)
        if pose:
            traj = WithOrientation(traj, phi=phi)
        t = np.linspace(0.0, duration, 401)
        x, _, _ = traj.evaluate(t)
        if not _inside(plant, x, margin=0.15) or not _inside(nominal, x, margin=0.15):
            continue
        elbow = 1 if rng.uniform() < 0.5 else -1
        q_path = planar_ik(nominal, x[0], elbow)
        n = nominal.n_joints
        q0 = q_path + rng.uniform(0.02, 0.1, n) * rng.choice([-1.0, 1.0], n)
        return Scenario(
            robot=robot,
            method="cik",
            q0=tuple(float(v) for v in q0),
            trajectory=traj_name,
            trajectory_params=params,
            phi=phi,
            duration=duration,
            uncertainty=unc,
            **extra,
        )
    raise RuntimeError(f"no reachable {cls} scenario for {robot} in 1000 draws")  # pragma: no cover


def _path_params(rng, name: str, pose: bool) -> dict:
    """Random centre, size, speed and phase of a circle or butterfly (m, rad/s)."""
    ang = rng.uniform(-np.pi, np.pi)
    dist = rng.uniform(0.6, 1.6) if pose else rng.uniform(0.6, 1.4)
    cx, cy = float(dist * np.cos(ang)), float(dist * np.sin(ang))
    if name == "circle":
        return {
            "cx": cx,
            "cy": cy,
            "radius": float(rng.uniform(0.1, 0.35)),
            "omega": float(2 * np.pi / rng.uniform(3.0, 10.0)),
            "phase": float(rng.uniform(-np.pi, np.pi)),
        }
    return {"sx": float(rng.uniform(0.03, 0.06)), "sy": float(rng.uniform(0.04, 0.08)),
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
