"""afstik's constrained step and the peers (pink, mink) on an obstacle scene, MuJoCo plant.

    python benchmarks/scene_peers.py [--scene examples/scenes/pole.toml] [--duration 4]

The Panda's default figure-eight (the path of ``afstik run --robot panda``) on
the MuJoCo plant (:class:`afstik.plants.mujoco.MujocoPlant`, no payload, 1 ms),
joint limits enforced, every row from ``q_ref``:

* ``cik`` and ``rrbsi-afstik`` with ``inverse = "qp"`` (``build_run``'s
  controller: the run's own limits), with the scene's distance rows
  (:class:`afstik.constraints.DistanceLimit`) and without;
* ``mink`` with its ``CollisionAvoidanceLimit`` on the scene's obstacles and
  without (:class:`afstik.peers.mink_ik.MinkIK`), ``pink`` with its
  ``SelfCollisionBarrier`` on them and without
  (:class:`afstik.peers.pink_ik.PinkIK`).

Per row: tracking error (RMS of the position error norm after the 2 s
transient, mm), the smallest arm-obstacle distance over the run (m, afstik's
robot spheres on the recorded ``q``, :mod:`afstik.scene.distance`; negative
is penetration), the samples with a MuJoCo contact between the arm's own
meshes and an obstacle (:func:`afstik.scene.mujoco.arm_contacts`), and the
controller's CPU time per step (µs, ``time.process_time_ns``: a shared machine
shifts it).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from peers import DT, TRANSIENT, Driver  # noqa: E402

from afstik.constraints import DistanceLimit  # noqa: E402
from afstik.errors import InputError  # noqa: E402
from afstik.kinematics.urdf import load_robot  # noqa: E402
from afstik.paths.spatial import path_for_robot  # noqa: E402
from afstik.peers import make_peer  # noqa: E402
from afstik.plants.mujoco import MujocoPlant  # noqa: E402
from afstik.scene import read_scene  # noqa: E402
from afstik.scene.mujoco import arm_contacts  # noqa: E402
from afstik.sim.limits import JointLimits  # noqa: E402
from afstik.spec.build import build_run  # noqa: E402
from afstik.spec.config import scene_tables  # noqa: E402
from afstik.spec.run import RunSpec  # noqa: E402

ROWS = (("cik", True), ("cik", False), ("rrbsi-afstik", True), ("rrbsi-afstik", False),
        ("mink", True), ("mink", False), ("pink", True), ("pink", False))  # fmt: skip


def controller(method: str, robot, scene):
    """The controller of one row (``scene`` or None)."""
    if method in ("pink", "mink"):
        return make_peer(method, robot, scene=scene)
    tables = None if scene is None else scene_tables(scene)
    spec = RunSpec(robot="panda", plant="mujoco", method=method, inverse="qp", scene=tables)
    return build_run(spec).controller


def min_distance(robot, scene, Q: np.ndarray) -> float:
    """The smallest robot-sphere to obstacle distance (m) over the rows of ``Q`` (rad)."""
    lim = DistanceLimit(robot, scene)
    zero = np.zeros(robot.n_joints)
    for q in Q:
        lim.terms(q, zero)
    return min(lim.min_distance.values())


def run(method: str, robot, scene, with_scene: bool, duration: float) -> dict:
    """One row: ``method`` on the figure-eight, keeping clear of ``scene`` if ``with_scene``."""
    n = int(round(duration / DT))
    x_d, xd_d, xdd_d = path_for_robot(robot, robot.q_ref, "figure-eight").evaluate(
        np.arange(n) * DT
    )
    driver = Driver(controller(method, robot, scene if with_scene else None), x_d, xd_d,
                    xdd_d, DT)  # fmt: skip
    plant, limits = MujocoPlant(robot), JointLimits.from_robot(robot, "enforce")
    plant.reset()
    limits.reset()
    q, qd = limits.clamp(robot.q_ref.copy(), np.zeros(robot.n_joints), 0)
    Q, err, ns = np.empty((n, robot.n_joints)), np.empty(n), 0
    for k in range(n):
        Q[k], err[k] = q, np.linalg.norm(robot.fk(q)[:3] - x_d[k])
        t0 = time.process_time_ns()
        qdd = driver.step(q, qd, k)
        ns += time.process_time_ns() - t0
        q, qd = limits.clamp(*plant.step(q, qd, qdd, DT), k + 1)
    plant.finish(n)
    late = np.arange(n) * DT >= TRANSIENT
    return {"rms_mm": 1e3 * float(np.sqrt(np.mean(err[late] ** 2))),
            "min_distance_m": min_distance(robot, scene, Q),
            "contact_samples": int(np.count_nonzero(arm_contacts(robot, scene, Q))),
            "us_per_step": ns / n / 1e3}  # fmt: skip


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(HERE.parent / "examples" / "scenes" / "pole.toml"))
    ap.add_argument("--duration", type=float, default=4.0)
    args = ap.parse_args(argv)
    robot, scene = load_robot("panda"), read_scene(args.scene)
    print(f"#### Panda figure-eight, MuJoCo plant, {args.duration:g} s, scene "
          f"{Path(args.scene).name} ({', '.join(scene.names)})\n")  # fmt: skip
    print("| method | obstacles | RMS error after 2 s (mm) | min distance (m) "
          "| samples with a MuJoCo contact | CPU per step (µs) |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for method, with_scene in ROWS:
        label = "with" if with_scene else "without"
        try:
            r = run(method, robot, scene, with_scene, args.duration)
        except InputError as e:
            print(f"| {method} | {label} | refused: {e} | | | |")
            continue
        print(f"| {method} | {label} | {r['rms_mm']:.2f} | {r['min_distance_m']:.4f} "
              f"| {r['contact_samples']} | {r['us_per_step']:.0f} |", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
