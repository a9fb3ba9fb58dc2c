"""Per-step cost on URDF robots, side by side in one process: Pinocchio, afstik, pink.

    python benchmarks/panda_step.py [--steps 3000] [--repeat 7] [--methods cik,rrbsi-afstik]

Also run as section 6 of ``benchmarks/run.py``. Needs the ``afstik[robots]``
extra; pink and its QP solver come with the ``bench`` extra (``pin-pink``,
``daqp``) and are reported as "not installed" without them.

For each robot set-up (the default 3-D figure-eight of ``afstik run`` from the
reference posture, dt = 1 ms, joint limits enforced; pose tasks with the
default exact SO(3) orientation error), in microseconds per
step, the best of ``--repeat`` rounds, the rounds interleaved so that load
from other processes does not favour one variant:

* **Pinocchio kinematics**: what one step needs from Pinocchio, x, J and
  Jdot of the task frame (``computeJointJacobiansTimeVariation``,
  ``updateFramePlacement``, ``getFrameJacobian``,
  ``getFrameJacobianTimeVariation``); the reference of the ratios.
* **Pinocchio, the fast step's one call**: ``computeJointJacobiansTimeVariation``
  alone, which is all the compiled step asks of Pinocchio.
* **afstik readable** / **afstik fast**: ``afstik.simulate(..., backend="python"
  | "fast")`` divided by its number of samples (set-up and result included).
* **afstik ..., qp readable** / **qp fast**: the same runs with ``inverse="qp"``, the
  constrained step (on the kinematic plant: the URDF position limits with their
  braking-distance rows and the velocity limits, DAQP included); Panda only. The
  requirement is at most ``QP_GOAL`` (40 us) per step for the fast one, solver
  included; the last lines give it against that goal and over the unconstrained
  fast step.
* **pink**: one step of pink's differential IK on the same path and robot: a
  ``FrameTask`` on the same frame (position cost 1, orientation cost 1 for a
  pose task, else 0) with its target moved to ``x_d(t_k)``, a ``PostureTask``
  towards the reference posture (cost 1e-3), ``solve_ik`` with the named QP
  solver (pink's default configuration and velocity limits), then
  ``configuration.integrate`` and ``update``. pink is a first-order
  (velocity) method; its tracking error is printed beside its time.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from afstik.controllers import make_controller
from afstik.kinematics.urdf import load_robot
from afstik.sim.limits import JointLimits
from afstik.sim.simulator import simulate

N_EVAL = 2000  # kinematics calls per timing
#: The constrained (qp) fast step's budget, seconds per step, solver included.
QP_GOAL = 40e-6
PINK_SOLVER = "daqp"
#: pink's steps on the scene (each costs milliseconds; the rest run ``--steps``).
PINK_SCENE_STEPS = 200


def _scene():
    from afstik.scene import Box, Capsule, Scene, Sphere

    return Scene([
        Sphere("ball", [0.2655, 0.2483, 0.6165], 0.03),
        Capsule("pole", [0.3, -0.3, 0.0], [0.5, -0.2, 0.9], 0.04),
        Box("crate", [0.45, -0.2, 0.35], [0.05, 0.05, 0.1], [0.1, 0.2, 0.3]),
    ])  # fmt: skip


#: Three obstacles on and near the figure-eight (those of benchmarks/scene_rows.py).
SCENE = _scene()


def _best(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def cases():
    """(label, robot, trajectory) of each benchmarked set-up."""
    from afstik.paths.spatial import path_for_robot

    for name, task in (("panda", "position"), ("panda", "pose"), ("ur5", "pose")):
        robot = load_robot(name, task=task)  # pose: the default exact SO(3) error
        traj = path_for_robot(robot, robot.q_ref, "figure-eight")
        yield f"{name} ({', '.join(robot.axes)})", robot, traj


def pink_version() -> str | None:
    """pink's version with the QP solver's, or None if either is missing."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        import pink  # noqa: F401
        import qpsolvers

        if PINK_SOLVER not in qpsolvers.available_solvers:
            return None
        return f"pink {version('pin-pink')}, {PINK_SOLVER} {version(PINK_SOLVER)}"
    except (ImportError, PackageNotFoundError):
        return None


def _pink_runner(robot, traj, steps, dt):
    """A callable running ``steps`` pink steps along ``traj``; and its tracking error."""
    import pinocchio as pin
    from pink import Configuration, solve_ik
    from pink.tasks import FrameTask, PostureTask

    pose = any(a.startswith("r") for a in robot.axes)
    t = np.arange(steps + 1) * dt
    x_d = traj.evaluate(t)[0]
    R0 = robot.placement(robot.q_ref)[1]
    targets = []
    for x in x_d:
        R = robot.rotation(x[3:6]) if pose else R0
        targets.append(pin.SE3(R, np.array(x[:3])))
    err = {"max_after_2s_mm": float("nan")}

    def run():
        conf = Configuration(robot.model, robot.model.createData(), robot.q_ref)
        task = FrameTask(robot.frame, position_cost=1.0, orientation_cost=1.0 if pose else 0.0)
        posture = PostureTask(cost=1e-3)
        posture.set_target(robot.q_ref)
        tasks = [task, posture]
        worst = 0.0
        for k in range(steps + 1):
            task.set_target(targets[k])
            v = solve_ik(conf, tasks, dt, solver=PINK_SOLVER)
            conf.update(conf.integrate(v, dt))
            if k * dt >= 2.0:
                p = conf.get_transform_frame_to_world(robot.frame).translation
                worst = max(worst, float(np.linalg.norm(p - x_d[min(k + 1, steps)][:3])))
        err["max_after_2s_mm"] = worst * 1e3

    return run, err


def _scene_runs(robot, traj, steps, dt, has_pink):
    """The Panda among `SCENE`'s obstacles: afstik's compiled constrained step with their
    distance rows and self-collision, and pink with its barriers on them
    (``make_peer("pink", robot, scene=...)`` in afstik's lean loop, over `PINK_SCENE_STEPS`:
    each of its steps takes milliseconds). ``(variant, callable, steps it runs)``."""
    from afstik.constraints import ConstrainedStep, DistanceLimit
    from afstik.peers import make_peer

    limits = JointLimits.from_robot(robot)

    def afstik_scene():
        lim = DistanceLimit(robot, SCENE, self_collision=True)
        ctrl = make_controller("cik", robot, inverse=ConstrainedStep(extra=[lim]))
        res = simulate(ctrl, traj, robot.q_ref, dt=dt, duration=steps * dt, limits=limits,
                       backend="fast")  # fmt: skip
        assert res.status == "ok" and res.meta["backend"] == "fast", res.reason

    afstik_scene()  # warm-up
    out = [("afstik cik, qp, 3 obstacles + self-collision, fast", afstik_scene, steps + 1)]
    if has_pink:

        def pink_scene():
            peer = make_peer("pink", robot, scene=SCENE)
            simulate(peer, traj, robot.q_ref, dt=dt, duration=PINK_SCENE_STEPS * dt, limits=limits)

        out.append((f"pink + SelfCollisionBarrier, 3 obstacles, {PINK_SOLVER} (lean loop)",
                    pink_scene, PINK_SCENE_STEPS + 1))  # fmt: skip
    return out


def measure(steps: int = 3000, repeat: int = 7, methods=("cik", "rrbsi-afstik")):
    """Per-step costs (s): a list of ``(robot label, variant, seconds per step, note)``.

    Warms up the compiled paths first (compile or load from the numba cache),
    then interleaves every variant round by round and keeps each one's best.
    """
    import pinocchio as pin

    dt = 1e-3
    duration = steps * dt
    has_pink = pink_version() is not None
    rows, timers = [], []  # timers: (row index, callable, divisor)
    notes = {}
    for label, robot, traj in cases():
        model, data, fid = robot.model, robot.model.createData(), robot.frame_id
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        q0 = robot.q_ref.copy()
        qd = 0.1 * np.random.default_rng(0).standard_normal(robot.n_joints)

        def kin(model=model, data=data, fid=fid, lwa=lwa, q0=q0, qd=qd):
            for _ in range(N_EVAL):
                pin.computeJointJacobiansTimeVariation(model, data, q0, qd)
                M = pin.updateFramePlacement(model, data, fid)
                M.translation, M.rotation  # noqa: B018 - read as a user would
                pin.getFrameJacobian(model, data, fid, lwa)
                pin.getFrameJacobianTimeVariation(model, data, fid, lwa)

        def one_call(model=model, data=data, q0=q0, qd=qd):
            for _ in range(N_EVAL):
                pin.computeJointJacobiansTimeVariation(model, data, q0, qd)

        rows.append([label, "Pinocchio kinematics: x, J, Jdot (4 calls)", float("inf")])
        timers.append((len(rows) - 1, kin, N_EVAL))
        rows.append([label, "Pinocchio: the fast step's one call", float("inf")])
        timers.append((len(rows) - 1, one_call, N_EVAL))
        inverses = ("dls", "qp") if label.startswith("panda") else ("dls",)
        for method, inverse in ((m, i) for m in methods for i in inverses):
            for backend in ("python", "fast"):

                def run(method=method, inverse=inverse, robot=robot, traj=traj, backend=backend):
                    ctrl = make_controller(method, robot, inverse=inverse)
                    limits = JointLimits.from_robot(robot)
                    res = simulate(
                        ctrl, traj, robot.q_ref, dt=dt, duration=duration, limits=limits,
                        backend=backend,
                    )  # fmt: skip
                    assert res.status == "ok", res.reason
                    assert res.meta["backend"] == backend

                run()  # warm-up: compile, or load the compiled step from the cache
                name = "readable" if backend == "python" else "fast"
                qp = " qp" if inverse == "qp" else ""
                rows.append([label, f"afstik {method},{qp} {name}", float("inf")])
                timers.append((len(rows) - 1, run, steps + 1))
        if has_pink:
            prun, err = _pink_runner(robot, traj, steps, dt)
            rows.append([label, f"pink: FrameTask + PostureTask, {PINK_SOLVER}", float("inf")])
            notes[len(rows) - 1] = err
            timers.append((len(rows) - 1, prun, steps + 1))
        if robot.axes == ("x", "y", "z") and robot.name == "panda":
            for variant, fn, div in _scene_runs(robot, traj, steps, dt, has_pink):
                rows.append([label, variant, float("inf")])
                timers.append((len(rows) - 1, fn, div))
    for _ in range(repeat):
        for r, fn, div in timers:
            rows[r][2] = min(rows[r][2], _best(fn, 1) / div)
    out = []
    for r, (label, variant, sec) in enumerate(rows):
        note = ""
        if r in notes:
            note = f"max position error after 2 s {notes[r]['max_after_2s_mm']:.3g} mm"
        out.append((label, variant, sec, note))
    return out


def markdown(rows) -> str:
    """The rows of :func:`measure` as a Markdown table, in microseconds per step.

    The ratio column divides by the same robot's "Pinocchio kinematics" row.
    """
    lines = [
        "| robot (task axes) | variant | us per step | x Pinocchio kinematics | note |",
        "|---|---|---|---|---|",
    ]
    ref = {}
    for label, variant, sec, _ in rows:
        if variant.startswith("Pinocchio kinematics"):
            ref[label] = sec
    for label, variant, sec, note in rows:
        ratio = sec / ref[label] if label in ref else float("nan")
        lines.append(f"| {label} | {variant} | {sec * 1e6:.1f} | {ratio:.2f} | {note} |")
    return "\n".join(lines)


def speedups(rows) -> dict:
    """``{(robot, method): readable / fast}`` from the rows of :func:`measure`."""
    t = {(label, variant): sec for label, variant, sec, _ in rows}
    out = {}
    for (label, variant), sec in t.items():
        if variant.endswith(", fast"):
            slow = t.get((label, variant.replace(", fast", ", readable")))
            if slow:
                out[(label, variant[len("afstik ") : -len(", fast")])] = slow / sec
    return out


def qp_lines(rows) -> list[str]:
    """The constrained fast steps (with and without the scene) against `QP_GOAL` and over the
    same method's unconstrained fast step."""
    t = {(label, variant): sec for label, variant, sec, _ in rows}
    out = []
    for (label, variant), sec in t.items():
        if not (variant.startswith("afstik ") and ", qp" in variant and variant.endswith("fast")):
            continue
        method = variant[len("afstik ") :].split(",")[0]
        free = t.get((label, f"afstik {method}, fast"))
        pin = t.get((label, "Pinocchio kinematics: x, J, Jdot (4 calls)"))
        met = "met" if sec <= QP_GOAL else "NOT met"
        what = variant[len("afstik ") : -len(" fast")].rstrip(",")
        out.append(
            f"{label} {what}: constrained fast step {sec * 1e6:.1f} us (goal "
            f"{QP_GOAL * 1e6:.0f} us: {met}), {sec / free:.2f}x the unconstrained fast step, "
            f"{sec / pin:.2f}x Pinocchio's kinematics"
        )
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--methods", default="cik,rrbsi-afstik")
    a = ap.parse_args(argv)
    rows = measure(a.steps, a.repeat, a.methods.split(","))
    import os

    import numba
    import pinocchio

    pk = pink_version() or "pink: not installed (pip install '.[bench]')"
    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    print(
        f"python {platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}, "
        f"pinocchio {pinocchio.__version__}, {pk}; {a.steps} steps, best of {a.repeat} "
        f"interleaved rounds; load average {load} on {os.cpu_count()} cores"
    )
    print()
    print(markdown(rows))
    print()
    for (label, method), s in speedups(rows).items():
        print(f"{label} {method}: fast path {s:.1f}x the readable path")
    for line in qp_lines(rows):
        print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
