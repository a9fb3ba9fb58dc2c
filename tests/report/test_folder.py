"""Reading run folders for the report: a scene run gains its distances over time."""

import numpy as np
import pytest

from afstik.cli import main
from afstik.report.folder import read_run
from afstik.report.timeplots import time_figures

pytest.importorskip("pinocchio")


def test_a_scene_run_gains_the_smallest_distance_per_obstacle_over_time(tmp_path, capsys):
    from pathlib import Path

    pole = Path(__file__).parents[2] / "examples/scenes/pole.toml"
    out = tmp_path / "R"
    flags = ["--robot", "panda", "--inverse", "qp", "--scene", str(pole), "--self-collision", "on"]
    assert main(["run", *flags, "--duration", "0.3", "--out", str(out)]) == 0
    capsys.readouterr()
    run = read_run(out)
    names = [c for c in run.columns if c.startswith("dist_")]
    assert names == ["dist_table", "dist_pole", "dist_self"]
    import json

    doc = json.loads((out / "metrics.json").read_text())
    (lim,) = [x for x in doc["constraints"]["limits"] if x["kind"] == "distance"]
    for c in names:  # over the run, the smallest is the run's own record
        got = float(run.column(c).min())
        assert got == pytest.approx(lim["min_distance"][c[5:]], abs=1e-9)
    titles = [f.layout.title.text for f in time_figures([run])]
    assert "distances to obstacles" in titles


def test_a_run_without_a_scene_has_no_distance_columns(tmp_path, capsys):
    out = tmp_path / "R"
    assert main(["run", "--robot", "panda", "--duration", "0.1", "--out", str(out)]) == 0
    capsys.readouterr()
    run = read_run(out)
    assert not [c for c in run.columns if c.startswith("dist_")]
    assert np.isfinite(run.data).all()


def test_a_scene_run_whose_robot_is_not_found_here_is_read_without_distances(tmp_path, capsys):
    # a run.toml naming a URDF that is not on this machine: the report still reads the run
    from pathlib import Path

    pole = Path(__file__).parents[2] / "examples/scenes/pole.toml"
    out = tmp_path / "R"
    flags = ["--robot", "panda", "--inverse", "qp", "--scene", str(pole), "--duration", "0.1"]
    assert main(["run", *flags, "--out", str(out)]) == 0
    capsys.readouterr()
    toml = out / "run.toml"
    toml.write_text(toml.read_text().replace('robot = "panda"', 'robot = "/nowhere/arm.urdf"'))
    run = read_run(out)
    assert not [c for c in run.columns if c.startswith("dist_")] and run.data.shape[0] == 101
