"""Divergence and numerical faults: the run stops, keeps its samples, says why."""

import numpy as np
import pytest

from afstik import make_controller, planar2, simulate
from afstik.controllers.cik import ConventionalCIK
from afstik.controllers.inverse import ExactInverse
from afstik.kinematics.base import Kinematics
from afstik.paths.planar import Circle
from afstik.sim.simulator import SimulationInterrupted


class _Degenerate(Kinematics):
    """A 2-joint model whose Jacobian is exactly zero: J qdd = b cannot be solved."""

    name, n_joints, axes = "degenerate", 2, ("x", "y")

    def fk(self, q):
        return np.zeros(2)

    def jacobian(self, q):
        return np.zeros((2, 2))

    def jacobian_dot(self, q, qd):
        return np.zeros((2, 2))


def test_singular_matrix_is_a_divergence_not_a_crash():
    ctrl = ConventionalCIK(_Degenerate(), ExactInverse())
    res = simulate(ctrl, Circle(), [0.0, 0.0], duration=0.1)
    assert res.status == "diverged"
    assert res.reason.startswith("t = 0 s:") and "singular" in res.reason
    assert res.n_samples == 0
    assert np.isnan(res.metrics()["settling_time"]["x"])


def test_error_bound_divergence_reports_time_and_quantity():
    arm = planar2()
    ctrl = make_controller("cik", arm, kp=1.0, kd=1.0)
    res = simulate(ctrl, Circle(), [0.3, 1.2], duration=1.0, error_bound=0.05)
    assert res.status == "diverged"
    assert res.reason.startswith("t = 0 s: |e_")
    assert "exceeds the error bound 0.05" in res.reason


def test_non_finite_divergence_keeps_the_samples_before():
    ctrl = make_controller("cik", planar2(), ExactInverse())
    with np.errstate(all="ignore"):
        res = simulate(ctrl, Circle(), [0.0, np.pi], duration=1.0)
    assert res.status == "diverged"
    assert "not finite" in res.reason or "exceeds" in res.reason
    assert 0 < res.n_samples < 1001
    assert res.reason.startswith(f"t = {res.t[-1]:.6g} s")


class _Interrupting(ConventionalCIK):
    def __init__(self, *a, at=10, **kw):
        self.at, self.calls = at, 0
        super().__init__(*a, **kw)

    def feedback(self, e, e_dot, dt):
        self.calls += 1
        if self.calls > self.at:
            raise KeyboardInterrupt
        return super().feedback(e, e_dot, dt)


def test_ctrl_c_hands_over_the_finished_samples():
    ctrl = _Interrupting(planar2(), at=10)
    with pytest.raises(KeyboardInterrupt) as info:
        simulate(ctrl, Circle(), [0.3, 1.2], duration=1.0)
    assert isinstance(info.value, SimulationInterrupted)
    res = info.value.result
    assert res.status == "interrupted" and res.n_samples == 10
    assert np.all(np.isfinite(res.q)) and np.all(np.isfinite(res.e))
    assert "t = 0.01 s" in res.reason


def test_cli_run_saves_partial_result_on_ctrl_c(tmp_path, capsys, monkeypatch):
    import json

    import afstik.sim.simulator as sim
    from afstik.cli import main

    real = sim.simulate

    def interrupted(ctrl, *a, **kw):
        return real(_Interrupting(ctrl.model, at=25), *a, **kw)

    monkeypatch.setattr(sim, "simulate", interrupted)
    code = main(["run", "--robot", "planar2", "--duration", "1", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 130
    assert err.count("\n") == 1 and str(tmp_path) in err and "25 samples" in err
    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert doc["status"] == "interrupted" and doc["samples"] == 25
