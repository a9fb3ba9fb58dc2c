"""What the constrained step (``inverse="qp"``) costs and what it buys, in one process.

    python benchmarks/constraints.py [--duration 4] [--payloads 0,1,3] [--steps 500]
                                     [--repeat 5] [--planar-qdd-max 2] [--only cost|table]

Writes ``benchmarks/results/constraints.md`` and ``constraints.json``. Needs
``pip install ".[robots,mujoco,qp,bench]"`` (pink for its rows).

1. **Step cost** on the Panda (position task x, y, z; dt = 1 ms): the states of a
   ``qp`` run of the default figure-eight on the MuJoCo plant (payload 0 kg, URDF
   joint, velocity and effort limits) are recorded; then, over the same states,
   interleaved round by round and best of ``--repeat`` (wall time per step):
   * afstik's unconstrained step: ``controller.step`` with DLS (CIK);
   * afstik's constrained step: the same with ``inverse="qp"`` and the run's
     limits (position with braking distance, velocity, torque on the nominal
     model), DAQP included;
   * afstik's compiled constrained step (``afstik.fast.qp_step``, what ``simulate``
     runs with ``backend="auto"``): the median over the samples of a compiled run on
     the same plant of its ``solve_time_s`` per sample (Pinocchio's ``crba`` and
     ``nonLinearEffects``, the control law, the rows, DAQP; not the kinematics, RNEA
     or ``mj_step``), best of the rounds;
   * pink's step: ``configuration.update(q)`` and ``solve_ik`` (``FrameTask`` on the
     same frame, position cost 1, orientation 0, ``PostureTask`` cost 1e-3; pink's
     configuration, velocity and acceleration limits; solver daqp).
   Ratios: each over the unconstrained step and over pink's.
2. **Panda on MuJoCo, figure-eight, 0/1/3 kg** (joint limits enforced by clamping,
   URDF torque limits), every method, clip-then-track (``dls``: the plant clips
   the torques, the loop clamps the joints) against ``qp``: max and RMS position
   error after 2 s (mm), torque clips, joint-limit clamps and the largest position
   violation, the largest commanded torque, CPU time per step (process time of
   the whole ``simulate`` call over its samples), the status; and pink on the same
   plant (``benchmarks/peers.py``'s driver) as the velocity-level peer.
3. **planar2, tight --qdd-max** (kinematic plant, the paper's figure-eight from
   q0 = (0, 0.9 pi), 10 s): clip (the plant saturates ``qdd``) against ``qp``,
   every method: max error and RMS after 2 s (mm), IAE, qdd saturations,
   CPU per step (both on the readable loop).
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "src"))
sys.path.insert(0, str(HERE))

from afstik.controllers import METHODS, make_controller  # noqa: E402
from afstik.kinematics.urdf import load_robot  # noqa: E402
from afstik.paths.spatial import path_for_robot  # noqa: E402
from afstik.sim.actuators import ActuatorLimits  # noqa: E402
from afstik.sim.limits import JointLimits  # noqa: E402
from afstik.sim.simulator import simulate  # noqa: E402

DT = 1e-3
TRANSIENT = 2.0
#: pink's acceleration limit for the cost row (rad/s^2): the braking deceleration afstik assumes.
PINK_QDD_MAX = 10.0


def _best(fn, repeat):
    return min(_timed(fn) for _ in range(repeat))


def _timed(fn):
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def step_cost(steps: int, repeat: int) -> dict:
    """Section 1: seconds per step of the three variants over the same recorded states."""
    from afstik.plants.mujoco import MujocoPlant

    robot = load_robot("panda")
    traj = path_for_robot(robot, robot.q_ref, "figure-eight")
    limits = JointLimits.from_robot(robot)
    plant = MujocoPlant(robot)
    res = simulate(
        make_controller("cik", robot, inverse="qp"), traj, robot.q_ref, dt=DT,
        duration=steps * DT, plant=plant, limits=limits,
    )  # fmt: skip
    Q, QD = res.q, res.qd
    x_d, xd_d, xdd_d = traj.evaluate(res.t)
    free = make_controller("cik", robot)
    qp = make_controller("cik", robot, inverse="qp")
    qp.inverse.prepare_run(robot.n_joints, joint_limits=limits, plant=plant)

    def run(ctrl):
        def go():
            for k in range(len(Q)):
                ctrl.step(Q[k], QD[k], x_d[k], xd_d[k], xdd_d[k], DT)

        return go

    variants = {"afstik unconstrained (DLS)": run(free), "afstik qp": run(qp)}
    compiled = float("inf")
    pink = _pink_cost(robot, Q, x_d)
    if pink is not None:
        variants["pink (config., velocity, acceleration limits)"] = pink
    best = {k: float("inf") for k in variants}
    for _ in range(repeat):  # interleaved: load from other processes hits every variant
        for k, fn in variants.items():
            best[k] = min(best[k], _timed(fn))
        compiled = min(compiled, _compiled_step(robot, traj, limits, steps))
    per = {k: v / len(Q) for k, v in best.items()}
    per["afstik qp, compiled (median per sample of a fast run)"] = compiled
    held = res.constraints["held_steps"]
    return {"states": len(Q), "held_states": held, "seconds_per_step": per}


def _compiled_step(robot, traj, limits, steps):
    """Median seconds per sample of the compiled constrained step over one fast MuJoCo run."""
    from afstik.plants.mujoco import MujocoPlant

    ctrl = make_controller("cik", robot, inverse="qp")
    res = simulate(
        ctrl, traj, robot.q_ref, dt=DT, duration=steps * DT, plant=MujocoPlant(robot),
        limits=limits, backend="fast",
    )  # fmt: skip
    assert res.meta["backend"] == "fast"
    return float(np.median(ctrl.inverse._times))


def _pink_cost(robot, Q, x_d):
    try:
        import pink
        from pink.limits import AccelerationLimit, ConfigurationLimit, VelocityLimit
    except ImportError:
        return None
    model = robot.model
    conf = pink.Configuration(model, model.createData(), robot.q_ref.copy())
    frame = pink.tasks.FrameTask(robot.frame, position_cost=1.0, orientation_cost=0.0)
    posture = pink.tasks.PostureTask(cost=1e-3)
    posture.set_target(robot.q_ref.copy())
    target = conf.get_transform_frame_to_world(robot.frame).copy()
    lims = [
        ConfigurationLimit(model),
        VelocityLimit(model),
        AccelerationLimit(model, np.full(model.nv, PINK_QDD_MAX)),
    ]

    def go():
        for k in range(len(Q)):
            conf.update(Q[k])
            target.translation = x_d[k]
            frame.set_target(target)
            pink.solve_ik(conf, [frame, posture], DT, solver="daqp", limits=lims)

    return go


def _panda_row(method, inverse, payload, duration, robot, traj):
    from afstik.plants.mujoco import MujocoPlant

    plant = MujocoPlant(robot, payload=payload)
    ctrl = make_controller(method, robot, inverse=inverse)
    t0 = time.process_time()
    res = simulate(
        ctrl, traj, robot.q_ref, dt=DT, duration=duration, plant=plant,
        limits=JointLimits.from_robot(robot),
    )  # fmt: skip
    cpu = time.process_time() - t0
    late = res.t >= TRANSIENT
    err = np.linalg.norm(res.e[:, :3], axis=1)[late]
    c = res.constraints
    return {
        "method": method,
        "step": "qp" if inverse == "qp" else "clip",
        "payload_kg": payload,
        "max_pos_err_mm": float(err.max() * 1e3) if err.size else float("nan"),
        "rms_pos_err_mm": float(np.sqrt(np.mean(err**2)) * 1e3) if err.size else float("nan"),
        "torque_clips": int(res.torque["torque_clips"]),
        "joint_clamps": int(res.joint_limits["clamps"]),
        "max_position_violation_rad": float(res.joint_limits["max_position_violation"]),
        "max_commanded_tau_Nm": float(max(res.torque["max_abs_tau_commanded"])),
        "cpu_us_per_step": cpu / res.n_samples * 1e6,
        "solver_failures": c.get("solver_failures"),
        "held_steps": c.get("held_steps"),
        "status": res.status,
    }


def panda_table(payloads, duration, methods) -> list:
    """Section 2 rows (and pink's from benchmarks/peers.py)."""
    robot = load_robot("panda")
    traj = path_for_robot(robot, robot.q_ref, "figure-eight")
    rows = []
    for payload in payloads:
        for method in methods:
            for inverse in ("dls", "qp"):
                r = _panda_row(method, inverse, payload, duration, robot, traj)
                rows.append(r)
                print(_line(r), flush=True)
        try:
            import peers

            t0 = time.process_time()
            p = peers.run("pink", payload, duration, robot)
            cpu = time.process_time() - t0
            rows.append({
                "method": "pink", "step": "velocity IK + joint layer", "payload_kg": payload,
                "max_pos_err_mm": p["max_pos_err_mm"], "rms_pos_err_mm": p["rms_pos_err_mm"],
                "torque_clips": p["torque_clips"], "joint_clamps": None,
                "max_position_violation_rad": None,
                "max_commanded_tau_Nm": p["max_commanded_tau_Nm"],
                "cpu_us_per_step": cpu / round(duration / DT) * 1e6,
                "solver_failures": None, "held_steps": None, "status": "ok",
            })  # fmt: skip
            print(_line(rows[-1]), flush=True)
        except ImportError:
            pass
    return rows


def _line(r):
    return (
        f"{r['method']:>13} {r['step']:>5} {r['payload_kg']:g} kg: max {r['max_pos_err_mm']:.3g} "
        f"mm, rms {r['rms_pos_err_mm']:.3g} mm, clips {r['torque_clips']}, clamps "
        f"{r['joint_clamps']}, {r['cpu_us_per_step']:.0f} us/step, {r['status']}"
    )


def planar_table(qdd_max: float, duration: float, methods) -> list:
    """Section 3 rows."""
    from afstik.studies.experiments import EXPERIMENTS

    exp = EXPERIMENTS["planar2"]
    rows = []
    for method in methods:
        for inverse in ("dls", "qp"):
            act = ActuatorLimits.from_values(qdd_max=qdd_max, n_joints=2)
            ctrl = make_controller(method, exp.kinematics(), inverse=inverse)
            t0 = time.process_time()
            res = simulate(
                ctrl, exp.path(), exp.q0, dt=DT, duration=duration, actuators=act,
                backend="python",
            )  # fmt: skip
            cpu = time.process_time() - t0
            late = res.t >= TRANSIENT
            err = np.linalg.norm(res.e, axis=1)
            m = res.metrics()
            rows.append({
                "method": method, "step": "qp" if inverse == "qp" else "clip",
                "qdd_max": qdd_max,
                "max_err_mm": float(err.max() * 1e3),
                "max_err_after_2s_mm": float(err[late].max() * 1e3),
                "rms_after_2s_mm": float(np.sqrt(np.mean(err[late] ** 2)) * 1e3),
                "IAE_mm_s": float(sum(m["IAE"].values()) * 1e3),
                "qdd_saturations": int(sum(res.actuators["qdd_saturations"].values())),
                "cpu_us_per_step": cpu / res.n_samples * 1e6,
                "status": res.status,
            })  # fmt: skip
            r = rows[-1]
            print(
                f"planar2 {method:>13} {r['step']:>4}: max {r['max_err_mm']:.3g} mm, after 2 s "
                f"{r['max_err_after_2s_mm']:.3g} mm, sat {r['qdd_saturations']}, {r['status']}",
                flush=True,
            )
    return rows


def markdown(doc) -> str:
    out = []
    cost = doc.get("cost")
    if cost:
        per = cost["seconds_per_step"]
        ref = per["afstik unconstrained (DLS)"]
        pink = next((v for k, v in per.items() if k.startswith("pink")), None)
        out += [
            f"#### One Panda step (position task), over {cost['states']} recorded states of a "
            f"qp run on MuJoCo ({cost['held_states']} with an active limit)",
            "",
            "| step | µs per step | over unconstrained | over pink |",
            "|---|---|---|---|",
        ]
        for k, v in per.items():
            over_pink = f"{v / pink:.2f}" if pink else "n/a"
            out.append(f"| {k} | {v * 1e6:.0f} | {v / ref:.2f} | {over_pink} |")
        out.append("")
    if doc.get("panda"):
        out += [
            f"#### Panda figure-eight on MuJoCo ({doc['duration']:g} s, errors after "
            f"{TRANSIENT:g} s): clip-then-track against qp",
            "",
            "| method | step | payload (kg) | max pos. error (mm) | RMS (mm) | torque clips | "
            "joint clamps | max violation (rad) | max commanded torque (N m) | CPU (µs/step) "
            "| status |",
            "|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for r in doc["panda"]:
            viol = r["max_position_violation_rad"]
            out.append(
                f"| {r['method']} | {r['step']} | {r['payload_kg']:g} | "
                f"{r['max_pos_err_mm']:.3g} | {r['rms_pos_err_mm']:.3g} | {r['torque_clips']} | "
                f"{'n/a' if r['joint_clamps'] is None else r['joint_clamps']} | "
                f"{'n/a' if viol is None else f'{viol:.2g}'} | "
                f"{r['max_commanded_tau_Nm']:.4g} | {r['cpu_us_per_step']:.0f} | {r['status']} |"
            )
        out.append("")
    if doc.get("planar"):
        q = doc["planar"][0]["qdd_max"]
        out += [
            f"#### planar2 figure-eight, qdd_max = {q:g} rad/s^2 ({doc['planar_duration']:g} s)",
            "",
            "| method | step | max error (mm) | max after 2 s (mm) | RMS after 2 s (mm) | "
            "IAE (mm s) | qdd saturations | CPU (µs/step) | status |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for r in doc["planar"]:
            out.append(
                f"| {r['method']} | {r['step']} | {r['max_err_mm']:.3g} | "
                f"{r['max_err_after_2s_mm']:.3g} | {r['rms_after_2s_mm']:.3g} | "
                f"{r['IAE_mm_s']:.3g} | {r['qdd_saturations']} | {r['cpu_us_per_step']:.0f} | "
                f"{r['status']} |"
            )
        out.append("")
    return "\n".join(out)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=4.0, help="Panda runs, s (default 4)")
    p.add_argument("--payloads", default="0,1,3", help="kg (default 0,1,3)")
    p.add_argument("--methods", default=",".join(METHODS), help="methods (default all five)")
    p.add_argument("--steps", type=int, default=500, help="recorded states timed (default 500)")
    p.add_argument("--repeat", type=int, default=5, help="timing rounds (default 5)")
    p.add_argument("--planar-qdd-max", type=float, default=2.0, help="rad/s^2 (default 2)")
    p.add_argument("--planar-duration", type=float, default=10.0, help="s (default 10)")
    p.add_argument("--only", choices=("cost", "table"), help="one part only")
    p.add_argument("--out", default=str(HERE / "results"), help="folder of the results")
    a = p.parse_args()
    methods = a.methods.split(",")
    doc: dict = {
        "generated": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "command": ("python benchmarks/constraints.py " + " ".join(sys.argv[1:])).strip(),
        "machine": platform.platform(),
        "python": platform.python_version(),
        "duration": a.duration,
        "planar_duration": a.planar_duration,
    }
    if a.only != "table":
        doc["cost"] = step_cost(a.steps, a.repeat)
        print(markdown({"cost": doc["cost"]}), flush=True)
    if a.only != "cost":
        doc["panda"] = panda_table([float(v) for v in a.payloads.split(",")], a.duration, methods)
        doc["planar"] = planar_table(a.planar_qdd_max, a.planar_duration, methods)
    from importlib.metadata import version

    doc["versions"] = {k: version(k) for k in ("mujoco", "pin", "daqp")}
    md = markdown(doc)
    print(md)
    out = Path(a.out)
    from afstik.io import write_json, write_text

    write_text(out / "constraints.md", md)
    write_json(out / "constraints.json", doc)


if __name__ == "__main__":
    main()
