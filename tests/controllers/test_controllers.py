import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from afstik.controllers import METHODS, make_controller
from afstik.controllers.fuzzy import FuzzySelfTuningCIK
from afstik.errors import InputError
from afstik.fuzzy.supervisor import FuzzySupervisor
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


# -- the filtered supervisor (tau_in, tau_gain) ---------------------------------------
_taus = st.sampled_from([0.0, 1e-4, 0.003, 0.05, 1.0])
_signal = st.lists(st.tuples(st.floats(-0.3, 0.3), st.floats(-3.0, 3.0)), min_size=1, max_size=40)


def _filtered(method, tau_in, tau_gain):
    from afstik.fuzzy.spec import paper_spec

    spec = paper_spec(method, tau_in=tau_in, tau_gain=tau_gain)
    return FuzzySelfTuningCIK(planar2(), supervisor=FuzzySupervisor(spec))


@given(st.sampled_from(["afstik", "rrb-afstik", "rrbsi-afstik"]), _taus, _taus, _signal)
def test_filtered_gains_stay_in_the_spec_gain_range(method, tau_in, tau_gain, samples):
    ctrl = _filtered(method, tau_in, tau_gain)
    kp_c, kd_c = ctrl.supervisor.spec.gain_centres()
    for e, ed in samples:
        ctrl.feedback(np.array([e, -e]), np.array([ed, 0.5 * ed]), 1e-3)
        assert np.all(ctrl.kp >= min(kp_c) - 1e-9) and np.all(ctrl.kp <= max(kp_c) + 1e-9)
        assert np.all(ctrl.kd >= min(kd_c) - 1e-9) and np.all(ctrl.kd <= max(kd_c) + 1e-9)


@given(st.sampled_from(["afstik", "rrbsi-afstik"]), _signal)
def test_tau_zero_is_the_unfiltered_supervisor_exactly(method, samples):
    off = _filtered(method, 0.0, 0.0)
    paper = FuzzySelfTuningCIK(off.model, supervisor=FuzzySupervisor(method))
    for e, ed in samples:
        a = off.feedback(np.array([e, e]), np.array([ed, -ed]), 1e-3)
        b = paper.feedback(np.array([e, e]), np.array([ed, -ed]), 1e-3)
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(off.kp, paper.kp)


@given(_taus.filter(bool), _taus.filter(bool), _signal)
def test_reset_clears_the_filter_state(tau_in, tau_gain, samples):
    ctrl = _filtered("rrbsi-afstik", tau_in, tau_gain)
    fresh = _filtered("rrbsi-afstik", tau_in, tau_gain)
    for e, ed in samples:
        ctrl.feedback(np.array([e, e]), np.array([ed, ed]), 1e-3)
    ctrl.reset()
    for e, ed in reversed(samples):
        a = ctrl.feedback(np.array([e, e]), np.array([ed, ed]), 1e-3)
        b = fresh.feedback(np.array([e, e]), np.array([ed, ed]), 1e-3)
        np.testing.assert_array_equal(a, b)
