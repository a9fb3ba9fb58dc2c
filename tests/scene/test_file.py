"""Scene files: the reader's round trip and its one-line refusals."""

import doctest
import importlib

import numpy as np
import pytest

from afstik.errors import FileError, InputError
from afstik.scene import Box, Capsule, HalfSpace, Scene, Sphere, parse_scene, read_scene

MODULES = ["afstik.scene", "afstik.scene.shapes", "afstik.scene.scene", "afstik.scene.file"]

GOOD = """
[[obstacle]]
name = "table"
shape = "halfspace"
normal = [0.0, 0.0, 1.0]
offset = -0.05

[[obstacle]]
name = "pole"
shape = "capsule"
a = [0.45, 0.25, 0.0]
b = [0.45, 0.25, 1.0]
radius = 0.04

[[obstacle]]
name = "ball"
shape = "sphere"
centre = [0.5, -0.3, 0.5]
radius = 0.05

[[obstacle]]
name = "crate"
shape = "box"
centre = [0.6, 0.0, 0.1]
half_extents = [0.1, 0.1, 0.1]
rpy = [0.0, 0.0, 0.3]
"""


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    failures, attempted = doctest.testmod(
        importlib.import_module(name), optionflags=doctest.NORMALIZE_WHITESPACE
    )
    assert failures == 0 and attempted > 0


def test_reads_every_shape_and_writes_it_back(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(GOOD)
    scene = read_scene(path)
    assert scene.names == ("table", "pole", "ball", "crate")
    kinds = [type(ob) for ob in scene.obstacles]
    assert kinds == [HalfSpace, Capsule, Sphere, Box]
    assert scene.obstacles[3].rotation[0, 1] == pytest.approx(-np.sin(0.3))
    again = parse_scene(scene.to_toml())
    assert again.describe() == scene.describe()
    assert again.to_toml() == scene.to_toml()


def test_the_docs_example_file_is_the_one_read_here():
    from pathlib import Path

    text = (Path(__file__).parents[2] / "src/afstik/scene/file.py").read_text()
    block = text.split("radians:\n\n", 1)[1].split("\n\nA malformed", 1)[0]
    toml = "\n".join(line[4:] for line in block.splitlines())
    assert parse_scene(toml).describe() == parse_scene(GOOD).describe()


def _one(body: str) -> str:
    return "[[obstacle]]\n" + body


BAD = [
    (_one('name = "b"\nshape = "cone"\n'), "obstacle 1: shape: got 'cone'; allowed: one of sphere"),
    (
        _one('name = "b"\nshape = "sphere"\ncentre = [0, 0, 0]\nradius = -0.1\n'),
        "obstacle 'b': radius: got -0.1; allowed: a finite length > 0 (m)",
    ),
    (
        _one('name = "b"\nshape = "sphere"\ncentre = [0, nan, 0]\nradius = 0.1\n'),
        "obstacle 'b': centre: got [0, nan, 0]; allowed: three finite numbers (m)",
    ),
    (
        _one(
            'name = "b"\nshape = "box"\ncentre = [0, 0, 0]\nhalf_extents = [0.1, 0.1, 0.1]\n'
            "rpy = [0, inf, 0]\n"
        ),
        "obstacle 'b': rpy: got [0, inf, 0]; allowed: three finite angles",
    ),
    (
        _one('name = "b"\nshape = "halfspace"\nnormal = [0, 0, 0]\n'),
        "obstacle 'b': normal: got [0, 0, 0]; allowed: a non-zero vector",
    ),
    (
        _one('name = "b"\nshape = "sphere"\ncentre = [0, 0, 0]\nradius = 0.1\n') * 2,
        "name: got 'b'; allowed: a name no other obstacle of the scene has",
    ),
    (
        _one('name = "b"\nshape = "sphere"\ncentre = [0, 0, 0]\n'),
        "obstacle 1: radius: got None; allowed: a value (a sphere needs centre, radius)",
    ),
    (
        _one('name = "b"\nshape = "sphere"\ncentre = [0, 0, 0]\nradius = 0.1\ncolour = 1\n'),
        "obstacle 1: key 'colour': got 1; allowed: the keys of a sphere",
    ),
    (
        _one('name = ""\nshape = "sphere"\ncentre = [0, 0, 0]\nradius = 0.1\n'),
        "obstacle 1: name: got ''; allowed: a non-empty string",
    ),
    ('robot = "panda"\n', "key 'robot': got 'panda'; allowed: [[obstacle]] tables only"),
]


@pytest.mark.parametrize(("text", "message"), BAD)
def test_bad_values_name_the_file_obstacle_field_value_and_what_is_allowed(text, message):
    with pytest.raises(InputError) as err:
        parse_scene(text, "s.toml")
    line = str(err.value)
    assert "\n" not in line
    assert line.startswith("s.toml: ") and message in line, line


def test_a_file_that_is_not_toml_or_not_there_raises_a_file_error(tmp_path):
    with pytest.raises(FileError, match=r"^s.toml: not valid TOML: "):
        parse_scene("[[obstacle]\nname = ", "s.toml")
    with pytest.raises(FileError, match="no such file"):
        read_scene(tmp_path / "missing.toml")


def test_library_constructors_check_too():
    with pytest.raises(InputError, match="half_extents"):
        Box("b", [0, 0, 0], [0.1, 0.0, 0.1])
    with pytest.raises(InputError, match="obstacles"):
        Scene(["not a shape"])  # type: ignore[list-item]
    with pytest.raises(InputError, match="radius"):
        Capsule("c", [0, 0, 0], [0, 0, 1], True)


def test_the_example_scene_reads():
    from pathlib import Path

    scene = read_scene(Path(__file__).parents[2] / "examples/scenes/pole.toml")
    assert scene.names == ("table", "pole")
