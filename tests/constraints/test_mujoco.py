"""Torque bounds on the MuJoCo Panda: the step asks only for torques the URDF allows."""

import numpy as np
import pytest

from afstik import make_controller, simulate
from afstik.sim.limits import JointLimits

pytest.importorskip("mujoco")


def _run(inverse, payload=3.0, duration=0.25):
    from afstik.kinematics.urdf import load_robot
    from afstik.paths.spatial import path_for_robot
    from afstik.plants.mujoco import MujocoPlant

    robot = load_robot("panda")
    path = path_for_robot(robot, robot.q_ref, "figure-eight")
    plant = MujocoPlant(robot, payload=payload)
    ctrl = make_controller("cik", robot, inverse=inverse)
    res = simulate(
        ctrl,
        path,
        robot.q_ref,
        duration=duration,
        plant=plant,
        limits=JointLimits.from_robot(robot),
    )
    return res, plant.effort_limit


def test_qp_torque_bounds_hold_on_the_mujoco_panda_where_clipping_fires():
    clipped, _ = _run("dls")
    assert clipped.torque["torque_clips"] > 0  # start-up asks for more than 87 N m
    res, tau_max = _run("qp")
    assert res.torque["torque_clips"] == 0
    assert np.all(np.abs(res.tau) <= tau_max)
    assert res.constraints["active_steps"]["torque"] > 0
    assert res.constraints["solver_failures"] == 0
    assert res.status == "ok"
