"""afstik's step API inside your own MuJoCo control loop (Franka Panda, computed torque).

You own the MuJoCo model, the data and the loop; afstik supplies, once per
control period, the joint acceleration its closed-loop IK wants (paper eq. 11),
and a torque layer turns it into joint torques on the nominal model:

    qdd = step.step(q, qd, x_d, xd_d, xdd_d, dt)              # rad/s^2
    tau = clip(RNEA(q, qd, qdd), -tau_max, tau_max)            # N m, URDF limits

``step`` is ``make_controller(method, robot, backend="fast")``: the compiled
step (one Pinocchio call and one compiled call per period), equal to the
readable ``Controller.step`` to 1e-9; ``--backend python`` uses the readable one.

The "real" robot here carries a 1 kg payload at the hand that neither the
controller nor the torque layer knows about.

    python examples/mujoco_panda.py --duration 4 --method cik [--backend python]

Needs ``pip install "afstik[robots,mujoco]"``.
"""

from __future__ import annotations

import argparse
import os

import mujoco
import numpy as np

from afstik import make_controller
from afstik.kinematics.urdf import load_robot
from afstik.paths.spatial import path_for_robot
from afstik.plants.inverse_dynamics import PinocchioRNEA
from afstik.plants.mjcf import compile_model, urdf_for_mujoco


def main(
    duration: float = 4.0, method: str = "rrbsi-afstik", payload: float = 1.0, backend="fast"
) -> dict:
    """Run the loop for ``duration`` s; return the final error and the torque summary."""
    robot = load_robot("panda")  # the controller's nominal model (Pinocchio)
    # The same URDF in MuJoCo, with the payload only the simulation knows about.
    model = compile_model(urdf_for_mujoco(robot, payload=payload), "the Panda URDF")
    data = mujoco.MjData(model)
    dt = model.opt.timestep = 1e-3  # control period = MuJoCo's timestep (s)

    ctrl = make_controller(method, robot, backend=backend)  # the compiled step by default
    rnea = PinocchioRNEA(robot)
    tau_max = np.array(robot.model.effortLimit)  # 87 N m (joints 1-4), 12 N m (5-7)
    path = path_for_robot(robot, robot.q_ref, "figure-eight")

    # MuJoCo keeps the URDF's joint order, which is afstik's (checked by the tests).
    data.qpos[:] = robot.q_ref
    mujoco.mj_forward(model, data)
    steps = int(round(duration / dt))
    x_d, xd_d, xdd_d = path.evaluate(np.arange(steps) * dt)
    peak, clips, err = np.zeros(robot.n_joints), 0, np.zeros(3)
    for k in range(steps):
        q, qd = data.qpos.copy(), data.qvel.copy()
        qdd = ctrl.step(q, qd, x_d[k], xd_d[k], xdd_d[k], dt)
        tau = rnea(q, qd, qdd)
        clipped = np.clip(tau, -tau_max, tau_max)
        clips += int(np.count_nonzero(clipped != tau))
        peak = np.maximum(peak, np.abs(clipped))
        data.qfrc_applied[:] = clipped
        mujoco.mj_step(model, data)
        err = ctrl.e  # task error at this step (m)
    return {
        "position_error_mm": float(np.linalg.norm(err) * 1e3),
        "peak_tau_Nm": peak.round(2).tolist(),
        "torque_clips": clips,
    }


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    # AFSTIK_EXAMPLE_DURATION shortens the run (tests/test_examples.py sets it).
    short = os.environ.get("AFSTIK_EXAMPLE_DURATION")
    p.add_argument(
        "--duration", type=float, default=float(short or 4.0), help="simulated seconds (default 4)"
    )
    p.add_argument("--method", default="rrbsi-afstik", help="afstik method (default rrbsi-afstik)")
    p.add_argument("--payload", type=float, default=1.0, help="unmodelled payload, kg (default 1)")
    p.add_argument("--backend", default="fast", help="fast (compiled step, default) or python")
    a = p.parse_args()
    out = main(a.duration, a.method, a.payload, a.backend)
    print(
        f"{a.method}, {a.payload:g} kg payload, {a.duration:g} s: position error "
        f"{out['position_error_mm']:.3g} mm at the end, peak torques {out['peak_tau_Nm']} N m, "
        f"{out['torque_clips']} torque clips"
    )
