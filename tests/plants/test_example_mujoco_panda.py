"""examples/mujoco_panda.py: runs as a script, and equals simulate() on the MuJoCo plant."""

from __future__ import annotations

import runpy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("pinocchio")

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "mujoco_panda.py"


def test_example_runs_as_a_script():
    out = subprocess.run(
        [sys.executable, str(EXAMPLE), "--duration", "0.2", "--method", "cik"],
        capture_output=True,
        text=True,
        check=True,
        timeout=300,
    )
    assert out.stdout.startswith("cik, 1 kg payload, 0.2 s: position error")


def test_example_loop_equals_simulate_with_the_mujoco_plant():
    from afstik import make_controller
    from afstik.kinematics.urdf import load_robot
    from afstik.paths.spatial import path_for_robot
    from afstik.plants.mujoco import MujocoPlant
    from afstik.sim.simulator import simulate

    main = runpy.run_path(str(EXAMPLE))["main"]
    mine = main(duration=0.3, method="cik", payload=1.0)  # the compiled step
    readable = main(duration=0.3, method="cik", payload=1.0, backend="python")
    assert mine["position_error_mm"] == pytest.approx(readable["position_error_mm"], rel=1e-9)
    assert mine["torque_clips"] == readable["torque_clips"]
    robot = load_robot("panda")
    traj = path_for_robot(robot, robot.q_ref, "figure-eight")
    plant = MujocoPlant(robot, payload=1.0)
    res = simulate(make_controller("cik", robot), traj, robot.q_ref, duration=0.3, plant=plant)
    # The example's last step is sample 299; simulate also records sample 300.
    assert mine["position_error_mm"] == pytest.approx(np.linalg.norm(res.e[-2]) * 1e3, rel=1e-9)
    last = int(np.sum(res.tau_clips[:, 0] == 300))
    assert mine["torque_clips"] == res.torque["torque_clips"] - last
    assert mine["torque_clips"] > 0  # CIK asks for more than 87 N m at start-up
