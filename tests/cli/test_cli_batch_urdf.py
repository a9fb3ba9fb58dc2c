"""``afstik batch`` beyond the planar arms: --robot, --plant mujoco, --inverse qp.

Each run of a batch must equal the same spec run alone (``afstik run`` or
``simulate``) to 1e-9; bad robots, plants and field values end with one line
and exit code 2.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from afstik.cli import EXIT_DEGRADED, EXIT_USAGE, main
from afstik.spec.build import build_run
from afstik.spec.run import RunSpec

METRICS = ("IAE", "ISE", "ITAE", "max_abs_error")


def _close(batch: dict, alone: dict) -> None:
    for name in METRICS:
        assert batch[name].keys() == alone[name].keys()
        for axis, v in batch[name].items():
            np.testing.assert_allclose(v, alone[name][axis], rtol=1e-9, atol=1e-12)


def _batch(tmp_path, *args) -> list:
    out = tmp_path / "batch"
    assert main(["batch", *args, "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    runs = json.loads((out / "runs.json").read_text())
    assert summary["runs"] == len(runs)
    return runs


def _each_run_alone(runs: list) -> None:
    for doc in runs:
        res = build_run(RunSpec.from_dict(doc["scenario"])).simulate()
        assert doc["status"] == res.status
        assert doc["backend"] == res.meta["backend"]
        _close(doc["metrics"], res.metrics())


def test_batch_ur5_runs_equal_afstik_run(tmp_path):
    pytest.importorskip("pinocchio")
    runs = _batch(tmp_path, "--robot", "ur5", "--set", "method=cik", "--set", "duration=0.3",
                  "--runs", "3", "--uniform", "kp=100:400")  # fmt: skip
    assert len(runs) == 3 and len({d["scenario"]["kp"] for d in runs}) == 3
    assert {d["backend"] for d in runs} == {"fast"}
    _each_run_alone(runs)
    # the first one through afstik run itself, from its spec file
    spec = RunSpec.from_dict(runs[0]["scenario"])
    (tmp_path / "run.toml").write_text(spec.to_toml(), encoding="utf-8")
    assert (
        main(["run", "--config", str(tmp_path / "run.toml"), "--out", str(tmp_path / "one")]) == 0
    )
    alone = json.loads((tmp_path / "one" / "metrics.json").read_text())
    _close(runs[0]["metrics"], alone)


def test_batch_mujoco_plant(tmp_path):
    pytest.importorskip("pinocchio")
    pytest.importorskip("mujoco")
    runs = _batch(tmp_path, "--robot", "ur5", "--plant", "mujoco", "--set", "method=cik",
                  "--set", "duration=0.1", "--grid", "payload=0;1.5")  # fmt: skip
    assert [d["scenario"]["payload"] for d in runs] == [0, 1.5]
    assert {d["backend"] for d in runs} == {"fast"}
    _each_run_alone(runs)


def test_batch_inverse_qp(tmp_path):
    pytest.importorskip("daqp")
    runs = _batch(tmp_path, "--inverse", "qp", "--set", "duration=0.3",
                  "--grid", "method=cik;rrbsi-afstik", "--set", "qdd_max=20")  # fmt: skip
    assert [d["scenario"]["inverse"] for d in runs] == ["qp", "qp"]
    assert {d["backend"] for d in runs} == {"python"}  # one QP per sample: the readable loop
    _each_run_alone(runs)


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--robot", "ur6"], "run 0: robot: got 'ur6'"),
        (["--robot", "missing.urdf"], "robot"),
        (["--plant", "rigid"], "run 0: plant: got 'rigid'"),
        (["--robot", "ur5", "--set", "payload=1"], "payload: got 1; allowed: only with"),
        (["--robot", "ur5", "--plant", "mujoco", "--set", "payload=-1"], "a mass >= 0 kg"),
        (["--robot", "ur5", "--plant", "mujoco", "--set", "friction_scale=-2"], "friction_scale"),
        (["--inverse", "qpp"], "run 0: inverse: got 'qpp'"),
        (["--robot", "ur5", "--set", "q0=0,1"], "run 0: q0"),
        (["--inverse", "qp", "--set", "qd_max=1", "--backend", "fast"], "run 0: backend"),
    ],
)
def test_bad_values_one_line_exit_2(tmp_path, capsys, args, needle):
    pytest.importorskip("pinocchio")
    rc = main(["batch", *args, "--set", "duration=0.1", "--out", str(tmp_path / "b")])
    err = capsys.readouterr().err
    assert rc == EXIT_USAGE
    assert needle in err and err.startswith("afstik: error:") and err.count("\n") == 1


def test_exit_degraded_is_exported():
    from afstik.cli.common import EXIT_DEGRADED as common

    assert EXIT_DEGRADED == common == 3
