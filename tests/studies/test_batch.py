"""Batched runs: same metrics as single runs, statuses counted, CLI form."""

from __future__ import annotations

import json

import numpy as np
import pytest

import afstik
from afstik.cli import main
from afstik.controllers import make_controller
from afstik.errors import InputError
from afstik.studies.batch import Scenario, expand, run_batch
from afstik.studies.experiments import EXPERIMENTS


def _reference(s: Scenario):
    """The same run through the readable path."""
    exp = EXPERIMENTS[s.robot]
    ctrl = make_controller(
        s.method, exp.kinematics(), s.inverse, kp=s.kp, kd=s.kd, tnorm=s.tnorm, kd_mode=s.kd_mode
    )
    traj = afstik.make_trajectory(
        s.trajectory or exp.trajectory, exp.kinematics().n_axes, phi=s.phi
    )
    return afstik.simulate(
        ctrl, traj, s.q0 or exp.q0, duration=s.duration, error_bound=s.error_bound,
        backend="python",
    )  # fmt: skip


def test_batch_metrics_match_single_runs():
    scen = [
        Scenario(method=m, q0=(0.0, 2.75 + 0.02 * i), duration=2.5, tnorm=t)
        for i in range(2)
        for m in afstik.METHODS
        for t in ("product", "min")
    ]
    scen.append(Scenario(robot="planar3", method="rrbsi-afstik", duration=2.5))
    scen.append(Scenario(robot="planar3", method="csosm-aik", duration=2.5))
    res = run_batch(scen)
    assert res.counts == {"ok": len(scen)}
    assert all(r["backend"] == "fast" for r in res.runs)
    for s, doc in zip(scen, res.runs, strict=True):
        ref = _reference(s).metrics()
        for name, per_axis in ref.items():
            for ax, v in per_axis.items():
                got = doc["metrics"][name][ax]
                if np.isnan(v):
                    assert np.isnan(got), (name, ax)
                else:
                    # csosm's phi axis: see tests/fast/test_fast.py (sigma at round-off level)
                    tol = 1e-7 if s.method == "csosm-aik" and ax == "phi" else 1e-9
                    assert got == pytest.approx(v, rel=tol, abs=tol), (s.method, name, ax)


def test_batch_runs_custom_supervisors_compiled():
    from afstik.fuzzy.spec import example_spec, paper_spec

    specs = [example_spec(), example_spec().replace(output="increment", tnorm="product"),
             paper_spec("afstik", e_range=0.01, output="increment")]  # fmt: skip
    scen = [Scenario(method="afstik", supervisor=sp, duration=1.0, q0=(0.0, 2.8)) for sp in specs]
    scen += [Scenario(method="rrbsi-afstik", output="increment", duration=1.0, robot="planar3")]
    scen += [Scenario(method="afstik", supervisor=specs[0].to_dict(), duration=1.0)]
    res = run_batch(scen)
    assert res.counts == {"ok": len(scen)}
    assert all(r["backend"] == "fast" for r in res.runs)
    for s, doc in zip(scen, res.runs, strict=True):
        exp = EXPERIMENTS[s.robot]
        sup = s.supervisor
        if isinstance(sup, dict):
            from afstik.fuzzy.spec import SupervisorSpec

            sup = SupervisorSpec.from_dict(sup)
        ctrl = make_controller(s.method, exp.kinematics(), supervisor=sup, output=s.output)
        ref = afstik.simulate(ctrl, exp.path(), s.q0 or exp.q0, duration=s.duration,
                              backend="python").metrics()  # fmt: skip
        for name in ("IAE", "ISE", "ITAE", "max_abs_error"):
            for ax, v in ref[name].items():
                assert doc["metrics"][name][ax] == pytest.approx(v, rel=1e-9, abs=1e-12)


def test_statuses_are_counted_and_do_not_stop_others():
    scen = [
        Scenario(method="cik", kp=50.0, kd=5.0, inverse="exact", q0=(0.3, 2.0), error_bound=1e-3,
                 duration=1.0),
        Scenario(duration=1.0),
        Scenario(link_lengths=(1.0, 0.5), duration=1.0),  # the base point is out of reach
        Scenario(duration=1.0, q0=(0.0, 2.9)),
    ]  # fmt: skip
    res = run_batch(scen)
    assert res.counts == {"diverged": 1, "ok": 2, "unreachable": 1}
    assert [r["status"] for r in res.runs] == ["diverged", "ok", "unreachable", "ok"]
    assert "exceeds the error bound" in res.runs[0]["reason"]
    ref = _reference(scen[0])
    assert ref.status == "diverged" and res.runs[0]["samples"] == ref.n_samples


def test_timeseries_on_request_and_python_backend():
    scen = [Scenario(duration=0.3, q0=(0.0, 2.8)), Scenario(duration=0.3, method="afstik")]
    res = run_batch(scen, timeseries=True)
    assert [r.n_samples for r in res.results] == [301, 301]
    slow = run_batch(scen, backend="python")
    assert all(r["backend"] == "python" for r in slow.runs)
    for a, b in zip(res.runs, slow.runs, strict=True):
        assert a["metrics"]["IAE"]["x"] == pytest.approx(b["metrics"]["IAE"]["x"], rel=1e-9)


def test_uncertain_and_varied_trajectories():
    unc = {"link_errors": [0.02, 0.0], "tool_extension": 0.02, "jacobian_error": 0.05,
           "noise_std": 1e-4, "seed": 1}  # fmt: skip
    scen = [
        Scenario(duration=0.5, uncertainty=unc),
        Scenario(duration=0.5, trajectory="circle", trajectory_params={"radius": 0.3},
                 q0=(0.3, 1.2)),
        Scenario(duration=0.5, trajectory_params={"ax": 0.3, "ay": 1.2}),
    ]  # fmt: skip
    fast = run_batch(scen)
    slow = run_batch(scen, backend="python")
    for a, b in zip(fast.runs, slow.runs, strict=True):
        assert a["status"] == b["status"] == "ok"
        for ax in ("x", "y"):
            assert a["metrics"]["ISE"][ax] == pytest.approx(b["metrics"]["ISE"][ax], rel=1e-9)


def test_expand_grid_random_and_runs():
    cfg = {
        "base": {"duration": 1.0},
        "grid": {"method": ["cik", "afstik"], "tnorm": ["product", "min"]},
        "random": {"runs": 3, "seed": 4, "uniform": {"q0": [[-0.1, 2.7], [0.1, 3.0]]}},
    }
    sc = expand(cfg)
    assert len(sc) == 12
    assert all(-0.1 <= s.q0[0] <= 0.1 and 2.7 <= s.q0[1] <= 3.0 for s in sc)
    assert expand(cfg) == sc  # seeded
    assert len(expand({"base": {"duration": 1}, "runs": [{"kp": 100}, {"kp": 200}]})) == 2
    for bad in ({"grid": {"method": []}}, {"what": 1}, {"base": {"nope": 1}},
                {"random": {"runs": 0}}):  # fmt: skip
        with pytest.raises(InputError):
            expand(bad)


def test_cli_batch(tmp_path, capsys):
    cfg = tmp_path / "sweep.json"
    cfg.write_text(json.dumps({"base": {"duration": 0.5}, "grid": {"method": ["cik", "afstik"]}}))
    out = tmp_path / "out"
    rc = main(["batch", "--config", str(cfg), "--runs", "2", "--uniform", "q0=0,2.8:0.1,2.9",
               "--out", str(out)])  # fmt: skip
    assert rc == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["runs"] == 4 and summary["counts"] == {"ok": 4}
    lines = (out / "runs.csv").read_text().splitlines()
    assert len(lines) == 5 and lines[0].startswith("index,status,samples")
    capsys.readouterr()  # the run's own lines
    for argv in (["--set", "bogus=1"], ["--grid", "method"], ["--config", str(tmp_path / "x")],
                 ["--set", "method=nope"], ["--runs", "1.5", "--uniform", "kp=1:2"]):  # fmt: skip
        assert main(["batch", *argv, "--out", str(out)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("afstik: error:")


def test_cli_run_backend(tmp_path):
    for backend in ("fast", "python"):
        rc = main(["run", "--robot", "planar2", "--duration", "0.2", "--backend", backend,
                   "--out", str(tmp_path / backend)])  # fmt: skip
        assert rc == 0
        doc = json.loads((tmp_path / backend / "metrics.json").read_text())
        assert doc["settings"]["backend"] == backend
    assert main(["run", "--robot", "planar2", "--backend", "gpu", "--out", str(tmp_path)]) == 2


def test_paths_evaluated_in_the_loop_when_over_budget(monkeypatch):
    """Beyond PATH_BUDGET_BYTES the kernel evaluates the path itself; same metrics."""
    from afstik.fast import batch_kernel

    scen = [
        Scenario(duration=0.5, trajectory_params={"ax": 0.3}),
        Scenario(duration=0.5, trajectory="circle", q0=(0.3, 1.2)),
        Scenario(robot="planar3", duration=0.5, phi=0.1),
    ]
    shared = run_batch(scen)
    monkeypatch.setattr(batch_kernel, "PATH_BUDGET_BYTES", 0)
    in_loop = run_batch(scen)
    slow = run_batch(scen, backend="python")
    for a, b, c in zip(shared.runs, in_loop.runs, slow.runs, strict=True):
        for ax in c["metrics"]["IAE"]:
            ref = c["metrics"]["ISE"][ax]
            assert a["metrics"]["ISE"][ax] == pytest.approx(ref, rel=1e-9, abs=1e-15)
            assert b["metrics"]["ISE"][ax] == pytest.approx(ref, rel=1e-9, abs=1e-15)


def test_batch_plant_limits_match_single_runs(tmp_path):
    from afstik.sim.actuators import ActuatorLimits
    from afstik.studies.batch import write_batch

    scen = [
        Scenario(method=m, q0=(0.1, 2.6), duration=1.0, qd_max=qdm, qdd_max=qddm, delay_steps=d)
        for m in ("cik", "rrbsi-afstik")
        for qdm, qddm, d in ((None, 15.0, 0), ((1.0, 2.0), None, 2), (3.0, (20.0, 40.0), 1))
    ]
    scen.append(Scenario(duration=1.0, q0=(0.1, 2.6)))  # no limits: no actuators entry
    res = run_batch(scen)
    assert res.counts == {"ok": len(scen)} and all(r["backend"] == "fast" for r in res.runs)
    for s, doc in zip(scen[:-1], res.runs, strict=False):
        exp = EXPERIMENTS[s.robot]
        ctrl = make_controller(s.method, exp.kinematics())
        lim = ActuatorLimits.from_values(s.qd_max, s.qdd_max, n_joints=2)
        ref = afstik.simulate(
            ctrl,
            afstik.FigureEight(),
            s.q0,
            duration=s.duration,
            actuators=lim,
            delay_steps=s.delay_steps,
            backend="python",
        )
        for ax, v in ref.metrics()["IAE"].items():
            assert doc["metrics"]["IAE"][ax] == pytest.approx(v, rel=1e-9, abs=1e-12)
        assert doc["actuators"]["qd_saturations"] == ref.actuators["qd_saturations"]
        assert doc["actuators"]["qdd_saturations"] == ref.actuators["qdd_saturations"]
        assert doc["actuators"]["delay_steps"] == s.delay_steps
    assert "actuators" not in res.runs[-1]
    assert sum(res.runs[0]["actuators"]["qdd_saturations"].values()) > 0
    write_batch(res, tmp_path)
    lines = (tmp_path / "runs.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert "qd_saturations_q1" in header and "qdd_saturations_q2" in header
    col = header.index("qdd_saturations_q1")
    assert int(lines[1].split(",")[col]) == res.runs[0]["actuators"]["qdd_saturations"]["q1"]
    with pytest.raises(InputError, match="qdd_max"):
        run_batch([Scenario(duration=0.1, qdd_max=-1.0)])
    with pytest.raises(InputError, match="delay_steps"):
        run_batch([Scenario(duration=0.1, delay_steps=-2)])


def test_chunked_batch_gives_the_same_run_documents(tmp_path):
    # chunks ship scenarios in short form and get them back in place (wire.py)
    scen = expand(
        {
            "base": {"duration": 0.3},
            "grid": {"method": ["cik", "rrbsi-afstik"], "q0": [[0.0, 2.8], [0.1, 2.9]]},
        }
    )
    scen.append(Scenario(robot="planar3", method="csosm-aik", duration=0.2))  # fmt: skip
    plain = run_batch(scen)
    chunked = run_batch(scen, chunk_size=2, checkpoint=tmp_path)
    assert chunked.chunks["chunks"] == 3
    assert json.dumps(chunked.runs) == json.dumps(plain.runs)
    again = run_batch(scen, chunk_size=2, checkpoint=tmp_path)
    assert again.chunks["reused"] == 3
    assert json.dumps(again.runs) == json.dumps(plain.runs)


def _near_path(robot, traj, offset=0.02):
    from afstik.studies.scenarios import planar_ik

    nominal = EXPERIMENTS[robot].kinematics()
    x0 = traj.evaluate([0.0])[0][0]
    return tuple(float(v) for v in planar_ik(nominal, x0, 1) + offset)


def _noisy_batch():
    rose = {"cx": 0.9, "cy": 0.6, "radius": 0.3, "petals": 3, "omega": 1.5, "phase": 0.3}
    unc = {"link_errors": [0.02, 0.0], "noise_std": 2e-3, "seed": 4}
    p2 = _near_path("planar2", afstik.Rose(**rose))
    p3 = _near_path("planar3", afstik.WithOrientation(afstik.Rose(**rose), phi=0.1))
    return [
        Scenario(method="cik", trajectory="rose", trajectory_params=rose, q0=p2, duration=2.5,
                 uncertainty=unc),
        Scenario(method="rrbsi-afstik", trajectory="rose", trajectory_params=rose, q0=p2,
                 duration=2.5, uncertainty=unc, delay_steps=2),
        Scenario(robot="planar3", method="afstik", trajectory="rose", trajectory_params=rose,
                 q0=p3, phi=0.1, duration=2.5,
                 uncertainty={"noise_std": 1e-3, "seed": 5}),
        Scenario(method="cik", trajectory="rose", trajectory_params=rose, q0=p2, duration=2.5),
    ]  # fmt: skip


@pytest.mark.parametrize("budget", [None, 0])
def test_noisy_batch_scores_the_true_error_like_single_runs(monkeypatch, tmp_path, budget):
    """The kernel's metrics are those of the true error, its measured ones beside them, both
    as the readable loop gives them (rose paths, sampled or evaluated in the loop)."""
    from afstik.fast import batch_kernel
    from afstik.studies.batch import write_batch

    if budget is not None:
        monkeypatch.setattr(batch_kernel, "PATH_BUDGET_BYTES", budget)
    scen = _noisy_batch()
    fast = run_batch(scen)
    slow = run_batch(scen, backend="python", timeseries=True)
    assert [r["backend"] for r in fast.runs] == ["fast"] * 4
    for a, b, res in zip(fast.runs, slow.runs, slow.results, strict=True):
        assert a["status"] == b["status"] == "ok"
        assert ("measured_metrics" in a) == ("measured_metrics" in b) == (res.e_true is not None)
        for key in ("metrics", "measured_metrics"):
            for name, per_axis in b.get(key, {}).items():
                for ax, v in per_axis.items():
                    got = a[key][name][ax]
                    assert got == pytest.approx(v, rel=1e-9, abs=1e-12, nan_ok=True), (key, name)
        if res.e_true is not None:  # the noise is not counted as tracking error
            assert b["metrics"]["max_abs_error"] == res.metrics()["max_abs_error"]
            assert b["metrics"]["ISE"] != b["measured_metrics"]["ISE"]
    write_batch(fast, tmp_path)
    header = (tmp_path / "runs.csv").read_text().splitlines()[0].split(",")
    assert "measured_ISE_x" in header and "ISE_x" in header


def test_batch_without_noise_keeps_its_documents():
    """Without noise true and measured errors are the same: no measured_metrics key."""
    scen = [
        Scenario(duration=0.5),
        Scenario(duration=0.5, uncertainty={"link_errors": [0.02, 0.0]}),
    ]
    for res in (run_batch(scen), run_batch(scen, backend="python")):
        assert all("measured_metrics" not in r for r in res.runs)


def test_filtered_noisy_batch_runs_compiled_with_the_readable_gain_metrics(tmp_path):
    """The filtered supervisor under measurement noise in the batch kernel: every metric,
    the gains' chatter included, equals the readable loop's (1e-9)."""
    from afstik.sim.metrics import GAIN_METRIC_NAMES
    from afstik.studies.batch import write_batch

    unc = {"noise_std": 2e-4, "seed": 3}
    scen = [
        Scenario(method=m, duration=2.6, uncertainty=unc, tau_in=ti, tau_gain=tg)
        for m, ti, tg in (("rrbsi-afstik", 0.0, 0.0), ("rrbsi-afstik", 0.01, 0.02),
                          ("afstik", 0.004, 0.0))
    ]  # fmt: skip
    scen.append(Scenario(method="cik", duration=2.6, uncertainty=unc))
    fast, slow = run_batch(scen), run_batch(scen, backend="python")
    assert all(r["backend"] == "fast" for r in fast.runs)
    for a, b in zip(fast.runs, slow.runs, strict=True):
        for key in ("metrics", "measured_metrics"):
            assert set(a[key]) == set(b[key]) and set(GAIN_METRIC_NAMES) <= set(a[key])
            for name, per_axis in b[key].items():
                for ax, v in per_axis.items():
                    got = a[key][name][ax]
                    assert got == pytest.approx(v, rel=1e-9, abs=1e-9, nan_ok=True), (key, name)
    assert fast.runs[-1]["metrics"]["kp_sd"] == {"x": 0.0, "y": 0.0}
    assert fast.runs[1]["metrics"]["kp_sd"]["x"] < 0.2 * fast.runs[0]["metrics"]["kp_sd"]["x"]
    header = (write_batch(fast, tmp_path / "b") / "runs.csv").read_text().splitlines()[0]
    assert "kp_sd_x" in header and "kd_tv_per_s_y" in header
