"""The Panda's 3-D figure-eight on the MuJoCo plant, with unmodelled payloads.

    python benchmarks/dynamics.py [--duration 10] [--payloads 0,1,3] [--frame PNG]
    python benchmarks/dynamics.py --hand-check
    python benchmarks/dynamics.py --step-cost [--steps 3000] [--repeat 7]

For each payload (kg, at the hand's task frame, unknown to the controller and
to the torque layer) and each method, one run of ``afstik run --robot panda
--plant mujoco --payload KG`` (the default path from the reference posture,
dt = 1 ms, URDF joint damping and friction, URDF effort limits, joint limits
enforced). Reported per run: max and RMS position error after the first 2 s
(mm), the peak |tau| as a fraction of its joint's limit, the number of torque
clips, and the CPU time per control step (noisy: compare rows, not machines).

Writes ``benchmarks/results/dynamics.md`` and ``dynamics.json``; ``--frame``
also renders the last frame of the RRBSI-AFSTIK run with the largest payload
(the picture in docs/dynamics.md). Needs the
``afstik[robots,mujoco]`` extras. Other drivers of the same plant (for
example peer IK libraries) can add rows with :func:`row_from_result`.

``--step-cost`` measures, side by side in one process (rounds interleaved,
best of ``--repeat``), the cost of one control step of the Panda on
the MuJoCo plant (the default figure-eight, 1 kg payload, URDF effort limits,
joint limits enforced) with the readable and the compiled loop
(``simulate(..., backend="python" | "fast")`` divided by its samples, set-up
and result included), against the calls a step cannot avoid, each timed
alone at one state (CPU time of the process: on a loaded machine it follows
the work better than wall time): ``mj_step``, Pinocchio's ``rnea`` and Pinocchio's
kinematics (x, J and Jdot of the task frame:
``computeJointJacobiansTimeVariation``, ``updateFramePlacement``,
``getFrameJacobian``, ``getFrameJacobianTimeVariation``); and the compiled
controller step for users' own loops (``make_controller(...,
backend="fast").step``) against the readable ``Controller.step`` and
Pinocchio's kinematics. Writes ``benchmarks/results/mujoco_step.md`` and
``.json``.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "src"))

from afstik.controllers import make_controller  # noqa: E402
from afstik.kinematics.urdf import load_robot  # noqa: E402
from afstik.paths.spatial import path_for_robot  # noqa: E402
from afstik.plants.mujoco import MujocoPlant  # noqa: E402
from afstik.sim.limits import JointLimits  # noqa: E402
from afstik.sim.simulator import simulate  # noqa: E402

#: (label, method, gains) of the afstik rows.
METHODS = (
    ("cik", "cik", {}),
    ("cik kp=1e4 kd=200", "cik", {"kp": 1e4, "kd": 200.0}),
    ("csosm-aik", "csosm-aik", {}),
    ("rrbsi-afstik", "rrbsi-afstik", {}),
)
TRANSIENT = 2.0  # s


def row_from_result(label: str, payload: float, res, cpu_per_step: float) -> dict:
    """One table row from a run on the MuJoCo plant (a ``SimulationResult``)."""
    idx = [res.axes.index(a) for a in ("x", "y", "z")]
    late = res.t >= TRANSIENT
    err = np.linalg.norm(res.e[late][:, idx], axis=1)
    lim = np.array([np.inf if v is None else v for v in res.torque["torque_limits"]])
    peak = np.array(res.torque["max_abs_tau"])
    j = int(np.argmax(peak / lim))
    return {
        "method": label,
        "payload_kg": payload,
        "status": res.status,
        "max_pos_err_mm": float(err.max() * 1e3),
        "rms_pos_err_mm": float(np.sqrt(np.mean(err**2)) * 1e3),
        "peak_tau_Nm": float(peak[j]),
        "peak_tau_joint": j + 1,
        "peak_tau_of_limit": float(peak[j] / lim[j]),
        "max_commanded_tau_Nm": float(max(res.torque["max_abs_tau_commanded"])),
        "torque_clips": int(res.torque["torque_clips"]),
        "cpu_us_per_step": cpu_per_step * 1e6,
    }


def afstik_rows(payloads, duration: float, frame=None) -> list[dict]:
    robot = load_robot("panda")
    traj = path_for_robot(robot, robot.q_ref, "figure-eight")
    rows = []
    for payload in payloads:
        for label, method, gains in METHODS:
            ctrl = make_controller(method, robot, **gains)
            plant = MujocoPlant(robot, payload=payload)
            limits = JointLimits.from_robot(robot, "enforce")
            t0 = time.process_time()
            res = simulate(ctrl, traj, robot.q_ref, duration=duration, plant=plant, limits=limits)
            cpu = (time.process_time() - t0) / res.n_samples
            rows.append(row_from_result(label, payload, res, cpu))
            if frame and label == "rrbsi-afstik" and payload == max(payloads):
                from afstik.plants.video import render_frame

                render_frame(plant, res, frame, width=480, height=360)
            r = rows[-1]
            print(
                f"{label:>20} {payload:g} kg: max {r['max_pos_err_mm']:.3g} mm, "
                f"rms {r['rms_pos_err_mm']:.3g} mm, clips {r['torque_clips']}",
                flush=True,
            )
    return rows


def hand_check() -> str:
    """Exact model, no limits: MuJoCo under computed torque vs the kinematic plant, 1 s."""
    from afstik import planar2
    from afstik.paths.planar import FigureEight

    panda = load_robot("panda")
    cases = [
        ("planar2", planar2(), FigureEight(), np.array([0.0, 0.9 * np.pi])),
        ("panda", panda, path_for_robot(panda, panda.q_ref, "figure-eight"), panda.q_ref),
    ]
    lines = [
        "| robot | method | dt (ms) | max abs(q_mujoco - q_kinematic) (rad) | "
        "dt/2 max abs(qd - qd0) (rad) | ratio |",
        "|---|---|---|---|---|---|",
    ]
    for name, robot, traj, q0 in cases:
        for method in ("cik", "rrbsi-afstik"):
            for dt in (1e-3, 5e-4):
                kin = simulate(make_controller(method, robot), traj, q0, dt=dt, duration=1.0)
                plant = MujocoPlant(robot, friction_scale=0.0, torque_limits="off")
                mj = simulate(
                    make_controller(method, robot), traj, q0, dt=dt, duration=1.0, plant=plant
                )
                err = np.abs(mj.q - kin.q).max()
                bound = dt / 2 * np.abs(kin.qd - kin.qd[0]).max()
                lines.append(
                    f"| {name} | {method} | {dt * 1e3:g} | {err:.3g} | {bound:.3g} | "
                    f"{err / bound:.3f} |"
                )
    return "\n".join(lines) + "\n"


N_EVAL = 2000  # calls per timing of one part


def _parts(robot, plant, method):
    """``{name: callable}`` timing ``N_EVAL`` calls of each unavoidable part and of both steps."""
    import mujoco
    import pinocchio as pin

    model, data, fid = robot.model, robot.model.createData(), robot.frame_id
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    rng = np.random.default_rng(0)
    q, qd = robot.q_ref.copy(), 0.1 * rng.standard_normal(robot.n_joints)
    qdd = rng.standard_normal(robot.n_joints)
    m_mj, d_mj = plant.model, plant.data
    m_mj.opt.timestep = 1e-3
    x_d = robot.fk(q) + 0.01
    zero = np.zeros(robot.n_axes)
    slow = make_controller(method, robot)
    fast = make_controller(method, robot, backend="fast")

    def mj_step():
        d_mj.qpos[:], d_mj.qvel[:] = q, qd
        d_mj.qfrc_applied[:] = pin.rnea(model, data, q, qd, np.zeros(robot.n_joints))
        for _ in range(N_EVAL):
            mujoco.mj_step(m_mj, d_mj)

    def rnea():
        for _ in range(N_EVAL):
            pin.rnea(model, data, q, qd, qdd)

    def kinematics():
        for _ in range(N_EVAL):
            pin.computeJointJacobiansTimeVariation(model, data, q, qd)
            M = pin.updateFramePlacement(model, data, fid)
            M.translation, M.rotation  # noqa: B018 - read as a user would
            pin.getFrameJacobian(model, data, fid, lwa)
            pin.getFrameJacobianTimeVariation(model, data, fid, lwa)

    def step(ctrl):
        def run():
            for _ in range(N_EVAL):
                ctrl.step(q, qd, x_d, zero, zero, 1e-3)

        return run

    return {
        "mj_step": mj_step,
        "rnea": rnea,
        "kinematics": kinematics,
        "step_fast": step(fast),
        "step_readable": step(slow),
    }


def step_costs(steps: int = 3000, repeat: int = 7, methods=("cik", "rrbsi-afstik")) -> dict:
    """Seconds per step of every timed variant (see the module docstring), best of ``repeat``."""
    robot = load_robot("panda")
    traj = path_for_robot(robot, robot.q_ref, "figure-eight")
    timers = {}  # name: (callable, divisor)
    for method in methods:
        for backend in ("python", "fast"):

            def run(method=method, backend=backend):
                plant = MujocoPlant(robot, payload=1.0)
                limits = JointLimits.from_robot(robot, "enforce")
                ctrl = make_controller(method, robot)
                res = simulate(ctrl, traj, robot.q_ref, duration=steps * 1e-3, plant=plant,
                               limits=limits, backend=backend)  # fmt: skip
                assert res.status == "ok" and res.meta["backend"] == backend, res.reason

            run()  # warm-up: compile, or load the compiled loop from the cache
            timers[f"loop {method} {backend}"] = (run, steps + 1)
        parts = _parts(robot, MujocoPlant(robot, payload=1.0), method)
        for name, fn in parts.items():
            if name.startswith("step") or name not in timers:
                key = f"{name} {method}" if name.startswith("step") else name
                fn()  # warm-up
                timers[key] = (fn, N_EVAL)
    best = {k: float("inf") for k in timers}
    for _ in range(repeat):
        for k, (fn, div) in timers.items():
            t0 = time.process_time()
            fn()
            best[k] = min(best[k], (time.process_time() - t0) / div)
    return best


def step_markdown(best: dict, methods) -> str:
    """The table of :func:`step_costs` (µs per step) with the two ratios."""
    us = {k: v * 1e6 for k, v in best.items()}
    floor = us["mj_step"] + us["rnea"] + us["kinematics"]
    lines = [
        "| what | µs per step | ratio |",
        "|---|---|---|",
        f"| `mj_step` alone | {us['mj_step']:.2f} | |",
        f"| Pinocchio `rnea` alone | {us['rnea']:.2f} | |",
        f"| Pinocchio kinematics alone (x, J, Jdot: 4 calls) | {us['kinematics']:.2f} | |",
        f"| sum: the calls a step cannot avoid | {floor:.2f} | 1 |",
    ]
    for method in methods:
        slow, fast = us[f"loop {method} python"], us[f"loop {method} fast"]
        lines += [
            f"| {method}: whole step, readable loop | {slow:.1f} | {slow / floor:.2f} x sum |",
            f"| {method}: whole step, compiled loop | {fast:.1f} | {fast / floor:.2f} x sum |",
        ]
    for method in methods:
        kin = us["kinematics"]
        s, f = us[f"step_readable {method}"], us[f"step_fast {method}"]
        lines += [
            f"| {method}: `Controller.step` (readable) | {s:.2f} | {s / kin:.2f} x kinematics |",
            f'| {method}: `make_controller(..., backend="fast").step` | {f:.2f} | '
            f"{f / kin:.2f} x kinematics |",
        ]
    return "\n".join(lines) + "\n"


def step_cost_main(steps: int, repeat: int) -> None:
    """``--step-cost``: measure, print and write ``results/mujoco_step.md`` and ``.json``."""
    import os

    import mujoco
    import pinocchio

    methods = ("cik", "rrbsi-afstik")
    best = step_costs(steps, repeat, methods)
    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    stamp = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    command = "python benchmarks/dynamics.py " + " ".join(sys.argv[1:])
    head = (
        f"From `{command.strip()}` ({stamp}; MuJoCo {mujoco.__version__}, Pinocchio "
        f"{pinocchio.__version__}; Panda figure-eight on the MuJoCo plant, 1 kg payload, "
        f"{steps} steps, best of {repeat} interleaved rounds, CPU time; load average {load} "
        f"on {os.cpu_count()} cores).\n\n"
    )
    md = step_markdown(best, methods)
    print(head + md)
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    (out / "mujoco_step.md").write_text(head + md)
    meta = {"generated": stamp, "command": command, "load_average": load,
            "mujoco": mujoco.__version__, "pinocchio": pinocchio.__version__,
            "machine": platform.platform(), "steps": steps, "repeat": repeat}  # fmt: skip
    us = {k: v * 1e6 for k, v in best.items()}
    body = {"meta": meta, "us_per_step": us}
    (out / "mujoco_step.json").write_text(json.dumps(body, indent=2) + "\n")


def markdown(rows, duration: float) -> str:
    lines = [
        f"#### Panda figure-eight on the MuJoCo plant ({duration:g} s, dt = 1 ms, errors after "
        f"{TRANSIENT:g} s)",
        "",
        "| method | payload (kg) | max pos. error (mm) | RMS pos. error (mm) | peak torque "
        "(N m, joint, of limit) | max commanded (N m) | torque clips | CPU per step (µs) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['method']} | {r['payload_kg']:g} | {r['max_pos_err_mm']:.3g} | "
            f"{r['rms_pos_err_mm']:.3g} | {r['peak_tau_Nm']:.3g} (j{r['peak_tau_joint']}, "
            f"{100 * r['peak_tau_of_limit']:.0f} %) | {r['max_commanded_tau_Nm']:.3g} | "
            f"{r['torque_clips']} | "
            f"{r['cpu_us_per_step']:.0f} |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=10.0, help="simulated seconds (default 10)")
    p.add_argument("--payloads", default="0,1,3", help="payloads in kg (default 0,1,3)")
    p.add_argument("--frame", help="also write a PNG of the last RRBSI-AFSTIK run's end")
    p.add_argument("--hand-check", action="store_true", help="print the hand-check table only")
    p.add_argument("--step-cost", action="store_true", help="time one step (module docstring)")
    p.add_argument("--steps", type=int, default=3000, help="--step-cost: steps per run")
    p.add_argument("--repeat", type=int, default=7, help="--step-cost: interleaved rounds")
    a = p.parse_args()
    if a.hand_check:
        print(hand_check())
        return
    if a.step_cost:
        step_cost_main(a.steps, a.repeat)
        return
    payloads = [float(v) for v in a.payloads.split(",")]
    rows = afstik_rows(payloads, a.duration, a.frame)
    md = markdown(rows, a.duration)
    print(md)
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    stamp = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    import mujoco

    meta = {
        "generated": stamp,
        "command": "python benchmarks/dynamics.py " + " ".join(sys.argv[1:]),
        "machine": platform.platform(),
        "python": platform.python_version(),
        "mujoco": mujoco.__version__,
    }
    (out / "dynamics.md").write_text(
        f"From `{meta['command'].strip()}` ({stamp}, MuJoCo {meta['mujoco']}).\n\n" + md
    )
    (out / "dynamics.json").write_text(json.dumps({"meta": meta, "rows": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
