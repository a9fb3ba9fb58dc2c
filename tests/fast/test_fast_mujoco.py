"""The compiled MuJoCo loop (afstik.fast.mujoco_loop) against the readable loop, to 1e-9."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pinocchio")
pytest.importorskip("mujoco")

from afstik import planar2  # noqa: E402
from afstik.controllers import make_controller  # noqa: E402
from afstik.errors import InputError  # noqa: E402
from afstik.fast.mujoco_loop import unsupported_reason  # noqa: E402
from afstik.kinematics.urdf import load_robot  # noqa: E402
from afstik.paths.planar import FigureEight  # noqa: E402
from afstik.paths.spatial import path_for_robot  # noqa: E402
from afstik.plants.inverse_dynamics import MujocoInverse  # noqa: E402
from afstik.plants.mjcf import compile_model, urdf_for_mujoco  # noqa: E402
from afstik.plants.mujoco import MujocoPlant  # noqa: E402
from afstik.sim.actuators import ActuatorLimits  # noqa: E402
from afstik.sim.limits import JointLimits  # noqa: E402
from afstik.sim.simulator import simulate  # noqa: E402

TOL = 1e-9
FIELDS = ("t", "q", "qd", "x_d", "x", "e", "e_dot", "kp", "kd", "damping", "tau")


@pytest.fixture(scope="module")
def robots():
    return {task: load_robot("panda", task=task) for task in ("position", "pose")}


def run(robot, method, backend, duration=0.4, plant_kw=None, ctrl_kw=None, **kw):
    plant = MujocoPlant(robot, **(plant_kw or {"payload": 1.0}))
    traj = path_for_robot(robot, robot.q_ref, "figure-eight")
    limits = JointLimits.from_robot(robot, "enforce")
    res = simulate(
        make_controller(method, robot, **(ctrl_kw or {})), traj, robot.q_ref, duration=duration,
        plant=plant, limits=limits, backend=backend, **kw,
    )  # fmt: skip
    return res, plant


def assert_same(fast, slow, pf, ps):
    assert fast.meta["backend"] == "fast" and slow.meta["backend"] == "python"
    assert (fast.status, fast.reason) == (slow.status, slow.reason)
    for f in FIELDS:
        a, b = getattr(fast, f), getattr(slow, f)
        assert a.shape == b.shape, f
        scale = max(1.0, float(np.nanmax(np.abs(b)))) if f in ("kp", "kd", "tau") else 1.0
        np.testing.assert_allclose(a, b, rtol=0, atol=TOL * scale, err_msg=f)
    assert fast.tau_clips.shape == slow.tau_clips.shape
    np.testing.assert_allclose(fast.tau_clips, slow.tau_clips, rtol=0, atol=TOL * 100)
    assert fast.torque["torque_clips"] == slow.torque["torque_clips"]
    assert fast.torque["torque_clips_per_joint"] == slow.torque["torque_clips_per_joint"]
    np.testing.assert_allclose(pf.qacc, ps.qacc, rtol=0, atol=TOL * 100)
    assert fast.joint_limits["clamps"] == slow.joint_limits["clamps"]
    assert fast.meta["mujoco"] == slow.meta["mujoco"]


@pytest.mark.parametrize(
    "task, method, plant_kw",
    [
        ("position", "cik", {"payload": 1.0}),  # CIK's start-up clips joint 2
        ("position", "rrbsi-afstik", {"payload": 3.0, "torque_noise": 0.5, "seed": 4}),
        ("pose", "cik", {"payload": 1.0, "substeps": 2}),
        ("pose", "rrbsi-afstik", {"payload": 1.0, "torque_limits": [60.0] * 4 + [5.0] * 3}),
        ("position", "csosm-aik", {"payload": 1.0, "friction_scale": 3.0}),
    ],
)
def test_compiled_loop_equals_readable(robots, task, method, plant_kw):
    robot = robots[task]
    slow, ps = run(robot, method, "python", plant_kw=plant_kw)
    fast, pf = run(robot, method, "auto", plant_kw=plant_kw)
    assert_same(fast, slow, pf, ps)
    if method == "cik" and "torque_limits" not in plant_kw:
        assert slow.torque["torque_clips"] > 0  # the limits were exercised
    if "torque_limits" in plant_kw:
        assert slow.torque["torque_clips"] > 0


def test_filtered_supervisor_under_torque_noise_equals_readable(robots):
    """The filtered supervisor (tau_in, tau_gain) in the compiled MuJoCo loop."""
    robot = robots["position"]
    kw = {"plant_kw": {"torque_noise": 2.0, "seed": 7}, "ctrl_kw": {"tau_in": 0.01,
          "tau_gain": 0.02}}  # fmt: skip
    slow, ps = run(robot, "rrbsi-afstik", "python", **kw)
    fast, pf = run(robot, "rrbsi-afstik", "auto", **kw)
    assert_same(fast, slow, pf, ps)
    assert np.ptp(slow.kp) > 0


def test_divergence_is_the_readable_one(robots):
    robot = robots["position"]
    slow, ps = run(robot, "cik", "python", error_bound=2e-4)
    fast, pf = run(robot, "cik", "fast", error_bound=2e-4)
    assert slow.status == "diverged"
    assert_same(fast, slow, pf, ps)


def test_auto_falls_back_with_a_reason(robots):
    robot = robots["position"]
    ctrl = make_controller("cik", robot)
    plant = MujocoPlant(robot)
    assert unsupported_reason(ctrl, robot, plant) == ""
    # actuator limits and a measurement delay have a compiled form (the run below)
    act = ActuatorLimits(np.full(7, 10.0), np.full(7, 1e3))
    traj = path_for_robot(robot, robot.q_ref, "figure-eight")
    res = simulate(ctrl, traj, robot.q_ref, duration=0.01, plant=plant, actuators=act,
                   delay_steps=2)  # fmt: skip
    assert res.meta["backend"] == "fast"
    model = compile_model(urdf_for_mujoco(robot), "panda")
    other = MujocoPlant(robot, inverse_dynamics=MujocoInverse(model))
    assert "MujocoInverse" in unsupported_reason(ctrl, robot, other)
    res = simulate(ctrl, traj, robot.q_ref, duration=0.01, plant=other)
    assert res.meta["backend"] == "lean"  # no compiled loop: the lean loop
    with pytest.raises(InputError, match="MujocoInverse"):
        simulate(ctrl, traj, robot.q_ref, duration=0.01, plant=other, backend="fast")
    arm = planar2()
    arm_ctrl = make_controller("cik", arm)
    arm_plant = MujocoPlant(arm)
    assert "not a URDF robot" in unsupported_reason(arm_ctrl, arm, arm_plant)
    res = simulate(arm_ctrl, FigureEight(), [0.0, 0.9 * np.pi], duration=0.01, plant=arm_plant)
    assert res.meta["backend"] == "lean"
    with pytest.raises(InputError, match="not a URDF robot"):
        simulate(arm_ctrl, FigureEight(), [0.0, 0.9 * np.pi], duration=0.01, plant=arm_plant,
                 backend="fast")  # fmt: skip


def test_measured_on_another_robot_with_noise(robots):
    """x_e measured on a robot with a tool offset (plus noise), torque noise on the plant."""
    from afstik.kinematics.urdf import with_tool_offset

    robot = robots["position"]
    true = with_tool_offset(robot, [0.0, 0.0, 0.03])
    N = 301
    noise = 1e-4 * np.random.default_rng(3).standard_normal((N, 3))
    kw = {"payload": 1.0, "kinematics": true, "torque_noise": 0.2}
    slow, ps = run(robot, "rrbsi-afstik", "python", duration=0.3, plant_kw=kw, noise=noise)
    fast, pf = run(robot, "rrbsi-afstik", "auto", duration=0.3, plant_kw=kw, noise=noise)
    assert_same(fast, slow, pf, ps)
    # the controller saw the true robot's x_e plus the noise, not its model's
    np.testing.assert_allclose(fast.x[0], true.fk(fast.q[0]) + noise[0], rtol=0, atol=1e-12)
    assert np.abs(true.fk(fast.q[0]) - robot.fk(fast.q[0])).max() > 1e-3


def test_continuous_joints_are_refused(robots):
    """q goes to Pinocchio as is: a model whose configuration is not its angles is refused."""
    import types

    import pinocchio as pin

    from afstik.fast.mujoco_loop import config_reason

    model = pin.Model()
    model.addJoint(0, pin.JointModelRUBZ(), pin.SE3.Identity(), "wheel")  # nq 2, nv 1
    assert "continuous" in config_reason(types.SimpleNamespace(model=model))
    assert config_reason(robots["position"]) == ""


# -- actuator limits and measurement delay -------------------------------------------------
#: |qd| <= 0.2 rad/s, |qdd| <= 20 rad/s^2: on this path both limits act on several joints.
SATURATING = (0.2, 20.0)


def run_limited(robot, method, backend, act, delay, **kw):
    """`run` with ``ActuatorLimits(*act)`` (or none) and ``delay`` samples of delay;
    returns ``(result, plant, actuators)``."""
    a = None if act is None else ActuatorLimits(np.full(7, act[0]), np.full(7, act[1]))
    res, plant = run(robot, method, backend, actuators=a, delay_steps=delay, **kw)
    return res, plant, a


def assert_same_limited(fast, slow, pf, ps, af, as_):
    assert_same(fast, slow, pf, ps)
    assert fast.actuators == slow.actuators
    if as_ is not None:
        np.testing.assert_array_equal(af.qd_saturations, as_.qd_saturations)
        np.testing.assert_array_equal(af.qdd_saturations, as_.qdd_saturations)


@pytest.mark.parametrize(
    "task, method, act, delay",
    [
        ("position", "cik", SATURATING, 0),
        ("position", "rrbsi-afstik", SATURATING, 0),
        ("position", "cik", None, 3),
        ("pose", "rrbsi-afstik", None, 5),
        ("position", "rrbsi-afstik", SATURATING, 4),
        ("pose", "cik", SATURATING, 2),
    ],
)
def test_actuator_limits_and_delay_equal_readable(robots, task, method, act, delay):
    robot = robots[task]
    slow, ps, as_ = run_limited(robot, method, "python", act, delay)
    fast, pf, af = run_limited(robot, method, "auto", act, delay)
    assert_same_limited(fast, slow, pf, ps, af, as_)
    assert fast.actuators["delay_steps"] == delay
    if act is not None:  # both limits were exercised
        assert as_.qd_saturations.sum() > 0 and as_.qdd_saturations.sum() > 0
    if delay:  # the delay changed the run: the controller saw an older state
        ref, _ = run(robot, method, "auto")
        assert np.abs(ref.q - fast.q).max() > 1e-6


def test_delay_with_noise_and_another_robot_equals_readable(robots):
    """Delay, limits, a measured robot with a tool offset and noise: fk on the seen state."""
    from afstik.kinematics.urdf import with_tool_offset

    robot = robots["position"]
    true = with_tool_offset(robot, [0.0, 0.0, 0.03])
    noise = 1e-4 * np.random.default_rng(5).standard_normal((301, 3))
    kw = {"plant_kw": {"payload": 1.0, "kinematics": true, "torque_noise": 0.2}, "noise": noise,
          "duration": 0.3}  # fmt: skip
    slow, ps, as_ = run_limited(robot, "rrbsi-afstik", "python", SATURATING, 3, **kw)
    fast, pf, af = run_limited(robot, "rrbsi-afstik", "auto", SATURATING, 3, **kw)
    assert_same_limited(fast, slow, pf, ps, af, as_)
    np.testing.assert_allclose(fast.e_true, slow.e_true, rtol=0, atol=TOL)
    # at sample 5 the controller saw the true robot's x_e at the state of sample 2
    np.testing.assert_allclose(fast.x[5], true.fk(fast.q[2]) + noise[5], rtol=0, atol=1e-12)


def test_divergence_under_delay_is_the_readable_one(robots):
    robot = robots["position"]
    slow, ps, as_ = run_limited(robot, "cik", "python", SATURATING, 6, error_bound=2e-4)
    fast, pf, af = run_limited(robot, "cik", "fast", SATURATING, 6, error_bound=2e-4)
    assert slow.status == "diverged"
    assert_same_limited(fast, slow, pf, ps, af, as_)


def test_constrained_step_with_actuator_limits_and_delay_equals_readable(robots):
    """The QP step (given the actuator limits as rows) on the delayed state."""
    pytest.importorskip("daqp")
    robot = robots["position"]
    kw = {"ctrl_kw": {"inverse": "qp"}, "duration": 0.3}
    slow, ps, as_ = run_limited(robot, "cik", "python", SATURATING, 2, **kw)
    fast, pf, af = run_limited(robot, "cik", "fast", SATURATING, 2, **kw)
    assert_same_limited(fast, slow, pf, ps, af, as_)
    for key in ("steps", "held_steps", "active_steps", "solver_failures"):
        assert fast.constraints[key] == slow.constraints[key], key


@pytest.mark.parametrize("name", ["train", "test", "ood"])
def test_every_panda_mujoco_scenario_is_compiled(name):
    """Every tuning scenario on the MuJoCo Panda, built as the tuning objective builds it,
    has a compiled loop (saturation and delay classes included)."""
    from afstik.fast import mujoco_loop
    from afstik.spec.build import build_run
    from afstik.tuning.scenarios import scenario_set

    scenarios = scenario_set(name, "panda", plant="mujoco")
    limited = 0
    for s in scenarios:
        b = build_run(s.scenario)
        assert b.dynamics is not None, s.name
        why = mujoco_loop.unsupported_reason(b.controller, b.plant, b.dynamics, b.limits)
        assert why == "", f"{s.name}: {why}"
        limited += b.plant_limited
    assert limited > 0  # the set has saturation or delay scenarios
