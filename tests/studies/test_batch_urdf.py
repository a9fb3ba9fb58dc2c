"""Batches outside the planar kernel: URDF robots, the MuJoCo plant, the qp inverse.

Every run of such a batch goes through ``simulate`` exactly as ``afstik run``
does (``BuiltRun.simulate_kwargs``), so each must equal the same spec run alone.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from afstik.errors import InputError
from afstik.spec.build import build_run
from afstik.studies.batch import Scenario, run_batch


def _alone(s: Scenario):
    """The spec run alone, as ``afstik run`` runs it."""
    return build_run(s).simulate()


def _same(batch_res, alone) -> None:
    assert batch_res.status == alone.status
    assert batch_res.meta["backend"] == alone.meta["backend"]
    for name in ("q", "qd", "x", "e"):
        np.testing.assert_allclose(getattr(batch_res, name), getattr(alone, name), atol=1e-9)


def _same_metrics(a: dict, b: dict) -> None:
    """Equal metric documents (nan equal to nan: metrics after a transient longer than the run)."""
    assert a.keys() == b.keys()
    for name in a:
        assert a[name].keys() == b[name].keys()
        np.testing.assert_array_equal(list(a[name].values()), list(b[name].values()))


def test_ur5_batch_equals_single_runs():
    pytest.importorskip("pinocchio")
    specs = [
        Scenario(robot="ur5", method="cik", kp=200.0, kd=200.0, duration=0.3),
        Scenario(robot="ur5", method="rrbsi-afstik", task="pose", duration=0.3),
        Scenario(robot="ur5", method="cik", tool_offset=(0.0, 0.0, 0.05), duration=0.3),
        Scenario(robot="ur5", method="csosm-aik", qdd_max=5.0, delay_steps=2, duration=0.3),
    ]
    res = run_batch(specs, timeseries=True)
    assert res.counts == {"ok": 4}
    # the compiled URDF step, actuator limits and delay included
    assert [d["backend"] for d in res.runs] == ["fast", "fast", "fast", "fast"]
    for s, r in zip(specs, res.results, strict=True):
        _same(r, _alone(s))
    # saturation counts per URDF joint name, as afstik run reports them
    names = build_run(specs[3]).meta["joint_names"]
    assert list(res.runs[3]["actuators"]["qdd_saturations"]) == names
    # the same documents without time series, and in chunks
    plain = run_batch(specs)
    chunked = run_batch(specs, chunk_size=3)
    for a, b, c in zip(res.runs, plain.runs, chunked.runs, strict=True):
        _same_metrics(a["metrics"], b["metrics"])
        _same_metrics(a["metrics"], c["metrics"])
        assert a["status"] == b["status"] == c["status"]


def test_mujoco_batch_equals_single_runs():
    pytest.importorskip("pinocchio")
    pytest.importorskip("mujoco")
    specs = [
        Scenario(robot="ur5", method="cik", plant="mujoco", duration=0.1),
        Scenario(
            robot="ur5",
            method="cik",
            plant="mujoco",
            payload=1.0,
            friction_scale=2.0,
            torque_noise=0.01,
            duration=0.1,
        ),  # fmt: skip
    ]
    res = run_batch(specs, timeseries=True)
    assert [d["backend"] for d in res.runs] == ["fast", "fast"]  # the compiled MuJoCo loop
    for s, r in zip(specs, res.results, strict=True):
        _same(r, _alone(s))
    assert not np.allclose(res.results[0].q, res.results[1].q)  # the payload matters
    slow = run_batch(specs, backend="python")
    assert [d["backend"] for d in slow.runs] == ["python", "python"]
    for a, b in zip(res.runs, slow.runs, strict=True):
        for name in ("IAE", "ITAE"):
            np.testing.assert_allclose(
                list(a["metrics"][name].values()),
                list(b["metrics"][name].values()),
                rtol=1e-9,
                atol=1e-12,
            )
        assert a["torque"]["torque_clips"] == b["torque"]["torque_clips"]


def test_qp_batch_equals_single_runs():
    pytest.importorskip("daqp")
    specs = [
        Scenario(method="cik", inverse="qp", duration=0.3),
        Scenario(method="rrbsi-afstik", inverse="qp", qdd_max=20.0, duration=0.3),
        Scenario(method="cik", duration=0.3),  # the compiled kernel, in the same batch
    ]
    res = run_batch(specs, timeseries=True)
    # planar qp: the compiled constrained step; with actuator limits the readable loop
    assert [d["backend"] for d in res.runs][:2] == ["fast", "python"]
    assert [d["backend"] for d in run_batch(specs).runs][:2] == ["fast", "python"]  # no kernel
    for s, r in zip(specs, res.results, strict=True):
        _same(r, _alone(s))
    _same_metrics(run_batch(specs).runs[0]["metrics"], res.runs[0]["metrics"])


def test_degraded_runs_count_like_divergences():
    """A degraded batch run is counted apart and scores the tuning penalty."""
    from afstik.tuning.objective import PENALTY, evaluate_runs

    # a velocity limit far below what the path needs: finishes, but off the path
    s = Scenario(method="cik", qd_max=0.05, duration=4.0)
    res = run_batch([s, Scenario(method="cik", duration=4.0)])
    assert [d["status"] for d in res.runs] == ["degraded", "ok"]
    assert res.counts == {"degraded": 1, "ok": 1}
    ev = evaluate_runs([s], "IAE", np.ones(1))
    assert ev.status == "diverged" and ev.scores == (PENALTY,)
    assert math.isfinite(res.runs[0]["metrics"]["IAE"]["x"])


@pytest.mark.parametrize(
    ("spec", "field"),
    [
        ({"robot": "ur6"}, "run 1: robot"),
        ({"plant": "rigid"}, "run 1: plant"),
        ({"robot": "ur5", "payload": 1.0}, "run 1: payload"),
        ({"robot": "ur5", "plant": "mujoco", "payload": -1.0}, "run 1: payload"),
        ({"inverse": "qpp"}, "run 1: inverse"),
        ({"robot": "ur5", "q0": (0.0, 1.0)}, "run 1: q0"),
        ({"robot": "ur5", "uncertainty": {"joint_offsets": (0.01,) * 7}}, "run 1: joint_offsets"),
        ({"robot": "ur5", "uncertainty": {"jacobian_error": -1.0}}, "run 1: jacobian_error"),
        ({"robot": "ur5", "uncertainty": {"noise_std": 0.01}}, "run 1: noise_std"),
    ],
)
def test_bad_values_name_the_run_and_field(spec, field):
    pytest.importorskip("pinocchio")
    with pytest.raises(InputError) as err:
        run_batch([Scenario(duration=0.1), Scenario(duration=0.1, **spec)])
    assert err.value.field == field


def test_fast_backend_refused_where_there_is_none():
    pytest.importorskip("pinocchio")
    with pytest.raises(InputError, match="run 0: backend"):
        run_batch([Scenario(robot="planar2", inverse="qp", qd_max=1.0, duration=0.1)],
                  backend="fast")  # fmt: skip
    # actuator limits on a URDF robot run compiled
    res = run_batch([Scenario(robot="ur5", qd_max=1.0, delay_steps=2, duration=0.1)],
                    backend="fast")  # fmt: skip
    assert res.runs[0]["backend"] == "fast"


UR5_OFF = [0.02, -0.015, 0.01, 0.025, -0.02, 0.015]


def test_model_errors_are_batch_fields():
    """Joint offsets and the Jacobian error sweep as ``uncertainty`` fields, on either plant."""
    pytest.importorskip("pinocchio")
    pytest.importorskip("mujoco")
    from afstik.studies.batch import expand

    config = {
        "base": {"robot": "ur5", "method": "rrbsi-afstik", "duration": 0.2},
        "grid": {
            "plant": ["kinematic", "mujoco"],
            "uncertainty": [
                {"joint_offsets": UR5_OFF},
                {"jacobian_error": 0.1, "seed": 2},
                {"joint_offsets": UR5_OFF, "jacobian_error": 0.1, "seed": 2},
            ],
        },
    }
    specs = expand(config)
    res = run_batch(specs, timeseries=True)
    assert res.counts == {"ok": 6}
    assert [d["backend"] for d in res.runs] == ["fast"] * 6
    for s, r in zip(specs, res.results, strict=True):
        _same(r, _alone(s))
    slow = run_batch(specs, backend="python", timeseries=True)
    for a, b in zip(res.results, slow.results, strict=True):
        for name in ("q", "qd", "x", "e"):
            np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=0, atol=1e-9)
    # every error changes the run
    nominal = run_batch([Scenario(robot="ur5", method="rrbsi-afstik", duration=0.2)],
                        timeseries=True).results[0]  # fmt: skip
    for r in res.results[:3]:
        assert np.abs(r.e - nominal.e).max() > 1e-6


def test_cli_batch_takes_model_errors(tmp_path, capsys):
    pytest.importorskip("pinocchio")
    import json

    from afstik.cli import main

    grid = ";".join(json.dumps(u) for u in ({"joint_offsets": UR5_OFF},
                                            {"jacobian_error": 0.1, "seed": 2}))  # fmt: skip
    out = tmp_path / "b"
    argv = ["batch", "--robot", "ur5", "--set", "duration=0.05", "--grid", f"uncertainty={grid}",
            "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    assert "2 runs (2 ok)" in capsys.readouterr().out
    bad = ["batch", "--robot", "ur5", "--set", "duration=0.05", "--set",
           'uncertainty={"joint_offsets": [0.1, 0.2]}', "--out", str(tmp_path / "c")]  # fmt: skip
    assert main(bad) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "run 0: joint_offsets" in err and "6 numbers" in err
