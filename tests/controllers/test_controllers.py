import numpy as np
import pytest

from afstik.controllers import METHODS, make_controller
from afstik.errors import InputError
from afstik.kinematics import planar2, planar3


def _hold(ctrl, arm, q, target, steps, dt=1e-3):
    qd = np.zeros(arm.n_joints)
    z = np.zeros(arm.n_axes)
    errs = []
    for _ in range(steps):
        qdd = ctrl.step(q, qd, target, z, z, dt)
        errs.append(ctrl.e.copy())
        q, qd = q + dt * qd + 0.5 * dt**2 * qdd, qd + dt * qdd
    return np.array(errs)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("make_arm", [planar2, planar3])
def test_every_method_converges_on_a_point(method, make_arm):
    arm = make_arm()
    q = np.array([0.3, 1.2, -0.4][: arm.n_joints])
    target = arm.fk(q) + np.r_[0.02, -0.01, 0.01][: arm.n_axes]
    ctrl = make_controller(method, arm)
    errs = _hold(ctrl, arm, q, target, 8000)
    assert np.abs(errs[-1]).max() < 1e-4
    assert ctrl.kp.shape == (arm.n_axes,) and np.all(ctrl.kp > 0)


def test_cik_error_dynamics_follow_eq_12():
    """e'' + Kd e' + Kp e = 0 with an exact model (to the ZOH discretisation)."""
    arm = planar2()
    kp, kd = 40.0, 13.0  # distinct real poles
    ctrl = make_controller("cik", arm, "exact", kp=kp, kd=kd)
    q = np.array([0.3, 1.2])
    e0 = np.array([0.01, -0.02])
    dt = 1e-4
    errs = _hold(ctrl, arm, q, arm.fk(q) + e0, 5000, dt=dt)
    t = np.arange(5000) * dt
    r1, r2 = np.roots([1, kd, kp])
    # e(0) = e0, e'(0) = 0
    c1 = -r2 / (r1 - r2)
    c2 = r1 / (r1 - r2)
    analytic = (c1 * np.exp(r1 * t) + c2 * np.exp(r2 * t))[:, None] * e0
    assert np.abs(errs - analytic).max() < 2e-3 * np.abs(e0).max()


def test_fuzzy_gains_follow_the_supervisor():
    arm = planar2()
    ctrl = make_controller("rrbsi-afstik", arm)
    q = np.array([0.3, 1.2])
    ctrl.step(q, np.zeros(2), arm.fk(q) + [0.05, 0.0], np.zeros(2), np.zeros(2), 1e-3)
    expected, _ = ctrl.supervisor.gains(ctrl.e, ctrl.e_dot)
    assert np.allclose(ctrl.kp, expected)
    assert ctrl.kp[0] > ctrl.kp[1]  # larger error, larger gain


def test_measured_x_overrides_model():
    arm = planar2()
    ctrl = make_controller("cik", arm)
    q = np.array([0.3, 1.2])
    x_meas = arm.fk(q) + [0.01, 0.0]
    ctrl.step(q, np.zeros(2), arm.fk(q), np.zeros(2), np.zeros(2), 1e-3, x=x_meas)
    assert np.allclose(ctrl.e, [-0.01, 0.0])


def test_csosm_integrator_resets():
    arm = planar2()
    ctrl = make_controller("csosm-aik", arm)
    q = np.array([0.3, 1.2])
    ctrl.step(q, np.zeros(2), arm.fk(q) + 0.01, np.zeros(2), np.zeros(2), 1e-3)
    assert np.any(ctrl.w != 0)
    ctrl.reset()
    assert np.all(ctrl.w == 0)


def test_controller_does_not_know_the_robot():
    """A controller built on one model drives any model of the same task size."""
    from afstik.kinematics import PlanarArm

    arm = PlanarArm([0.7, 0.5, 0.3], task="position")
    q0 = np.array([0.2, 0.9, 0.4])
    errs = _hold(make_controller("afstik", arm), arm, q0, arm.fk(q0) + [0.03, -0.02], 8000)
    assert np.abs(errs[-1]).max() < 1e-4


@pytest.mark.parametrize(
    "kwargs,field",
    [
        ({"method": "pid"}, "method"),
        ({"method": "cik", "kp": -1.0}, "kp"),
        ({"method": "cik", "kd": [1.0, 2.0, 3.0]}, "kd"),
        ({"method": "csosm-aik", "ki": np.nan}, "ki"),
    ],
)
def test_bad_parameters(kwargs, field):
    with pytest.raises(InputError, match=field):
        make_controller(model=planar2(), **kwargs)
