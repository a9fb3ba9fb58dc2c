"""A scene: named obstacles the robot keeps clear of.

A [`Scene`][afstik.scene.scene.Scene] holds obstacles
([`afstik.scene.shapes`][afstik.scene.shapes]) with distinct names, in world
axes (m). It is read from a TOML file by
[`read_scene`][afstik.scene.file.read_scene] and written back by
[`Scene.to_toml`][afstik.scene.scene.Scene.to_toml].

Example
-------
>>> from afstik.scene.shapes import HalfSpace, Sphere
>>> scene = Scene([HalfSpace("table", [0, 0, 1], 0.0), Sphere("ball", [0.5, 0, 0.4], 0.05)])
>>> scene.names
('table', 'ball')
"""

from __future__ import annotations

from collections.abc import Iterable

from afstik.errors import InputError
from afstik.scene.shapes import Shape

__all__ = ["Scene"]


class Scene:
    """Obstacles with distinct names.

    Parameters
    ----------
    obstacles : iterable of Shape
        Spheres, capsules, boxes and half-spaces (m, world axes).
    """

    def __init__(self, obstacles: Iterable[Shape] = ()):
        self.obstacles: tuple[Shape, ...] = tuple(obstacles)
        seen: set[str] = set()
        for ob in self.obstacles:
            if not isinstance(ob, Shape):
                raise InputError("obstacles", repr(ob), "Sphere, Capsule, Box or HalfSpace objects")
            if ob.name in seen:
                raise InputError("name", ob.name, "a name no other obstacle of the scene has")
            seen.add(ob.name)

    @property
    def names(self) -> tuple[str, ...]:
        """The obstacles' names, in order."""
        return tuple(ob.name for ob in self.obstacles)

    def __len__(self) -> int:
        return len(self.obstacles)

    def describe(self) -> list[dict]:
        """Each obstacle as plain values, with its name (the scene file's tables)."""
        return [{"name": ob.name, **ob.describe()} for ob in self.obstacles]

    def to_toml(self) -> str:
        """The scene as a scene file that [`parse_scene`][afstik.scene.file.parse_scene] reads
        back to the same obstacles (floats written with ``repr``: exact)."""
        out = []
        for table in self.describe():
            out.append("[[obstacle]]")
            for key, v in table.items():
                out.append(f"{key} = {_value(v)}")
            out.append("")
        return "\n".join(out)

    def __repr__(self) -> str:
        return f"Scene({', '.join(self.names) or 'empty'})"


def _value(v) -> str:
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(repr(float(x)) for x in v) + "]"
    return repr(float(v))
