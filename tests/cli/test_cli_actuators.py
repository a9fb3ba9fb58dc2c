"""The "actuators" flags (--qd-max, --qdd-max, --delay-steps) of run, batch and robustness."""

from __future__ import annotations

import csv
import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from afstik.cli import main


def _err(capsys) -> str:
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


def test_run_planar_records_limits_and_delay(tmp_path):
    out = tmp_path / "r"
    rc = main(["run", "--robot", "planar2", "--duration", "1", "--qdd-max", "5,10",
               "--delay-steps", "1", "--out", str(out)])  # fmt: skip
    assert rc == 0
    doc = json.loads((out / "metrics.json").read_text())
    act = doc["actuators"]
    assert act["qdd_max"] == [5.0, 10.0] and act["qd_max"] == [None, None]
    assert act["delay_steps"] == 1 and doc["settings"]["delay_steps"] == 1
    assert act["qdd_saturations"]["q1"] > 0


def test_config_file_keys(tmp_path):
    cfg = tmp_path / "exp.toml"
    cfg.write_text('robot = "planar3"\nduration = 0.3\nqd-max = 1.5\nqdd-max = [5, 6, 7]\n'
                   "delay-steps = 2\n")  # fmt: skip
    assert main(["run", "--config", str(cfg), "--out", str(tmp_path / "c")]) == 0
    act = json.loads((tmp_path / "c" / "metrics.json").read_text())["actuators"]
    assert act["qd_max"] == [1.5] * 3 and act["qdd_max"] == [5.0, 6.0, 7.0]
    assert act["delay_steps"] == 2
    # the command line overrides the file
    assert main(["run", "--config", str(cfg), "--delay-steps", "0", "--out",
                 str(tmp_path / "d")]) == 0  # fmt: skip
    assert (
        json.loads((tmp_path / "d" / "metrics.json").read_text())["actuators"]["delay_steps"] == 0
    )


def test_run_urdf_robot(tmp_path):
    out = tmp_path / "p"
    rc = main(["run", "--robot", "panda", "--duration", "0.1", "--qdd-max", "2",
               "--delay-steps", "1", "--out", str(out)])  # fmt: skip
    assert rc == 0
    act = json.loads((out / "metrics.json").read_text())["actuators"]
    assert list(act["qdd_saturations"]) == [f"panda_joint{i}" for i in range(1, 8)]
    assert sum(act["qdd_saturations"].values()) > 0


@pytest.mark.parametrize(
    "argv,flag",
    [(["--qd-max", "0"], "--qd-max"), (["--qd-max", "1,2,3"], "--qd-max"),
     (["--qdd-max", "fast"], "--qdd-max"), (["--qdd-max=-2"], "--qdd-max"),
     (["--qdd-max", "1,"], "--qdd-max"), (["--delay-steps", "-1"], "--delay-steps"),
     (["--delay-steps", "1.5"], "--delay-steps"), (["--delay-steps", "x"], "--delay-steps")],
)  # fmt: skip
def test_bad_flags_one_line_exit_2(tmp_path, capsys, argv, flag):
    for robot in ("planar2", "panda"):
        rc = main(["run", "--robot", robot, "--duration", "0.01", *argv, "--out",
                   str(tmp_path / "x")])  # fmt: skip
        assert rc == 2
        err = _err(capsys)
        assert err.startswith(f"afstik: error: {flag}: got "), err


def test_velocity_limit_at_rest_and_config_length(tmp_path, capsys):
    rc = main(["run", "--robot", "planar2", "--trajectory", "circle", "--duration", "0.1",
               "--q0", "0.3,1.2", "--qd-max", "1", "--out", str(tmp_path / "x")])  # fmt: skip
    assert rc == 0  # at rest: fine
    cfg = tmp_path / "b.toml"
    cfg.write_text('robot = "planar2"\nqd-max = [1, 2, 3]\n')
    assert main(["run", "--config", str(cfg), "--out", str(tmp_path / "y")]) == 2
    assert "qd-max: got [1.0, 2.0, 3.0]" in _err(capsys)


@settings(max_examples=25, deadline=None)
@given(st.sampled_from(["--qd-max", "--qdd-max", "--delay-steps"]), st.text(max_size=12))
def test_fuzz_flag_values(tmp_path_factory, flag, text):
    """Whatever the value, the run ends with 0, 1 or 2, never a traceback."""
    out = tmp_path_factory.mktemp("f")
    rc = main(["run", "--robot", "planar2", "--duration", "0.005", f"{flag}={text}",
               "--out", str(out)])  # fmt: skip
    assert rc in (0, 1, 2)


def test_batch_flags_and_set(tmp_path):
    out = tmp_path / "b"
    rc = main(["batch", "--set", "duration=0.5", "--qdd-max", "5", "--grid", "delay_steps=0;1",
               "--out", str(out)])  # fmt: skip
    assert rc == 0
    with open(out / "runs.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["delay_steps"] for r in rows] == ["0", "1"]
    assert all(int(r["qdd_saturations_q1"]) > 0 for r in rows)
    runs = json.loads((out / "runs.json").read_text())
    assert runs[0]["scenario"]["qdd_max"] == 5.0
    # --set wins over the flag
    rc = main(["batch", "--set", "duration=0.2", "--qdd-max", "5", "--set", "qdd_max=3,4",
               "--out", str(tmp_path / "c")])  # fmt: skip
    assert rc == 0
    runs = json.loads((tmp_path / "c" / "runs.json").read_text())
    assert runs[0]["scenario"]["qdd_max"] == [3.0, 4.0]


def test_robustness_flags_replace_the_scenarios_setting(tmp_path):
    out = tmp_path / "s"
    rc = main(["robustness", "--scenarios", "p2-exact", "--methods", "cik", "--duration", "0.5",
               "--delay-steps", "1", "--no-figures", "--quiet", "--out", str(out)])  # fmt: skip
    assert rc == 0
    run = json.loads((out / "runs" / "p2-exact" / "cik-dls" / "metrics.json").read_text())
    assert run["actuators"]["delay_steps"] == 1
    assert "| p2-exact | delay 1 sample | cik | ok |" in (out / "robustness.md").read_text()
