"""The one-pass compiled metrics against the numpy functions they replace."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from afstik.fast.run_metrics import OUT_NAMES, run_metrics
from afstik.sim.metrics import gain_metrics, tracking_metrics


def _numpy(t, e, kp, kd, axes, transient=2.0, settle_tol=1e-3):
    return tracking_metrics(t, e, axes, transient, settle_tol) | gain_metrics(
        t, kp, kd, axes, transient
    )


def _close(got, ref, rel=1e-12):
    assert list(got) == list(ref)
    for name, per_axis in ref.items():
        assert list(got[name]) == list(per_axis)
        for a, v in per_axis.items():
            g = got[name][a]
            if math.isnan(v):
                assert math.isnan(g), (name, a)
            else:
                assert abs(g - v) <= rel * max(abs(v), 1e-300), (name, a, g, v)


def _run(n, m, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 1e-3
    e = 0.01 * rng.standard_normal((n, m)) * np.exp(-t)[:, None]
    kp = 100.0 + 50.0 * rng.random((n, m))
    kd = 20.0 + 5.0 * rng.random((n, m))
    return t, e, kp, kd, tuple("xyz"[:m])


@pytest.mark.parametrize("m", [1, 2, 3])
def test_equal_to_numpy(m):
    t, e, kp, kd, axes = _run(8001, m)
    _close(run_metrics(t, e, kp, kd, axes), _numpy(t, e, kp, kd, axes))


def test_same_floats_on_two_axes():
    # numpy reduces an (N, 2) array along axis 0 row after row, as the pass does
    t, e, kp, kd, axes = _run(20001, 2, seed=3)
    assert run_metrics(t, e, kp, kd, axes) == _numpy(t, e, kp, kd, axes)


@pytest.mark.parametrize(
    ("transient", "settle_tol"), [(0.0, 1e-3), (2.0, 1e-2), (7.0, 1e-6), (100.0, 1e-3)]
)
def test_cuts_and_bands(transient, settle_tol):
    t, e, kp, kd, axes = _run(8001, 2, seed=1)
    got = run_metrics(t, e, kp, kd, axes, transient, settle_tol)
    _close(got, _numpy(t, e, kp, kd, axes, transient, settle_tol))


def test_fixed_gains_and_uneven_times():
    t, e, _, _, axes = _run(3001, 2, seed=2)
    t = np.cumsum(np.r_[0.0, np.random.default_rng(4).uniform(5e-4, 2e-3, len(t) - 1)])
    kp, kd = np.full_like(e, 100.0), np.full_like(e, 20.0)
    got = run_metrics(t, e, kp, kd, axes)
    _close(got, _numpy(t, e, kp, kd, axes))
    assert got["kp_sd"] == {"x": 0.0, "y": 0.0} and got["kd_tv_per_s"] == {"x": 0.0, "y": 0.0}


def test_a_nan_row_as_numpy():
    # a diverged run's last row: nan is not above the settling band, max and sums are nan
    t, e, kp, kd, axes = _run(5001, 2, seed=5)
    e[-1, 0] = np.nan
    kp[-1, 1] = np.nan
    _close(run_metrics(t, e, kp, kd, axes), _numpy(t, e, kp, kd, axes))


@pytest.mark.parametrize("n", [0, 1, 2, 3])
def test_short_runs(n):
    t, e, kp, kd, axes = _run(n, 2)
    with warnings.catch_warnings():  # numpy's mean and std of nothing warn
        warnings.simplefilter("ignore")
        ref = _numpy(t, e, kp, kd, axes, transient=0.0)
        got = run_metrics(t, e, kp, kd, axes, transient=0.0)
    _close(got, ref)


def test_names_are_the_documents():
    t, e, kp, kd, axes = _run(100, 2)
    assert tuple(run_metrics(t, e, kp, kd, axes)) == OUT_NAMES
