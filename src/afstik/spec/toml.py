"""Writing TOML: the one writer behind ``run.toml`` and supervisor spec files.

`tomllib` reads TOML but does not write it; [`value`][afstik.spec.toml.value] spells one
value (floats losslessly, ``repr``) and [`dumps`][afstik.spec.toml.dumps] a whole document of
scalars, lists, tables and arrays of tables. What [`dumps`][afstik.spec.toml.dumps] writes,
``tomllib.loads`` reads back equal.

Example
-------
>>> import tomllib
>>> doc = {"dt": 0.001, "q0": [0.0, 2.8], "supervisor": {"name": "s", "inputs": [{"kind": "d"}]}}
>>> print(dumps(doc))
dt = 0.001
q0 = [0.0, 2.8]
<BLANKLINE>
[supervisor]
name = "s"
<BLANKLINE>
[[supervisor.inputs]]
kind = "d"
<BLANKLINE>
>>> tomllib.loads(dumps(doc)) == doc
True
"""

from __future__ import annotations

import json
import math
import re

__all__ = ["value", "dumps"]

_BARE = re.compile(r"[A-Za-z0-9_-]+")


def value(v) -> str:
    """One TOML value: a string, bool, int, float (lossless) or a list of them."""
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {value(x)}" for k, x in v.items()) + "}"
    return "[" + ", ".join(value(x) for x in v) + "]"


def _key(k: str) -> str:
    return k if _BARE.fullmatch(k) else json.dumps(k, ensure_ascii=False)


def _is_table_array(v) -> bool:
    return isinstance(v, list | tuple) and bool(v) and all(isinstance(x, dict) for x in v)


def _table(doc: dict, path: str, lines: list[str]) -> None:
    subs = []
    for k, v in doc.items():
        if v is None:
            continue
        if isinstance(v, dict) or _is_table_array(v):
            subs.append((k, v))
        else:
            lines.append(f"{_key(k)} = {value(v)}")
    for k, v in subs:
        name = f"{path}.{_key(k)}" if path else _key(k)
        for item in [v] if isinstance(v, dict) else v:
            lines += ["", f"[[{name}]]" if not isinstance(v, dict) else f"[{name}]"]
            _table(item, name, lines)


def dumps(doc: dict) -> str:
    """``doc`` as TOML text; ``None`` values are left out (TOML has no null)."""
    lines: list[str] = []
    _table(doc, "", lines)
    return "\n".join(lines) + "\n"
