"""``afstik run`` with orientation paths: the UR5 acceptance run and the bad inputs."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pinocchio")
pytest.importorskip("scipy")

from afstik.cli import main  # noqa: E402
from afstik.plots.path3d import read_timeseries  # noqa: E402

DATA = Path(__file__).resolve().parents[2] / "docs" / "data"


def test_acceptance_ur5_waypoints_cik(tmp_path, capsys):
    """UR5, pose task, the 90-degree waypoint file, exact model, CIK kp=1e4 kd=200."""
    out = tmp_path / "r"
    args = ["run", "--robot", "ur5", "--task", "pose", "--trajectory", "waypoints"]
    args += ["--waypoints", str(DATA / "ur5_turn90.csv"), "--method", "cik"]
    code = main([*args, "--kp", "1e4", "--kd", "200", "--out", str(out)])
    assert code == 0
    assert "max orientation error after 2 s" in capsys.readouterr().out
    cols = read_timeseries(out)
    late = cols["t"] >= 2.0
    e_rot = np.stack([cols[f"e_{a}"] for a in ("rx", "ry", "rz")], axis=1)[late]
    assert np.linalg.norm(e_rot, axis=1).max() < 1e-4
    # The path really turns the tool by 90 degrees.
    r_d = np.stack([cols[f"xd_{a}"] for a in ("rx", "ry", "rz")], axis=1)
    meta = json.loads((out / "metrics.json").read_text())["settings"]
    assert meta["orientation_error"] == "exact" and len(meta["R_ref"]) == 3
    R_ref = np.array(meta["R_ref"])
    from afstik.plots.path3d import frame_rotations

    R0, R1 = frame_rotations(r_d[[0, -1]], R_ref)
    angle = np.arccos(np.clip((np.trace(R1 @ R0.T) - 1) / 2, -1, 1))
    assert abs(angle - np.pi / 2) < 1e-6


def test_tangent_circle_and_approx_flag(tmp_path):
    out = tmp_path / "c"
    args = ["run", "--robot", "ur5", "--task", "pose", "--trajectory", "circle"]
    args += ["--orientation", "tangent", "--orientation-error", "approx", "--period", "5"]
    args += ["--plane-rpy", "pi,0,pi", "--q0", "0,-pi/2,pi/2,-pi/2,-pi/2,-pi"]
    assert main([*args, "--duration", "0.2", "--out", str(out)]) == 0
    meta = json.loads((out / "metrics.json").read_text())["settings"]
    assert meta["orientation"] == "tangent" and meta["orientation_error"] == "approx"
    cols = read_timeseries(out)
    assert abs(cols["xd_rz"][-1] - cols["xd_rz"][0]) > 0.2  # the tool turns (1.26 rad/s)


def _write(tmp_path, text):
    p = tmp_path / "w.csv"
    p.write_text(text)
    return str(p)


@pytest.mark.parametrize(
    "extra, needle",
    [
        (["--orientation", "sideways"], "fixed, tangent"),
        (["--orientation-error", "fast"], "exact, approx"),
        (["--task", "position", "--orientation", "tangent"], "task without rx, ry, rz"),
        (["--trajectory", "waypoints", "--waypoints", "NONUNIT"], "norm is 1.1"),
        (["--trajectory", "waypoints", "--waypoints", "FLIP"], "sign flip"),
        (["--trajectory", "waypoints", "--waypoints", "TIMES"], "greater than the previous"),
        (["--trajectory", "waypoints", "--waypoints", "OK", "--orientation", "tangent"], "fixed"),
        (["--robot", "planar2", "--orientation", "tangent"], "only with URDF robots"),
    ],
)
def test_bad_orientation_inputs_exit_2(tmp_path, capfd, extra, needle):
    head = "t,x,y,z,qw,qx,qy,qz\n0,0.4869,0.10915,0.431859,0,0.707106781,-0.707106781,0\n"
    files = {
        "NONUNIT": head + "1,0.4869,0.10915,0.431859,1.1,0,0,0\n",
        "FLIP": head + "1,0.4869,0.10915,0.431859,0,-0.707106781,0.707106781,0\n",
        "TIMES": head + "0,0.4869,0.10915,0.431859,0,0.707106781,-0.707106781,0\n",
        "OK": head + "1,0.4869,0.12,0.431859,0,0.707106781,-0.707106781,0\n",
    }
    extra = [_write(tmp_path, files[v]) if v in files else v for v in extra]
    robot = [] if "--robot" in extra else ["--robot", "ur5"]
    task = [] if "--task" in extra or "planar2" in extra else ["--task", "pose"]
    code = main(["run", *robot, *task, *extra, "--duration", "0.05", "--out", str(tmp_path / "o")])
    err = capfd.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1, err
    assert err.startswith("afstik: error:") and needle in err, err
