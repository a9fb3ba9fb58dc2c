"""Honest status: runs held at their limits or off the path are ``degraded``, exit code 3."""

import json

import numpy as np

from afstik.cli import main
from afstik.cli.common import EXIT_DEGRADED, EXIT_DIVERGED, EXIT_OK, EXIT_USAGE
from afstik.sim.result import DEGRADED_ERROR, SimulationResult, degradation


def _result(n=11, e=0.0, clamps=None):
    t = np.arange(n) * 0.5  # 0 .. 5 s
    z = np.zeros((n, 1))
    return SimulationResult(
        t=t, q=z, qd=z, x_d=z, x=z, e=np.full((n, 1), e), e_dot=z, kp=z, kd=z,
        damping=np.zeros(n), axes=("x",), clamps=clamps,
    )  # fmt: skip


def test_degradation_reasons():
    assert degradation(_result()) == ""
    assert "held at its joint limits on 6 of 11" in degradation(_result(), held=range(6))
    assert degradation(_result(), held=range(5)) == ""
    clamps = np.array([[k, 0, 1, 1.1, 1.0] for k in (1, 1, 2, 3, 4, 5, 6)], dtype=float)
    assert "6 of 11" in degradation(_result(clamps=clamps))  # one sample counted once
    assert "RMS |e_x| after the transient" in degradation(_result(e=2 * DEGRADED_ERROR))
    assert degradation(_result(e=0.5 * DEGRADED_ERROR)) == ""


def test_exit_codes_are_distinct():
    assert len({EXIT_OK, EXIT_DIVERGED, EXIT_USAGE, EXIT_DEGRADED}) == 4


def test_panda_mujoco_kp_1e9_without_torque_limits_is_degraded_not_ok(tmp_path, capsys):
    # Clamped at its joint limits on most samples: the state stays bounded, so the
    # divergence test never fires; before this status the run reported ok.
    out = tmp_path / "R"
    argv = ["run", "--robot", "panda", "--plant", "mujoco", "--method", "cik", "--kp", "1e9",
            "--torque-limits", "off", "--duration", "0.3", "--out", str(out)]  # fmt: skip
    assert main(argv) == EXIT_DEGRADED
    assert "run degraded (held at its joint limits" in capsys.readouterr().err
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["status"] == "degraded" and doc["reason"].startswith("held at its joint limits")


def test_planar_qp_run_writes_constraint_counts(tmp_path):
    out = tmp_path / "R"
    argv = ["run", "--robot", "planar2", "--inverse", "qp", "--qdd-max", "20",
            "--duration", "0.5", "--out", str(out)]  # fmt: skip
    assert main(argv) == EXIT_OK
    doc = json.loads((out / "metrics.json").read_text())
    c = doc["constraints"]
    assert c["active_steps"]["acceleration"] > 0 and c["solver_failures"] == 0
    assert c["solve_time_s"]["total"] > 0 and c["steps"] == doc["samples"]
    assert sum(doc["actuators"]["qdd_saturations"].values()) == 0


def test_batch_and_tune_count_an_off_path_run_as_not_ok():
    from afstik.studies.batch import Scenario, run_batch
    from afstik.tuning.objective import _score

    # started 0.5 rad off with weak gains (e'' + e' + e = 0): finishes, still far off at 2 s
    runs = [Scenario(duration=3.0), Scenario(duration=3.0, method="cik", kp=1.0, kd=1.0,
                                             q0=(0.5, 0.9 * 3.141592653589793 - 0.5))]  # fmt: skip
    res = run_batch(runs)
    assert [d["status"] for d in res.runs] == ["ok", "degraded"]
    assert "after the transient" in res.runs[1]["reason"]
    assert res.counts == {"ok": 1, "degraded": 1}
    assert _score(res.runs[1], "IAE") == float("inf")  # tuning scores it as it scores divergence
