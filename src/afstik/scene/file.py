"""Scene files: obstacles as TOML tables, and their one reader.

A scene file holds one ``[[obstacle]]`` table per obstacle; every length is
in metres, every point in the world frame of the robot's base, angles in
radians:

    [[obstacle]]
    name = "table"            # distinct within the file
    shape = "halfspace"       # solid where normal . x <= offset
    normal = [0.0, 0.0, 1.0]
    offset = -0.05            # m

    [[obstacle]]
    name = "pole"
    shape = "capsule"         # the points within radius of the segment a-b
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
    rpy = [0.0, 0.0, 0.3]     # optional, default 0: roll, pitch, yaw

A malformed file raises [`ConfigError`][afstik.errors.FileError] (a
[`FileError`][afstik.errors.FileError]) naming the file; a bad value (an
unknown shape or key, a missing key, a radius <= 0, a NaN, a duplicate name)
raises [`InputError`][afstik.errors.InputError] naming the file, the
obstacle, the field, the value and what is allowed.

Example
-------
>>> scene = parse_scene('[[obstacle]]\\nname = "b"\\nshape = "sphere"\\n'
...                     'centre = [0.5, 0, 0.4]\\nradius = 0.05\\n')
>>> scene.obstacles[0]
Sphere('b', centre=[0.5, 0.0, 0.4], radius=0.05)
"""

from __future__ import annotations

import tomllib
from collections.abc import Callable
from pathlib import Path

from afstik.errors import FileError, InputError
from afstik.io import read_input_text
from afstik.scene.scene import Scene
from afstik.scene.shapes import SHAPES, Shape

__all__ = ["read_scene", "parse_scene", "scene_from_tables", "SceneFileError", "SHAPE_KEYS"]

#: The keys of each shape's table besides ``name`` and ``shape`` (required, optional).
SHAPE_KEYS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "sphere": (("centre", "radius"), ()),
    "capsule": (("a", "b", "radius"), ()),
    "box": (("centre", "half_extents"), ("rpy",)),
    "halfspace": (("normal",), ("offset",)),
}


class SceneFileError(FileError):
    """A scene file cannot be read or is not TOML (not a value problem)."""


def read_scene(path) -> Scene:
    """The checked [`Scene`][afstik.scene.scene.Scene] of the scene file at ``path``."""
    name = str(path)
    text = read_input_text(Path(name), SceneFileError(f"{name}: no such file"), SceneFileError)
    return parse_scene(text, name)


def parse_scene(text: str, name: str = "<scene>") -> Scene:
    """The checked [`Scene`][afstik.scene.scene.Scene] of scene-file ``text`` (module docstring)."""
    try:
        doc = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, RecursionError, ValueError) as exc:
        msg = " ".join(str(exc).split())[:200]
        raise SceneFileError(f"{name}: not valid TOML: {msg}") from None
    for key, v in doc.items():
        if key != "obstacle":
            raise InputError(f"{name}: key {key!r}", v, "[[obstacle]] tables only")
    return scene_from_tables(doc.get("obstacle", []), name)


def scene_from_tables(tables, name: str = "<scene>") -> Scene:
    """The checked [`Scene`][afstik.scene.scene.Scene] of a list of obstacle tables (the
    ``[[obstacle]]`` tables of a scene file, or the ``[[scene]]`` tables of a ``run.toml``)."""
    if not isinstance(tables, list | tuple) or not all(isinstance(t, dict) for t in tables):
        raise InputError(f"{name}: obstacle", tables, "[[obstacle]] tables")
    obstacles = [_obstacle(t, name, i + 1) for i, t in enumerate(tables)]
    try:
        return Scene(obstacles)
    except InputError as exc:
        raise InputError(f"{name}: {exc.field}", exc.value, exc.allowed) from None


def _obstacle(table: dict, name: str, number: int) -> Shape:
    """The ``number``-th ``[[obstacle]]`` table of ``name`` as a shape."""
    where = f"{name}: obstacle {number}"
    shape = table.get("shape")
    if shape not in SHAPES:
        raise InputError(f"{where}: shape", shape, "one of " + ", ".join(SHAPES))
    required, optional = SHAPE_KEYS[shape]
    allowed = ("name", "shape", *required, *optional)
    for key, v in table.items():
        if key not in allowed:
            raise InputError(
                f"{where}: key {key!r}", v, f"the keys of a {shape}: {', '.join(allowed)}"
            )
    for key in ("name", *required):
        if key not in table:
            raise InputError(
                f"{where}: {key}", None, f"a value (a {shape} needs {', '.join(required)})"
            )
    values = {k: v for k, v in table.items() if k not in ("name", "shape")}
    try:
        make: Callable[..., Shape] = SHAPES[shape]
        return make(table["name"], **values)
    except InputError as exc:
        field = (
            exc.field if exc.field.startswith("obstacle ") else f"obstacle {number}: {exc.field}"
        )
        raise InputError(f"{name}: {field}", exc.value, exc.allowed) from None
