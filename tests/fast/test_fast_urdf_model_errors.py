"""URDF model errors (joint offsets, Jacobian error, tool offset): compiled equals readable.

The controller's model evaluates the robot at ``q - delta`` and scales ``J, Jdot``
by ``S``; the plant (and what is measured) is the true robot. The compiled URDF
step, the compiled MuJoCo loop and ``FastStep`` hand Pinocchio the model's angles,
and must give the readable loop's time series to 1e-9.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pinocchio")

from afstik.controllers import make_controller  # noqa: E402
from afstik.fast.urdf_loop import unsupported_reason  # noqa: E402
from afstik.fast.urdf_step import is_urdf_model, joint_offsets_of  # noqa: E402
from afstik.fast.user_step import FastStep  # noqa: E402
from afstik.kinematics.urdf import load_robot  # noqa: E402
from afstik.paths.spatial import path_for_robot  # noqa: E402
from afstik.sim.uncertainty import JointOffsetModel, PerturbedJacobian, Uncertainty  # noqa: E402
from afstik.spec.build import build_run  # noqa: E402
from afstik.spec.run import RunSpec  # noqa: E402

FIELDS = ("t", "q", "qd", "x_d", "x", "e", "e_dot", "kp", "kd", "damping")
TOL = 1e-9
PANDA_OFF = (0.02, -0.015, 0.01, 0.025, -0.02, 0.015, -0.03)
UR5_OFF = (0.02, -0.015, 0.01, 0.025, -0.02, 0.015)


def _assert_same(fast, slow, extra=()):
    assert fast.meta["backend"] == "fast" and slow.meta["backend"] == "python"
    assert (fast.status, fast.reason) == (slow.status, slow.reason)
    for f in FIELDS + tuple(extra):
        a, b = getattr(fast, f), getattr(slow, f)
        assert a.shape == b.shape, f
        scale = max(1.0, float(np.nanmax(np.abs(b)))) if f in ("kp", "kd", "tau") else 1.0
        np.testing.assert_allclose(a, b, rtol=0, atol=TOL * scale, err_msg=f)


def _both(spec: RunSpec):
    fast = build_run(spec).simulate(backend="fast")
    slow = build_run(spec).simulate(backend="python")
    return fast, slow


@pytest.mark.parametrize(
    "spec",
    [
        RunSpec(robot="panda", method="rrbsi-afstik", duration=0.4,
                uncertainty={"joint_offsets": PANDA_OFF, "jacobian_error": 0.1, "seed": 3}),
        RunSpec(robot="panda", method="cik", task="pose", duration=0.4,
                uncertainty={"joint_offsets": PANDA_OFF}),
        RunSpec(robot="panda", method="rrbsi-afstik", task="pose", orientation_error="approx",
                duration=0.4, uncertainty={"jacobian_error": 0.15, "seed": 1}),
        RunSpec(robot="ur5", method="rrbsi-afstik", task="pose", duration=0.4,
                tool_offset=(0.0, 0.0, 0.03),
                uncertainty={"joint_offsets": UR5_OFF, "jacobian_error": 0.05, "seed": 2}),
        RunSpec(robot="panda", method="rrbsi-afstik", limits="avoid", duration=0.4,
                tool_offset=(0.01, 0.0, 0.02), uncertainty={"joint_offsets": PANDA_OFF}),
    ],
    ids=["panda-position", "panda-pose", "panda-pose-jacobian", "ur5-pose-tool", "panda-avoid"],
)  # fmt: skip
def test_compiled_urdf_step_equals_readable(spec):
    fast, slow = _both(spec)
    _assert_same(fast, slow)
    assert slow.status == "ok"


def test_the_errors_change_the_run_and_the_plant_is_measured():
    """Joint offsets and the Jacobian error are not silently dropped by either loop."""
    base = RunSpec(robot="panda", method="cik", duration=0.4)
    nominal = build_run(base).simulate(backend="fast")
    off = RunSpec(**{**base.to_dict(), "uncertainty": {"joint_offsets": PANDA_OFF}})
    jac = RunSpec(**{**base.to_dict(), "uncertainty": {"jacobian_error": 0.2, "seed": 1}})
    for spec in (off, jac):
        b = build_run(spec)
        res = b.simulate(backend="fast")
        assert np.abs(res.e - nominal.e).max() > 1e-5
        robot = b.kinematics
        # x is measured on the true robot at the true angles
        np.testing.assert_allclose(res.x[-1], robot.fk(res.q[-1]), atol=1e-12)


def test_mujoco_loop_equals_readable():
    pytest.importorskip("mujoco")
    spec = RunSpec(robot="panda", method="rrbsi-afstik", plant="mujoco", payload=1.0,
                   duration=0.3, tool_offset=(0.0, 0.0, 0.02),
                   uncertainty={"joint_offsets": PANDA_OFF, "jacobian_error": 0.1,
                                "seed": 5})  # fmt: skip
    bf, bs = build_run(spec), build_run(spec)
    fast, slow = bf.simulate(backend="fast"), bs.simulate(backend="python")
    _assert_same(fast, slow, extra=("tau",))
    np.testing.assert_allclose(bf.dynamics.qacc, bs.dynamics.qacc, rtol=0, atol=TOL * 100)
    pose = RunSpec(**{**spec.to_dict(), "task": "pose", "tool_offset": None})
    fast, slow = _both(pose)
    _assert_same(fast, slow, extra=("tau",))


def test_fast_step_evaluates_the_model_at_its_angles():
    robot = load_robot("panda", task="pose")
    model = Uncertainty(joint_offsets=PANDA_OFF, jacobian_error=0.1, seed=2).miscalibrated(robot)
    assert type(model) is PerturbedJacobian and type(model.base) is JointOffsetModel
    readable = make_controller("rrbsi-afstik", model)
    compiled = make_controller("rrbsi-afstik", model, backend="auto")
    assert isinstance(compiled, FastStep)
    traj = path_for_robot(robot, robot.q_ref, "figure-eight")
    x_d, xd_d, xdd_d = traj.evaluate(np.array([0.0, 0.01]))
    q, qd = robot.q_ref + 0.01, np.full(7, 0.05)
    for k in range(2):
        x = robot.fk(q)  # measured on the true robot
        a = readable.step(q, qd, x_d[k], xd_d[k], xdd_d[k], 1e-3, x=x)
        b = compiled.step(q, qd, x_d[k], xd_d[k], xdd_d[k], 1e-3, x=x)
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-9 * max(1.0, np.abs(a).max()))
        # without a measurement both use the model's own k(q - delta)
        a = readable.step(q, qd, x_d[k], xd_d[k], xdd_d[k], 1e-3)
        b = compiled.step(q, qd, x_d[k], xd_d[k], xdd_d[k], 1e-3)
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-9 * max(1.0, np.abs(a).max()))
        q = q + 1e-3 * qd


def test_models_the_compiled_step_recognises():
    robot = load_robot("ur5")
    off = JointOffsetModel(robot, UR5_OFF)
    S = np.full((3, 6), 1.1)
    for model, offsets in ((off, UR5_OFF), (PerturbedJacobian(off, S), UR5_OFF),
                           (PerturbedJacobian(robot, S), None), (robot, None)):  # fmt: skip
        assert is_urdf_model(model)
        assert unsupported_reason(make_controller("cik", model)) == ""
        got = joint_offsets_of(model)
        assert (got is None) if offsets is None else np.allclose(got, offsets)
    # J of the wrapped model: S times the robot's J at q - delta
    q = robot.q_ref + 0.1
    np.testing.assert_allclose(
        PerturbedJacobian(off, S).jacobian(q), S * robot.jacobian(q - np.array(UR5_OFF)), atol=0
    )


def test_a_user_urdf_with_continuous_joints():
    """A URDF file (Kinova, two continuous joints): compiled equals readable; on MuJoCo the
    wrapped model is still seen to need the (cos, sin) configuration, so auto falls back."""
    from afstik.fast.mujoco_loop import config_reason
    from afstik.kinematics.urdf import example_robot_data_root

    urdf = str(example_robot_data_root() / "kinova_description/robots/kinova.urdf")
    unc = {"joint_offsets": UR5_OFF, "jacobian_error": 0.1, "seed": 1}
    spec = RunSpec(robot=urdf, method="rrbsi-afstik", duration=0.3, uncertainty=unc)
    b = build_run(spec)
    assert b.kinematics.continuous.any() and type(b.controller.model) is PerturbedJacobian
    fast, slow = _both(spec)
    _assert_same(fast, slow)
    assert "continuous" in config_reason(b.controller.model)
    assert not isinstance(make_controller("cik", b.controller.model, backend="auto"), FastStep)
