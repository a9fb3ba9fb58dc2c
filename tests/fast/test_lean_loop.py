"""The lean loop (afstik.fast.lean_loop) against the readable loop, to 1e-9."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pinocchio")
pytest.importorskip("mujoco")

from afstik import planar2  # noqa: E402
from afstik.controllers import make_controller  # noqa: E402
from afstik.errors import InputError  # noqa: E402
from afstik.fast.lean_loop import unsupported_reason  # noqa: E402
from afstik.kinematics.urdf import load_robot  # noqa: E402
from afstik.paths.planar import FigureEight  # noqa: E402
from afstik.paths.spatial import path_for_robot  # noqa: E402
from afstik.plants.inverse_dynamics import InverseDynamics, nominal_inverse_dynamics  # noqa: E402
from afstik.plants.kinematic import KinematicPlant  # noqa: E402
from afstik.plants.mujoco import MujocoPlant  # noqa: E402
from afstik.sim.actuators import ActuatorLimits  # noqa: E402
from afstik.sim.limits import JointLimits  # noqa: E402
from afstik.sim.simulator import SimulationInterrupted, simulate  # noqa: E402

TOL = 1e-9
FIELDS = ("t", "q", "qd", "x_d", "x", "e", "e_dot", "kp", "kd", "damping", "tau", "tau_clips")


@pytest.fixture(scope="module")
def panda():
    return load_robot("panda")


def peer(name, robot):
    pytest.importorskip("daqp")
    pytest.importorskip(name)
    from afstik.peers import make_peer

    return make_peer(name, robot)


def run(ctrl, backend, plant_kw=None, duration=0.25, limits="enforce", **kw):
    """One run of ``ctrl`` (reset by simulate) on the Panda's figure-eight; the result and plant."""
    robot = kw.pop("robot", None) or ctrl.model
    plant = MujocoPlant(robot, **(plant_kw or {}))
    traj = kw.pop("traj", None) or path_for_robot(robot, robot.q_ref, "figure-eight")
    q0 = kw.pop("q0", None)
    q0 = robot.q_ref if q0 is None else q0
    lim = JointLimits.from_robot(robot, limits) if limits and hasattr(robot, "lower") else None
    res = simulate(ctrl, traj, q0, duration=duration, plant=plant, limits=lim, backend=backend,
                   **kw)  # fmt: skip
    return res, plant


def assert_same(lean, slow, pl, ps):
    assert lean.meta["backend"] == "lean" and slow.meta["backend"] == "python"
    assert (lean.status, lean.reason) == (slow.status, slow.reason)
    for f in FIELDS:
        a, b = getattr(lean, f), getattr(slow, f)
        assert a.shape == b.shape, f
        np.testing.assert_allclose(a, b, rtol=0, atol=TOL, err_msg=f)
    assert lean.torque == slow.torque and lean.joint_limits == slow.joint_limits
    assert lean.actuators == slow.actuators
    np.testing.assert_allclose(pl.torques(), ps.torques(), rtol=0, atol=TOL)
    np.testing.assert_array_equal(pl.clips(), ps.clips())
    np.testing.assert_allclose(pl.qacc, ps.qacc, rtol=0, atol=TOL)
    assert {k: v for k, v in lean.meta.items() if k != "backend"} == {
        k: v for k, v in slow.meta.items() if k != "backend"
    }


def both(make, backend="auto", **kw):
    """The readable and the lean run of a fresh ``make()`` controller, compared
    (``backend``: how the lean one is asked for)."""
    slow, ps = run(make(), "python", **kw)
    lean, pl = run(make(), backend, **kw)
    assert_same(lean, slow, pl, ps)
    return lean, slow


@pytest.mark.parametrize("name", ["pink", "mink"])
@pytest.mark.parametrize(
    "plant_kw",
    [
        {},
        {"torque_noise": 0.5, "seed": 3},
        {"payload": 2.0, "friction_scale": 3.0},
        {"torque_limits": [60.0] * 4 + [2.0] * 3},
        {"substeps": 2, "payload": 1.0},
    ],
)
def test_peers_equal_the_readable_loop(panda, name, plant_kw):
    lean, slow = both(lambda: peer(name, panda), plant_kw=plant_kw)
    assert slow.status == "ok"
    if "torque_limits" in plant_kw:
        assert slow.torque["torque_clips"] > 0  # the limits clipped


@pytest.mark.parametrize("name", ["pink", "mink"])
def test_peers_with_actuator_limits(panda, name):
    acts = ActuatorLimits(qd_max=np.full(7, 2.0), qdd_max=np.full(7, 20.0))
    lean, slow = both(lambda: peer(name, panda), actuators=acts, duration=0.15)
    assert sum(slow.actuators["qdd_saturations"].values()) > 0


@pytest.fixture(scope="module")
def training():
    pytest.importorskip("cma")
    from afstik.tuning.scenarios import scenario_set

    return scenario_set("train", "panda", 0, False, "position", "mujoco")


@pytest.mark.parametrize("name", ["pink", "mink"])
@pytest.mark.parametrize("index", [10, 12])  # a measurement delay, a wrong model
def test_peers_on_training_scenarios(training, name, index):
    """The runs a peer evaluation makes (the delay and model-error classes), shortened."""
    from afstik.spec.build import build_run

    out = {}
    for backend in ("python", "auto"):
        b = build_run(training[index].scenario)
        kw = {**b.simulate_kwargs(), "backend": backend, "check_reach": False, "duration": 0.15}
        out[backend] = simulate(peer(name, b.kinematics), b.trajectory, b.q0, **kw), kw["plant"]
    assert_same(*out["auto"][:1], *out["python"][:1], out["auto"][1], out["python"][1])


def test_joint_limit_clamps_are_the_readable_loops(panda):
    lean, slow = both(lambda: peer("pink", panda), q0=panda.q_ref + 0.3, duration=0.2)
    assert slow.joint_limits["clamps"] >= 0
    tight = JointLimits(panda.q_ref - 0.01, panda.q_ref + 0.01, np.full(7, 0.3), "enforce")
    a, b = [], []
    for backend, out in (("python", b), ("lean", a)):
        plant = MujocoPlant(panda)
        traj = path_for_robot(panda, panda.q_ref, "figure-eight")
        res = simulate(peer("pink", panda), traj, panda.q_ref, duration=0.2, plant=plant,
                       limits=tight, backend=backend)  # fmt: skip
        out += [res, plant]
    assert b[0].joint_limits["clamps"] > 0
    assert_same(a[0], b[0], a[1], b[1])
    np.testing.assert_array_equal(a[0].clamps, b[0].clamps)


def test_afstik_methods_and_planar_arms_run_lean_too(panda):
    # afstik's methods have a compiled loop with a measurement delay; asked for, the lean
    # loop runs them too, with the readable loop's values
    both(lambda: make_controller("rrbsi-afstik", panda), "lean", delay_steps=2, duration=0.15)
    arm = planar2()  # the MuJoCo inverse (mj_inverse) as the torque layer, no joint limits
    both(lambda: make_controller("cik", arm), robot=arm, traj=FigureEight(), q0=[0.3, 1.2],
         limits=None, duration=0.3)  # fmt: skip


class NaNAfter(InverseDynamics):
    """A torque layer that gives NaN from period ``k`` on (a user's own layer)."""

    def __init__(self, robot, k):
        self.inner, self.k, self.calls = nominal_inverse_dynamics(robot), k, 0
        self.n_joints = robot.n_joints

    def __call__(self, q, qd, qdd):
        self.calls += 1
        tau = self.inner(q, qd, qdd)
        return tau * np.nan if self.calls > self.k else tau


def test_divergence_status_and_reason_are_the_readable_loops(panda, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warning about the bad acceleration here
    lean, slow = both(lambda: peer("pink", panda), error_bound=1e-4, duration=0.3)
    assert slow.status == "diverged" and "error bound" in slow.reason
    for backend in ("python", "lean"):
        plant = MujocoPlant(panda, inverse_dynamics=NaNAfter(panda, 40))
        traj = path_for_robot(panda, panda.q_ref, "figure-eight")
        res = simulate(peer("mink", panda), traj, panda.q_ref, duration=0.2, plant=plant,
                       backend=backend)  # fmt: skip
        if backend == "python":
            slow, ps = res, plant
    assert slow.status == "diverged" and "not finite" in slow.reason
    assert_same(res, slow, plant, ps)


class Stops:
    """A controller that raises ``exc`` at its ``k``-th step (delegating the rest)."""

    def __init__(self, inner, k, exc):
        self.inner, self.k, self.exc, self.calls = inner, k, exc, 0

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def reset(self):
        self.calls = 0
        self.inner.reset()

    def step(self, *args, **kw):
        self.calls += 1
        if self.calls > self.k:
            raise self.exc
        return self.inner.step(*args, **kw)


def test_ctrl_c_and_a_singular_solve_are_the_readable_loops(panda):
    out = {}
    for backend in ("python", "lean"):
        with pytest.raises(SimulationInterrupted) as info:
            run(Stops(peer("pink", panda), 30, KeyboardInterrupt()), backend)
        out[backend] = info.value.result
    a, b = out["lean"], out["python"]
    assert (a.status, a.reason, a.n_samples) == (b.status, b.reason, 30)
    for f in FIELDS:
        np.testing.assert_allclose(getattr(a, f), getattr(b, f), rtol=0, atol=TOL, err_msg=f)
    err = np.linalg.LinAlgError("Singular matrix")
    lean, slow = both(lambda: Stops(peer("pink", panda), 20, err))
    assert slow.status == "diverged" and slow.n_samples == 20 and "singular" in slow.reason


def test_the_backend_choice(panda):
    assert unsupported_reason(MujocoPlant(panda)) == ""
    assert "no lean loop" in unsupported_reason(KinematicPlant())
    traj = path_for_robot(panda, panda.q_ref, "figure-eight")
    kin = simulate(peer("pink", panda), traj, panda.q_ref, duration=0.05)
    assert kin.meta["backend"] == "python"  # the kinematic plant: the readable loop
    with pytest.raises(InputError, match="no lean loop"):
        simulate(peer("pink", panda), traj, panda.q_ref, duration=0.05, backend="lean")
    with pytest.raises(InputError, match="lean"):
        simulate(peer("pink", panda), traj, panda.q_ref, duration=0.05, backend="slow")
    fast, _ = run(make_controller("cik", panda), "auto", duration=0.05)
    assert fast.meta["backend"] == "fast"  # a compiled loop stays first
    lean, _ = run(make_controller("cik", panda), "lean", duration=0.05)
    np.testing.assert_allclose(lean.q, fast.q, rtol=0, atol=TOL)


def test_a_controller_error_leaves_the_plant_records_of_the_readable_loop(panda):
    torques = {}
    for backend in ("python", "lean"):
        plant = MujocoPlant(panda, torque_limits=[60.0] * 4 + [2.0] * 3)
        traj = path_for_robot(panda, panda.q_ref, "figure-eight")
        with pytest.raises(RuntimeError, match="boom"):
            simulate(Stops(peer("pink", panda), 12, RuntimeError("boom")), traj, panda.q_ref,
                     duration=0.1, plant=plant, backend=backend)  # fmt: skip
        torques[backend] = plant.torques(), plant.clips()
    assert torques["lean"][0].shape == (12, 7) and len(torques["lean"][1]) > 0
    np.testing.assert_allclose(torques["lean"][0], torques["python"][0], rtol=0, atol=TOL)
    np.testing.assert_array_equal(torques["lean"][1], torques["python"][1])
