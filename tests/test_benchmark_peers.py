"""benchmarks/peers.py: pink and mink drive the MuJoCo plant for a few control steps."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def peers():
    spec = importlib.util.spec_from_file_location("bench_peers", ROOT / "benchmarks" / "peers.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["bench_peers"] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def panda():
    from afstik.kinematics.urdf import load_robot

    return load_robot("panda")


def test_mink_task_site_is_pinocchios_task_frame(peers, panda):
    import mujoco

    model = peers.mujoco_model_with_task_site(panda)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = panda.q_ref + 0.5 * rng.standard_normal(7)
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        assert np.abs(data.site_xpos[0] - panda.fk(q)[:3]).max() < 1e-12


def test_the_benchmark_loop_is_simulate_on_the_same_plant(peers, panda):
    """afstik's rows from the benchmark's own loop equal afstik.simulate's run."""
    from afstik.controllers import make_controller
    from afstik.paths.spatial import path_for_robot
    from afstik.plants.mujoco import MujocoPlant
    from afstik.sim.limits import JointLimits
    from afstik.sim.simulator import simulate

    row = peers.run("cik", 1.0, 0.05, panda)
    traj = path_for_robot(panda, panda.q_ref, "figure-eight")
    res = simulate(
        make_controller("cik", panda), traj, panda.q_ref, dt=peers.DT, duration=0.05,
        plant=MujocoPlant(panda, payload=1.0), limits=JointLimits.from_robot(panda, "enforce"),
    )  # fmt: skip
    n = len(row["q"])  # simulate also records the sample at t = duration
    assert n == 50 and len(res.q) >= n
    assert np.abs(res.q[:n] - row["q"]).max() < 1e-12
    assert row["torque_clips"] == 7 == res.torque["torque_clips"]  # CIK's start-up, both


def test_pink_and_mink_track_the_path_and_agree(peers, panda):
    """Same tasks on Pinocchio (pink) and on MuJoCo (mink): the same motion, a small error."""
    pink = peers.run("pink", 0.0, 0.06, panda)
    mink = peers.run("mink", 0.0, 0.06, panda)
    for row in (pink, mink):
        assert np.all(np.isfinite(row["q"]))
        assert row["err_m"][-1] < 1e-3  # m, after 60 steps of the 1 kHz loop
        assert row["ctrl_us_per_step"] > 0
    # two kinematics libraries and QP set-ups, one daqp: the same motion to QP round-off
    assert np.abs(pink["q"] - mink["q"]).max() < 1e-6
    assert np.abs(pink["q"][-1] - panda.q_ref).max() > 1e-4  # they moved


def test_velocity_ik_driver_is_the_stated_joint_layer(peers):
    """qdd = (v_k - v_{k-1})/dt + Kd (v_k - qd) + Kp (q_ref - q); q_ref += dt v_k."""

    class Fixed(peers.VelocityIKDriver):
        def velocity(self, k):
            return np.array([1.0, -2.0]) * (k + 1)

    d = Fixed(np.zeros(2), None, 0.01, kp=100.0, kd=20.0)
    q, qd = np.array([0.1, 0.0]), np.array([0.5, 0.5])
    qdd0 = d.step(q, qd, 0)
    np.testing.assert_allclose(qdd0, [100 + 20 * 0.5 - 10, -200 + 20 * -2.5 + 0], rtol=1e-12)
    qdd1 = d.step(q, qd, 1)
    np.testing.assert_allclose(d.q_ref, [0.03, -0.06], rtol=1e-12)
    np.testing.assert_allclose(
        qdd1, [100 + 20 * 1.5 + 100 * (0.01 - 0.1), -200 + 20 * -4.5 + 100 * -0.02], rtol=1e-12
    )
