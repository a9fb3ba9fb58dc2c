"""Peer IK libraries (pink, mink) beside afstik's methods, on the same MuJoCo plant.

    python benchmarks/peers.py [--duration 10] [--payloads 0,1,3]

Every row drives the same plant (:class:`afstik.plants.mujoco.MujocoPlant`:
the Panda's URDF in MuJoCo, an unmodelled payload of 0, 1 or 3 kg at the
hand, URDF joint damping and effort limits, joint limits enforced by
clamping) on the same path (the default 3-D figure-eight from the reference
posture) with the same control period (dt = 1 ms), through the same torque
layer (Pinocchio's RNEA on the nominal model, ``MujocoPlant.step``), in one
loop (:func:`run`), so that the CPU times are comparable.

* afstik's five methods with the paper's defaults, and CIK with kp = 1e4,
  kd = 200 (``afstik tune`` tunes planar arms only): the controller's ``step``
  gives ``qdd``.
* pink (Pinocchio) and mink (MuJoCo) solve a velocity-level IK each period
  (a FrameTask on the task frame's position and a PostureTask towards the
  reference posture, QP solver daqp). Their joint velocity ``v_k`` is
  integrated into a reference ``q_ref`` and a joint-space computed-torque
  layer tracks it (:class:`VelocityIKDriver`):

      qdd = qdd_ref + Kd (qd_ref - qd) + Kp (q_ref - q),
      qd_ref = v_k,  qdd_ref = (v_k - v_{k-1}) / dt,
      Kp = 1e4 s^-2, Kd = 200 s^-1   (critically damped, omega = 100 rad/s)

Reported per run: max and RMS position error after the first 2 s (mm), peak
|tau| and its fraction of the joint's limit, torque clips, and the CPU time
per control step (process time), for the controller's step alone and for
the whole step (controller + torque layer + MuJoCo + clamp), each also as a
ratio to RRBSI-AFSTIK's in the same process. Writes
``benchmarks/results/peers.md`` and ``peers.json``. Needs
``pip install ".[robots,mujoco,bench]"``.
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
from afstik.plants.mjcf import compile_model, require_mujoco, urdf_for_mujoco  # noqa: E402
from afstik.plants.mujoco import MujocoPlant  # noqa: E402
from afstik.sim.limits import JointLimits  # noqa: E402

#: (label, method, gains) of the afstik rows: the paper's defaults, and CIK's high-gain row.
AFSTIK = (
    ("cik", "cik", {}),
    ("cik kp=1e4 kd=200", "cik", {"kp": 1e4, "kd": 200.0}),
    ("csosm-aik", "csosm-aik", {}),
    ("afstik", "afstik", {}),
    ("rrb-afstik", "rrb-afstik", {}),
    ("rrbsi-afstik", "rrbsi-afstik", {}),
)
PEERS = ("pink", "mink")
TRANSIENT = 2.0  # s
DT = 1e-3  # s
#: Gains of the joint-space tracking layer under pink and mink (s^-2, s^-1).
KP_JOINT, KD_JOINT = 1e4, 200.0
#: Task weights of both peers: position only (afstik's Panda task is x, y, z), pink's
#: README value for the posture; every other setting is the library's default.
POSITION_COST, ORIENTATION_COST, POSTURE_COST = 1.0, 0.0, 1e-3
SOLVER = "daqp"
REFERENCE = "rrbsi-afstik"  # the row the CPU-time ratios divide by


class AfstikDriver:
    """An afstik controller: ``qdd_k = controller.step(q, qd, x_d[k], xd_d[k], xdd_d[k], dt)``."""

    def __init__(self, controller, x_d, xd_d, xdd_d, dt: float):
        self.controller, self.dt = controller, dt
        self.x_d, self.xd_d, self.xdd_d = x_d, xd_d, xdd_d

    def step(self, q: np.ndarray, qd: np.ndarray, k: int) -> np.ndarray:
        """Joint acceleration (rad/s^2) at sample ``k`` from the state (rad, rad/s)."""
        x_d, xd_d, xdd_d = self.x_d, self.xd_d, self.xdd_d
        return self.controller.step(q, qd, x_d[k], xd_d[k], xdd_d[k], self.dt)


class VelocityIKDriver:
    """A velocity-level IK integrated into a reference that joint-space computed torque tracks.

    Each period ``k`` the IK, at its own reference configuration ``q_ref_k``
    (not the measured ``q``), returns the joint velocity ``v_k`` (rad/s) that
    moves the task frame to the path's next sample ``x_d(t_{k+1})``; then

        qdd_k = (v_k - v_{k-1}) / dt + Kd (v_k - qd_k) + Kp (q_ref_k - q_k)   (rad/s^2)
        q_ref_{k+1} = q_ref_k + dt v_k

    with ``v_{-1} = 0``, ``Kp`` in s^-2 and ``Kd`` in s^-1. Subclasses give
    :meth:`velocity`.
    """

    def __init__(self, q0: np.ndarray, x_d: np.ndarray, dt: float, kp=KP_JOINT, kd=KD_JOINT):
        self.q_ref = np.array(q0, dtype=float)
        self.v_prev = np.zeros_like(self.q_ref)
        self.x_d, self.dt, self.kp, self.kd = x_d, dt, kp, kd

    def velocity(self, k: int) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def step(self, q: np.ndarray, qd: np.ndarray, k: int) -> np.ndarray:
        """Joint acceleration (rad/s^2) at sample ``k`` from the state (rad, rad/s)."""
        v = self.velocity(k)
        qdd = (v - self.v_prev) / self.dt + self.kd * (v - qd) + self.kp * (self.q_ref - q)
        self.q_ref = self.q_ref + self.dt * v
        self.v_prev = v
        return qdd


class PinkDriver(VelocityIKDriver):
    """pink on the controller's Pinocchio model: FrameTask + PostureTask, QP solver daqp.

    Limits are pink's defaults (the model's configuration and velocity limits).
    """

    def __init__(self, robot, q0, x_d, dt, **gains):
        import pink
        import pinocchio as pin

        super().__init__(q0, x_d, dt, **gains)
        self._pink, self._pin = pink, pin
        model = robot.model
        self.config = pink.Configuration(model, model.createData(), self.q_ref.copy())
        self.frame = pink.tasks.FrameTask(
            robot.frame, position_cost=POSITION_COST, orientation_cost=ORIENTATION_COST
        )
        self.posture = pink.tasks.PostureTask(cost=POSTURE_COST)
        self.posture.set_target(np.array(q0, dtype=float))
        self.target = self.config.get_transform_frame_to_world(robot.frame).copy()
        self.tasks = [self.frame, self.posture]

    def velocity(self, k):
        self.target.translation = self.x_d[k + 1]
        self.frame.set_target(self.target)
        v = self._pink.solve_ik(self.config, self.tasks, self.dt, solver=SOLVER)
        self.config.integrate_inplace(v, self.dt)
        return v


def mujoco_model_with_task_site(robot, name: str = "task_frame"):
    """The plant's nominal MuJoCo model of ``robot`` plus a site at its task frame.

    MuJoCo fuses the URDF's fixed links (the Panda's hand and TCP) into the
    last moving body; the site puts the task frame back, at the pose
    Pinocchio gives it relative to that body at ``robot.q_ref``.
    """
    mujoco = require_mujoco()
    model = compile_model(urdf_for_mujoco(robot), robot.name)
    data = mujoco.MjData(model)
    data.qpos[:] = robot.q_ref
    mujoco.mj_forward(model, data)
    body = int(model.jnt_bodyid[model.njnt - 1])
    pin = robot._pin
    pdata = robot.model.createData()
    pin.framesForwardKinematics(robot.model, pdata, robot.q_ref)
    tcp = pdata.oMf[robot.frame_id]
    rb = data.xmat[body].reshape(3, 3)
    pos = rb.T @ (tcp.translation - data.xpos[body])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, (rb.T @ tcp.rotation).ravel())
    spec = mujoco.MjSpec.from_string(urdf_for_mujoco(robot))
    spec.body(model.body(body).name).add_site(name=name, pos=pos, quat=quat)
    return spec.compile()


class MinkDriver(VelocityIKDriver):
    """mink on the plant's MuJoCo model: FrameTask + PostureTask, QP solver daqp.

    Limits are mink's defaults (the model's configuration limits).
    """

    def __init__(self, robot, q0, x_d, dt, **gains):
        import mink

        super().__init__(q0, x_d, dt, **gains)
        self._mink = mink
        model = mujoco_model_with_task_site(robot)
        self.config = mink.Configuration(model, self.q_ref.copy())
        self.frame = mink.FrameTask(
            "task_frame", "site", position_cost=POSITION_COST, orientation_cost=ORIENTATION_COST
        )
        self.posture = mink.PostureTask(model, cost=POSTURE_COST)
        self.posture.set_target(np.array(q0, dtype=float))
        self.rotation = self.config.get_transform_frame_to_world("task_frame", "site").rotation()
        self.tasks = [self.frame, self.posture]

    def velocity(self, k):
        mink = self._mink
        self.frame.set_target(
            mink.SE3.from_rotation_and_translation(self.rotation, self.x_d[k + 1])
        )
        v = mink.solve_ik(self.config, self.tasks, self.dt, solver=SOLVER)
        self.config.integrate_inplace(v, self.dt)
        return v


def make_driver(label: str, robot, x_d, xd_d, xdd_d, dt: float = DT):
    """The driver of one row (an afstik label of :data:`AFSTIK`, or ``pink`` / ``mink``)."""
    if label == "pink":
        return PinkDriver(robot, robot.q_ref, x_d, dt)
    if label == "mink":
        return MinkDriver(robot, robot.q_ref, x_d, dt)
    method, gains = next((m, g) for lab, m, g in AFSTIK if lab == label)
    return AfstikDriver(make_controller(method, robot, **gains), x_d, xd_d, xdd_d, dt)


def run(label: str, payload: float, duration: float, robot=None, dt: float = DT) -> dict:
    """One run of ``label`` on the Panda figure-eight with ``payload`` kg; returns the row.

    Also returns, under ``q`` and ``err_m``, the joint trajectory (rad) and the
    position error norm (m) per sample.
    """
    robot = robot or load_robot("panda")
    n_steps = int(round(duration / dt))
    traj = path_for_robot(robot, robot.q_ref, "figure-eight")
    x_d, xd_d, xdd_d = traj.evaluate(np.arange(n_steps + 1) * dt)  # one more for the peers
    driver = make_driver(label, robot, x_d, xd_d, xdd_d, dt)
    plant = MujocoPlant(robot, payload=payload)
    limits = JointLimits.from_robot(robot, "enforce")
    plant.reset()
    limits.reset()
    q, qd = limits.clamp(robot.q_ref.copy(), np.zeros(robot.n_joints), 0)
    Q = np.empty((n_steps, robot.n_joints))
    err = np.empty(n_steps)
    ctrl_ns = step_ns = 0
    clock = time.process_time_ns
    for k in range(n_steps):
        Q[k] = q
        err[k] = np.linalg.norm(robot.fk(q)[:3] - x_d[k])
        t0 = clock()
        qdd = driver.step(q, qd, k)
        t1 = clock()
        q, qd = plant.step(q, qd, qdd, dt)
        q, qd = limits.clamp(q, qd, k + 1)
        t2 = clock()
        ctrl_ns += t1 - t0
        step_ns += t2 - t0
        if not np.all(np.isfinite(q)):
            raise RuntimeError(f"{label}, {payload:g} kg: the state diverged at t = {k * dt:g} s")
    rec = plant.finish(n_steps)["torque"]
    late = np.arange(n_steps) * dt >= TRANSIENT
    lim = np.array([np.inf if v is None else v for v in rec["torque_limits"]])
    peak = np.array(rec["max_abs_tau"])
    j = int(np.argmax(peak / lim))
    e = err[late]
    return {
        "method": label,
        "payload_kg": payload,
        "max_pos_err_mm": float(e.max() * 1e3) if e.size else float("nan"),
        "rms_pos_err_mm": float(np.sqrt(np.mean(e**2)) * 1e3) if e.size else float("nan"),
        "peak_tau_Nm": float(peak[j]),
        "peak_tau_joint": j + 1,
        "peak_tau_of_limit": float(peak[j] / lim[j]),
        "max_commanded_tau_Nm": float(max(rec["max_abs_tau_commanded"])),
        "torque_clips": int(rec["torque_clips"]),
        "ctrl_us_per_step": ctrl_ns / n_steps / 1e3,
        "step_us_per_step": step_ns / n_steps / 1e3,
        "q": Q,
        "err_m": err,
    }


def add_ratios(rows: list[dict]) -> None:
    """CPU-time ratios to the REFERENCE row with the same payload, in place."""
    for r in rows:
        ref = next(
            x for x in rows if x["method"] == REFERENCE and x["payload_kg"] == r["payload_kg"]
        )
        r["ctrl_ratio"] = r["ctrl_us_per_step"] / ref["ctrl_us_per_step"]
        r["step_ratio"] = r["step_us_per_step"] / ref["step_us_per_step"]


def markdown(rows, duration: float) -> str:
    lines = [
        f"#### Panda figure-eight on the MuJoCo plant: afstik and peers ({duration:g} s, "
        f"dt = {DT * 1e3:g} ms, errors after {TRANSIENT:g} s)",
        "",
        "| method | payload (kg) | max pos. error (mm) | RMS pos. error (mm) | peak torque "
        "(N m, joint, of limit) | torque clips | controller CPU per step (µs, ratio) | "
        "whole step CPU (µs, ratio) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['method']} | {r['payload_kg']:g} | {r['max_pos_err_mm']:.3g} | "
            f"{r['rms_pos_err_mm']:.3g} | {r['peak_tau_Nm']:.3g} (j{r['peak_tau_joint']}, "
            f"{100 * r['peak_tau_of_limit']:.0f} %) | {r['torque_clips']} | "
            f"{r['ctrl_us_per_step']:.0f} ({r['ctrl_ratio']:.2f}) | "
            f"{r['step_us_per_step']:.0f} ({r['step_ratio']:.2f}) |"
        )
    lines.append("")
    lines.append(f"Ratios: CPU time over {REFERENCE}'s with the same payload, same process.")
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=10.0, help="simulated seconds (default 10)")
    p.add_argument("--payloads", default="0,1,3", help="payloads in kg (default 0,1,3)")
    a = p.parse_args()
    payloads = [float(v) for v in a.payloads.split(",")]
    robot = load_robot("panda")
    rows = []
    for payload in payloads:
        for label in [lab for lab, _, _ in AFSTIK] + list(PEERS):
            r = run(label, payload, a.duration, robot)
            del r["q"], r["err_m"]
            rows.append(r)
            print(
                f"{label:>18} {payload:g} kg: max {r['max_pos_err_mm']:.3g} mm, rms "
                f"{r['rms_pos_err_mm']:.3g} mm, clips {r['torque_clips']}, ctrl "
                f"{r['ctrl_us_per_step']:.0f} us, step {r['step_us_per_step']:.0f} us",
                flush=True,
            )
    add_ratios(rows)
    md = markdown(rows, a.duration)
    print(md)
    from importlib.metadata import version

    stamp = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    meta = {
        "generated": stamp,
        "command": ("python benchmarks/peers.py " + " ".join(sys.argv[1:])).strip(),
        "machine": platform.platform(),
        "python": platform.python_version(),
        "versions": {k: version(k) for k in ("mujoco", "pin", "pin-pink", "mink", "daqp")},
        "joint_layer": {"kp": KP_JOINT, "kd": KD_JOINT},
        "peer_tasks": {
            "position_cost": POSITION_COST,
            "orientation_cost": ORIENTATION_COST,
            "posture_cost": POSTURE_COST,
            "solver": SOLVER,
        },
    }
    from afstik.io import write_text

    out = HERE / "results"
    out.mkdir(exist_ok=True)
    vers = ", ".join(f"{k} {v}" for k, v in meta["versions"].items())
    write_text(out / "peers.md", f"From `{meta['command']}` ({stamp}; {vers}).\n\n" + md)
    write_text(out / "peers.json", json.dumps({"meta": meta, "rows": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
