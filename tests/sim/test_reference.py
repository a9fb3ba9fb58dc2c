"""The desired path a run samples, and a whole run against numpy's path and metrics."""

from __future__ import annotations

import numpy as np
import pytest

import afstik
from afstik.paths.planar import ButterflyPrinted, FigureEight
from afstik.sim.metrics import gain_metrics, tracking_metrics
from afstik.sim.reference import desired_path
from afstik.studies.experiments import EXPERIMENTS


def test_coded_and_uncoded_paths():
    t = np.arange(1001) * 1e-3
    for traj in (FigureEight(), ButterflyPrinted()):
        for a, b in zip(desired_path(traj, t), traj.evaluate(t), strict=True):
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("method", ["cik", "rrbsi-afstik"])
@pytest.mark.parametrize("backend", ["fast", "python"])
def test_run_equals_the_numpy_route(method, backend):
    exp = EXPERIMENTS["planar2"]
    traj = exp.path()
    ctrl = afstik.make_controller(method, exp.kinematics())
    duration = 80.0 if backend == "fast" else 3.0
    res = afstik.simulate(ctrl, traj, exp.q0, duration=duration, backend=backend)
    x_d = traj.evaluate(res.t)[0]
    np.testing.assert_allclose(res.x_d, x_d, rtol=1e-12, atol=1e-12)
    ref = tracking_metrics(res.t, res.e, res.axes) | gain_metrics(res.t, res.kp, res.kd, res.axes)
    got = res.metrics()
    assert list(got) == list(ref)
    for name in ref:
        for a, v in ref[name].items():
            assert got[name][a] == pytest.approx(v, rel=1e-12, abs=1e-300, nan_ok=True)
