import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from afstik.sim.metrics import settling_time, tracking_metrics, trapezoid


def test_analytic_integrals():
    t = np.linspace(0, 2.0, 20001)
    e = np.stack([np.exp(-t), -0.5 * np.ones_like(t)], axis=1)
    m = tracking_metrics(t, e, ("x", "y"), transient=1.0)
    assert m["IAE"]["x"] == pytest.approx(1 - np.exp(-2), rel=1e-7)
    assert m["ISE"]["x"] == pytest.approx((1 - np.exp(-4)) / 2, rel=1e-7)
    assert m["ITAE"]["x"] == pytest.approx(1 - 3 * np.exp(-2), rel=1e-7)
    assert m["IAE"]["y"] == pytest.approx(1.0)
    assert m["ITAE"]["y"] == pytest.approx(1.0)
    assert m["max_abs_error"]["x"] == pytest.approx(1.0)
    assert m["rms_after_transient"]["y"] == pytest.approx(0.5)


@given(st.lists(st.floats(-1, 1), min_size=2, max_size=40))
def test_trapezoid_matches_numpy(y):
    y = np.array(y)
    t = np.linspace(0, 1, len(y))
    assert trapezoid(y, t) == pytest.approx(np.trapezoid(y, t), abs=1e-12)


def test_settling_time():
    t = np.arange(6) * 1.0
    assert settling_time(t, np.array([1, 1, 0.0, 1, 0, 0]), 0.5) == 4.0
    assert settling_time(t, np.zeros(6), 0.5) == 0.0
    assert np.isnan(settling_time(t, np.array([0, 0, 0, 0, 0, 1.0]), 0.5))


def test_gain_metrics_after_the_transient():
    from afstik.sim.metrics import GAIN_METRIC_NAMES, gain_metrics

    t = np.arange(0.0, 3.0, 0.5)  # 0 .. 2.5 s: the late samples are 2.0, 2.5
    kp = np.array([[1.0, 450.0], [9.0, 450.0], [5.0, 450.0], [0.0, 450.0], [4.0, 450.0],
                   [6.0, 450.0]])  # fmt: skip
    g = gain_metrics(t, kp, 2 * kp, ("x", "y"), transient=2.0)
    assert set(g) == set(GAIN_METRIC_NAMES)
    assert g["kp_sd"] == {"x": 1.0, "y": 0.0}  # fixed gains: exactly 0
    assert g["kp_tv_per_s"] == {"x": 2.0 / 0.5, "y": 0.0}
    assert g["kd_sd"]["x"] == 2.0 and g["kd_tv_per_s"]["x"] == 8.0
    short = gain_metrics(t, kp, kp, ("x", "y"), transient=2.5)
    assert short["kp_sd"]["x"] == 0.0 and np.isnan(short["kp_tv_per_s"]["x"])
    assert np.isnan(gain_metrics(t, kp, kp, ("x", "y"), transient=9.0)["kd_sd"]["y"])
