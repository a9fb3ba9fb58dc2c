"""The compiled constrained (QP) step on planar arms equals the readable one (the oracle)."""

import numpy as np
import pytest

from afstik import make_controller, simulate
from afstik.constraints import AccelerationLimit, ConstrainedStep, PositionLimit, VelocityLimit
from afstik.controllers.inverse import ExactInverse
from afstik.controllers.nullspace import JointCentring
from afstik.fast import choose_backend, unsupported_reason
from afstik.kinematics import planar2
from afstik.paths.planar import FigureEight
from afstik.sim.actuators import ActuatorLimits
from afstik.sim.limits import JointLimits
from afstik.sim.uncertainty import Uncertainty
from afstik.studies.experiments import CROSSING_METHODS, EXPERIMENTS

pytest.importorskip("daqp")

TOL = 1e-9
#: CSOSM-AIK's rates, as tests/fast/test_fast.py compares them (its sqrt|sigma| term is not
#: Lipschitz at 0: last-bit differences grow there).
RATE_TOL_CSOSM = 1e-5
FIELDS = ("q", "qd", "x", "e", "e_dot", "kp", "kd", "damping")


def _pair(model, path, q0, inverse="qp", method="cik", plant=None, secondary=None, **kw):
    """The same run on the readable and the compiled loop: ``(readable, fast)``."""
    out = []
    for backend in ("python", "fast"):
        inv = inverse() if callable(inverse) else inverse
        ctrl = make_controller(method, model, inverse=inv)
        if secondary is not None:
            ctrl.secondary = secondary()
        res = simulate(ctrl, path, q0, plant=plant, backend=backend, **kw)
        assert res.meta["backend"] == backend
        out.append(res)
    return out


def _same(a, b):
    csosm = a.meta["method"] == "csosm-aik"
    for key in FIELDS:
        x, y = getattr(a, key), getattr(b, key)
        scale = max(1.0, float(np.abs(x).max())) if key in ("kp", "kd") else 1.0
        tol = RATE_TOL_CSOSM if csosm and key in ("qd", "e_dot") else TOL * scale
        assert x.shape == y.shape, key
        assert np.abs(x - y).max() < tol, key
    ca, cb = a.constraints, b.constraints
    for key in ("steps", "held_steps", "active_steps", "active_rows", "solver_failures"):
        assert ca[key] == cb[key], key
    assert ca["first_failures"] == cb["first_failures"]
    assert a.status == b.status and a.reason == b.reason
    assert a.joint_limits == b.joint_limits


@pytest.mark.parametrize("method", [*CROSSING_METHODS, "afstik"])
def test_run_limits_none_equals_readable_and_the_fast_dls_step(method):
    """The crossing study's qp rows: the run gives no limits, so the QP has no rows."""
    exp = EXPERIMENTS["planar2"]
    slow, fast = _pair(exp.kinematics(), exp.path(), exp.q0, method=method, duration=0.4)
    _same(slow, fast)
    assert fast.constraints["steps"] == fast.n_samples and fast.constraints["held_steps"] == 0
    dls = simulate(make_controller(method, exp.kinematics()), exp.path(), exp.q0, duration=0.4)
    assert dls.meta["backend"] == "fast"
    for key in ("q", "e", "kp"):
        assert np.abs(getattr(dls, key) - getattr(fast, key)).max() < TOL


@pytest.mark.parametrize("method", ["cik", "rrbsi-afstik"])
def test_joint_limits_give_active_position_rows_equal_to_readable(method):
    lim = JointLimits([-0.2, -3.0], [3.0, 3.0], [5.0, 5.0], handling="enforce")
    slow, fast = _pair(planar2(), FigureEight(), [0.0, 2.8], method=method, duration=2.0,
                       limits=lim, qd0=[-1.0, 0.0])  # fmt: skip
    _same(slow, fast)
    assert [d["kind"] for d in fast.constraints["limits"]] == ["position", "velocity"]
    assert fast.constraints["active_steps"]["position"] > 0
    assert fast.joint_limits["clamps"] == 0


def test_explicit_limits_and_solver_failures_fall_back_alike():
    """Braking assumed at 50 rad/s^2 next to a 2 rad/s^2 bound: the rows become infeasible."""

    def step():
        return ConstrainedStep([
            PositionLimit([-3.0, -3.0], [0.02, 3.0], braking=50.0),
            AccelerationLimit(2.0, n_joints=2), VelocityLimit(4.0, n_joints=2),
        ])  # fmt: skip

    slow, fast = _pair(planar2(), FigureEight(), [0.0, 2.8], step, duration=0.3,
                       qd0=[1.0, 0.0])  # fmt: skip
    _same(slow, fast)
    assert fast.constraints["solver_failures"] > 0
    assert sum(fast.constraints["active_steps"].values()) > 0


@pytest.mark.parametrize("method", ["cik", "csosm-aik", "rrbsi-afstik"])
def test_pose_task_with_model_errors_noise_and_the_exact_inverse(method):
    exp = EXPERIMENTS["planar3"]
    nominal = exp.kinematics()
    u = Uncertainty(link_errors=(0.02, 0.0, 0.0), tool_extension=0.02,
                    joint_offsets=(0.01, -0.01, 0.005), jacobian_error=0.05, noise_std=1e-4,
                    seed=3)  # fmt: skip
    q0 = np.array(exp.q0)
    q0[2] += 1e-3  # sigma_phi off round-off level (tests/fast/test_fast.py)
    slow, fast = _pair(
        u.model(nominal), exp.path(), q0,
        lambda: ConstrainedStep([AccelerationLimit(10.0, n_joints=3)],
                                unconstrained=ExactInverse()),
        method=method, plant=u.plant(nominal), noise=u.noise(401, 3), duration=0.4,
    )  # fmt: skip
    _same(slow, fast)
    assert np.abs(slow.e_true - fast.e_true).max() < TOL
    assert fast.constraints["active_steps"]["acceleration"] > 0


def test_null_space_centring_on_a_redundant_arm():
    arm = EXPERIMENTS["planar3"].kinematics()
    from afstik.kinematics import PlanarArm

    arm = PlanarArm(arm.a, task="position")
    slow, fast = _pair(arm, FigureEight(), [0.3, 1.2, 0.4], lambda: ConstrainedStep(
        [AccelerationLimit(30.0, n_joints=3)]),
        secondary=lambda: JointCentring([-2.0, -2.0, -2.0], [2.0, 2.5, 2.0]), duration=0.4,
        check_reach=False)  # fmt: skip
    _same(slow, fast)


def test_backend_choice():
    exp = EXPERIMENTS["planar2"]
    for method in CROSSING_METHODS:
        ctrl = make_controller(method, exp.kinematics(), inverse="qp")
        assert unsupported_reason(ctrl) == ""
        assert choose_backend("auto", ctrl) == "fast"
    ctrl = make_controller("cik", exp.kinematics(), inverse="qp")
    act = ActuatorLimits.from_values(qd_max=1.5, qdd_max=15.0, n_joints=2)
    res = simulate(ctrl, FigureEight(), [0.0, 2.8], duration=0.1, actuators=act)
    assert res.meta["backend"] == "python"
    assert "actuator limits" in unsupported_reason(ctrl, plant_limits=True)


def test_a_filtered_supervisor_under_noise():
    """The supervisor's filters (tau_in, tau_gain) in the compiled planar QP step."""
    from afstik.fuzzy.spec import paper_spec

    exp = EXPERIMENTS["planar2"]
    nominal = exp.kinematics()
    u = Uncertainty(noise_std=2e-4, seed=5)
    spec = paper_spec("rrbsi-afstik", tau_in=0.005, tau_gain=0.01)
    lim = JointLimits([-3.0, 0.5], [3.0, 3.0], [4.0, 4.0], "enforce")
    out = []
    for backend in ("python", "fast"):
        ctrl = make_controller("rrbsi-afstik", nominal, inverse="qp", supervisor=spec)
        res = simulate(ctrl, exp.path(), exp.q0, plant=u.plant(nominal), backend=backend,
                       noise=u.noise(401, 2), duration=0.4,
                       limits=lim)  # fmt: skip
        assert res.meta["backend"] == backend
        out.append(res)
    _same(*out)
    assert np.ptp(out[1].kp) > 0  # the gains moved: the filter state was exercised
