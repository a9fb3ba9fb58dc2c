"""A scene in the run spec: --scene FILE, run.toml's [[scene]] tables, and their checks."""

import json
from pathlib import Path

import pytest

from afstik.cli import main
from afstik.errors import InputError
from afstik.spec.build import build_run
from afstik.spec.config import parse_config
from afstik.spec.run import RunSpec

pytest.importorskip("pinocchio")

POLE = Path(__file__).parents[2] / "examples/scenes/pole.toml"


def test_run_toml_round_trips_the_scene_tables():
    text = f'robot = "panda"\ninverse = "qp"\nscene = "{POLE}"\n'
    spec = RunSpec.from_config(parse_config(text, "exp.toml"))
    assert [t["name"] for t in spec.scene] == ["table", "pole"]
    again = RunSpec.from_toml(spec.to_toml())
    assert again == spec and again.to_toml() == spec.to_toml()
    assert "[[scene]]" in spec.to_toml()


def test_the_built_run_honours_the_scene_and_with_controller_keeps_it():
    from dataclasses import replace

    from afstik.constraints import DistanceLimit
    from afstik.spec.build import with_controller

    spec = RunSpec.from_toml(f'robot = "panda"\ninverse = "qp"\nscene = "{POLE}"\n')
    run = build_run(spec)
    extra = run.controller.inverse.extra
    assert len(extra) == 1 and isinstance(extra[0], DistanceLimit)
    assert extra[0].scene.names == ("table", "pole") and run.meta["scene"] == ["table", "pole"]
    other = with_controller(run, replace(spec, method="cik"))
    assert isinstance(other.controller.inverse.extra[0], DistanceLimit)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            f'robot = "panda"\nscene = "{POLE}"\n',
            "scene: got ['table', 'pole']; allowed: only with",
        ),
        (
            'robot = "panda"\ninverse = "qp"\nscene = 3\n',
            "exp.toml: scene: got 3; allowed: a scene",
        ),
        (
            'robot = "panda"\ninverse = "qp"\n[[scene]]\nname = "b"\nshape = "sphere"\n'
            "centre = [0, 0, 0]\nradius = -1\n",
            "exp.toml: scene: obstacle 'b': radius: got -1; allowed: a finite length > 0",
        ),
        ('robot = "planar2"\ninverse = "qp"\nscene = []\n', "allowed: only with URDF robots"),
        ('robot = "panda"\nself-collision = "on"\n', "self_collision: got 'on'; allowed: only"),
        ('robot = "panda"\ninverse = "qp"\nself-collision = true\n', "allowed: one of off, on"),
        (
            'robot = "panda"\ninverse = "qp"\n[[scene]]\nname = "ball"\nshape = "sphere"\n'
            "centre = [0.2655, 0.2483, 0.6165]\nradius = 0.12\n",
            "q0: got [0.0, -0.7854, 0.0, -2.3562, 0.0, 1.5707, 0.7854]; allowed: a start posture "
            "clear of the scene (the sphere on panda_link6 is 1.2 mm inside obstacle 'ball')",
        ),
    ],
)
def test_a_bad_scene_is_refused_in_one_line(text, message):
    with pytest.raises(InputError) as err:
        build_run(RunSpec.from_config(parse_config(text, "exp.toml")))
    assert message in str(err.value) and "\n" not in str(err.value)


def test_afstik_run_scene_keeps_the_arm_clear_and_repeats_from_run_toml(tmp_path, capsys):
    out, again = tmp_path / "R", tmp_path / "R2"
    flags = ["--robot", "panda", "--method", "cik", "--inverse", "qp", "--duration", "0.3"]
    assert main(["run", *flags, "--scene", str(POLE), "--out", str(out)]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    (dist,) = [lim for lim in metrics["constraints"]["limits"] if lim["kind"] == "distance"]
    assert dist["obstacles"] == ["table", "pole"] and dist["min_distance"]["pole"] > 0.02
    assert main(["run", "--config", str(out / "run.toml"), "--out", str(again)]) == 0
    assert (out / "timeseries.csv").read_bytes() == (again / "timeseries.csv").read_bytes()
    capsys.readouterr()


def test_self_collision_on_its_own_and_with_a_scene_round_trips(tmp_path, capsys):
    from afstik.constraints import DistanceLimit

    spec = RunSpec.from_toml(f'robot = "panda"\ninverse = "qp"\nself-collision = "on"\n'
                             f'scene = "{POLE}"\n')  # fmt: skip
    (lim,) = build_run(spec).controller.inverse.extra
    assert isinstance(lim, DistanceLimit) and lim.names == ("table", "pole", "self")
    assert RunSpec.from_toml(spec.to_toml()) == spec
    out = tmp_path / "R"
    flags = ["--robot", "panda", "--inverse", "qp", "--self-collision", "on", "--duration", "0.2"]
    assert main(["run", *flags, "--out", str(out)]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    (dist,) = [lim for lim in metrics["constraints"]["limits"] if lim["kind"] == "distance"]
    assert dist["self_pairs"] == 285 and dist["obstacles"] == []
    assert 'self-collision = "on"' in (out / "run.toml").read_text()
    capsys.readouterr()
