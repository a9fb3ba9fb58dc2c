"""Actuator limits and measurement delay (afstik.sim.actuators) in the readable loop."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import afstik
from afstik.errors import InputError
from afstik.sim.actuators import (
    ActuatorLimits,
    MeasurementDelay,
    check_delay_steps,
    joint_limit_vector,
)
from afstik.studies.scenarios import SCENARIOS

FIELDS = ("t", "q", "qd", "x_d", "x", "e", "e_dot", "kp", "kd", "damping")
finite = st.floats(-1e3, 1e3, allow_nan=False)
limit = st.floats(1e-3, 1e3, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.tuples(limit, limit, st.floats(0, 1), finite, finite), min_size=1, max_size=4),
    st.sampled_from([1e-4, 1e-3, 1e-2]),
)
def test_one_step_respects_both_limits(rows, dt):
    vmax = np.array([r[0] for r in rows])
    amax = np.array([r[1] for r in rows])
    qd = np.array([(2 * r[2] - 1) * r[0] for r in rows])  # within the velocity limit
    qdd = np.array([r[3] for r in rows])
    q = np.array([r[4] for r in rows])
    lim = ActuatorLimits(vmax, amax)
    a = lim.saturate(qd, qdd, dt)
    assert np.all(np.abs(a) <= amax)
    q1, qd1 = ActuatorLimits(vmax, amax).step(q, qd, qdd, dt)
    assert np.all(np.abs(qd1) <= vmax)
    # the position update integrates the applied acceleration exactly
    np.testing.assert_allclose(q1, q + dt * qd + 0.5 * dt * dt * a, rtol=0, atol=1e-12)
    # a command within both limits is applied unchanged and not counted
    inside = (np.abs(qdd) <= amax) & (qdd >= (-vmax - qd) / dt) & (qdd <= (vmax - qd) / dt)
    assert np.array_equal(a[inside], qdd[inside])
    assert np.all(lim.qdd_saturations == (np.abs(qdd) > amax))
    assert np.all(lim.qdd_saturations + lim.qd_saturations >= (a != qdd))


def test_velocity_limit_within_a_step():
    lim = ActuatorLimits([1.0], [np.inf])
    # 0.9 rad/s, commanded 500 rad/s^2 over 1 ms: only 100 rad/s^2 fit below 1 rad/s
    q, qd = lim.step(np.zeros(1), np.array([0.9]), np.array([500.0]), 1e-3)
    assert qd[0] == pytest.approx(1.0, abs=1e-15) and qd[0] <= 1.0
    assert q[0] == pytest.approx(0.9e-3 + 0.5e-6 * 100.0, rel=1e-12)
    assert lim.qd_saturations.tolist() == [1] and lim.qdd_saturations.tolist() == [0]


def _circle_run(method="cik", backend="python", **kw):
    sc = SCENARIOS["p2-exact"]
    q0, qd0 = sc.initial_state()
    ctrl = afstik.make_controller(method, sc.model())
    return afstik.simulate(ctrl, sc.path, q0, qd0=qd0, backend=backend, **kw)


@settings(max_examples=8, deadline=None)
@given(
    st.floats(0.5, 3.0),
    st.floats(1.0, 3.0),
    st.sampled_from(["cik", "rrbsi-afstik", "csosm-aik"]),
    st.sampled_from(["python", "fast"]),
)
def test_saturated_runs_never_exceed_the_limits(vmax, amax, method, backend):
    lim = ActuatorLimits.from_values(vmax, amax, n_joints=2)
    # start 5 cm off the path: a transient that asks for more than the limits
    sc = SCENARIOS["p2-exact"]
    q0, _ = sc.initial_state()
    ctrl = afstik.make_controller(method, sc.model())
    res = afstik.simulate(ctrl, sc.path, q0 + [0.05, -0.05], duration=0.5, actuators=lim,
                          backend=backend)  # fmt: skip
    assert res.status == "ok"
    assert np.all(np.abs(res.qd) <= vmax)
    qdd_applied = np.diff(res.qd, axis=0) / 1e-3
    assert np.all(np.abs(qdd_applied) <= amax * (1 + 1e-9) + 1e-9)
    counts = res.actuators["qdd_saturations"] | res.actuators["qd_saturations"]
    assert sum(res.actuators["qdd_saturations"].values()) > 0, counts


@pytest.mark.parametrize("backend", ["python", "fast"])
def test_infinite_limits_and_zero_delay_equal_the_plain_run(backend):
    plain = _circle_run(backend=backend, duration=0.5)
    inf = ActuatorLimits.from_values(np.inf, [np.inf, np.inf], n_joints=2)
    for kw in ({"actuators": inf}, {"delay_steps": 0}, {"actuators": inf, "delay_steps": 0}):
        res = _circle_run(backend=backend, duration=0.5, **kw)
        for f in FIELDS:
            assert np.array_equal(getattr(res, f), getattr(plain, f)), (kw, f)
    assert inf.qd_saturations.tolist() == [0, 0] and inf.qdd_saturations.tolist() == [0, 0]


@pytest.mark.parametrize("k", [1, 2])
def test_delayed_measurement_is_the_state_k_samples_ago(k):
    res = _circle_run(delay_steps=k, duration=0.3)
    arm = afstik.planar2()
    # x is measured from the state k samples ago, the initial state before that
    seen = np.vstack([np.repeat(res.q[:1], k, axis=0), res.q[:-k]])
    seen_qd = np.vstack([np.repeat(res.qd[:1], k, axis=0), res.qd[:-k]])
    x = np.array([arm.fk(q) for q in seen])
    np.testing.assert_allclose(res.x, x, rtol=0, atol=1e-15)
    assert res.status == "ok"
    _, xd_d, _ = SCENARIOS["p2-exact"].path.evaluate(res.t)
    ed = xd_d - np.einsum("kij,kj->ki", np.array([arm.jacobian(q) for q in seen]), seen_qd)
    np.testing.assert_allclose(res.e_dot, ed, rtol=0, atol=1e-12)
    assert res.summary()["settings"]["delay_steps"] == k
    assert res.summary()["actuators"]["delay_s"] == pytest.approx(k * 1e-3)


def test_delay_buffer():
    d = MeasurementDelay(3)
    d.reset(np.array([9.0]), np.array([-9.0]))
    seen = [d.measure(np.array([float(i)]), np.array([-float(i)])) for i in range(6)]
    assert [float(q[0]) for q, _ in seen] == [9.0, 9.0, 9.0, 0.0, 1.0, 2.0]
    assert [float(qd[0]) for _, qd in seen] == [-9.0, -9.0, -9.0, 0.0, -1.0, -2.0]


def test_metrics_json_records_the_clamps(tmp_path):
    lim = ActuatorLimits.from_values(None, 3.0, n_joints=2)
    sc = SCENARIOS["p2-exact"]
    q0, _ = sc.initial_state()  # at rest on a moving path: the first steps saturate
    ctrl = afstik.make_controller("cik", sc.model())
    res = afstik.simulate(ctrl, sc.path, q0, duration=0.5, actuators=lim)
    res.save(tmp_path)
    import json

    doc = json.loads((tmp_path / "metrics.json").read_text())
    act = doc["actuators"]
    assert act["qd_max"] == [None, None] and act["qdd_max"] == [3.0, 3.0]
    assert act["qdd_saturations"]["q1"] > 0 and act["qd_saturations"] == {"q1": 0, "q2": 0}
    assert doc["settings"]["delay_steps"] == 0


@pytest.mark.parametrize(
    "value,n,ok",
    [(2.0, 3, [2.0] * 3), ([1, 2], 2, [1.0, 2.0]), ([5], 2, [5.0, 5.0]), (None, 1, [np.inf]),
     ([1, np.inf], 2, [1.0, np.inf]), (0.0, 2, None), (-1, 2, None), ([1, 2, 3], 2, None),
     ("2", 2, None), (True, 2, None), ([np.nan, 1], 2, None)],
)  # fmt: skip
def test_limit_vectors(value, n, ok):
    if ok is None:
        with pytest.raises(InputError, match="^qdd_max: got .*one per joint$"):
            joint_limit_vector("qdd_max", value, n)
    else:
        assert joint_limit_vector("qdd_max", value, n).tolist() == ok


def test_bad_delay_and_start_are_refused():
    for bad in (-1, 1.5, "2", True, 10**7):
        with pytest.raises(InputError, match="^delay_steps: got"):
            check_delay_steps("delay_steps", bad)
    assert check_delay_steps("d", 3.0) == 3
    lim = ActuatorLimits.from_values(0.1, None, n_joints=2)
    with pytest.raises(InputError, match="^qd0: got .*qd_max"):
        _circle_run(actuators=lim, duration=0.1)  # starts moving at 0.37 rad/s
    with pytest.raises(InputError, match="^actuators"):
        _circle_run(actuators=ActuatorLimits.from_values(1, 1, n_joints=3), duration=0.1)
