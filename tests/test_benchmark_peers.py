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


def test_mink_task_site_is_pinocchios_task_frame(panda):
    import mujoco

    from afstik.peers.mink_ik import model_with_task_site

    model = model_with_task_site(panda)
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


def test_velocity_ik_is_the_stated_joint_layer(panda):
    """qdd = (v_k - v_{k-1})/dt + Kd (v_k - qd) + Kp (q_ref - q); q_ref += dt v_k; q_ref_0 = q_0."""
    from afstik.peers import VelocityIK

    class Fixed(VelocityIK):
        def start(self, q0):
            self.k, self.q0 = 0, q0

        def velocity(self, x_next, dt):
            self.k += 1
            return np.arange(1.0, 8.0) * self.k

    d = Fixed(panda, task_gain=0.5, kp=100.0, kd=20.0)
    d.reset()
    q0, qd = panda.q_ref.copy(), np.full(7, 0.5)
    x = np.zeros(3)
    qdd0 = d.step(q0, qd, x, x, x, 0.01)
    v1 = np.arange(1.0, 8.0)
    np.testing.assert_allclose(qdd0, v1 / 0.01 + 20 * (v1 - 0.5), rtol=1e-12)
    q = q0 + 0.1
    qdd1 = d.step(q, qd, x, x, x, 0.01)
    np.testing.assert_allclose(d.q_ref, q0 + 0.01 * 3 * v1, rtol=1e-12)
    np.testing.assert_allclose(
        qdd1, v1 / 0.01 + 20 * (2 * v1 - 0.5) + 100 * (q0 + 0.01 * v1 - q), rtol=1e-12
    )
    np.testing.assert_array_equal(d.q0, q0)  # the reference starts at the first measured q
    d.reset()
    d.step(q, qd, x, x, x, 0.01)
    np.testing.assert_array_equal(d.q0, q)  # a reset starts it again


def test_the_peer_is_a_controller_simulate_runs(peers, panda):
    """afstik.simulate's readable loop on the MuJoCo plant gives the benchmark's peer row."""
    from afstik.paths.spatial import path_for_robot
    from afstik.peers import make_peer
    from afstik.plants.mujoco import MujocoPlant
    from afstik.sim.limits import JointLimits
    from afstik.sim.simulator import simulate

    traj = path_for_robot(panda, panda.q_ref, "figure-eight")
    res = simulate(
        make_peer("pink", panda), traj, panda.q_ref, dt=1e-3, duration=0.04, backend="python",
        plant=MujocoPlant(panda), limits=JointLimits.from_robot(panda, "enforce"),
    )  # fmt: skip
    assert res.meta["inverse"] == "pink solve_ik (daqp)"
    assert res.status == "ok" and np.abs(res.e).max() < 1e-3
    row = peers.run("pink", 0.0, 0.04, panda)
    assert np.abs(res.q[:40] - row["q"]).max() < 1e-12
