"""The Panda's 3-D figure-eight on the MuJoCo plant, with unmodelled payloads.

    python benchmarks/dynamics.py [--duration 10] [--payloads 0,1,3] [--frame PNG]
    python benchmarks/dynamics.py --hand-check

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
    a = p.parse_args()
    if a.hand_check:
        print(hand_check())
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
