"""The one reader of the JSON documents afstik writes and reads back.

[`read_json`][afstik.files.jsondoc.read_json] parses a file (one line naming it on a syntax
error); [`Keys`][afstik.files.jsondoc.Keys] checks a document's keys and their types, so
a reader states its document's shape in one place.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from afstik.errors import InputError
from afstik.files.text import read_text

__all__ = ["read_json", "Keys", "number", "count", "text", "text_list", "mapping", "optional"]

Check = Callable[[Any], bool]


def read_json(path: str | os.PathLike, what: str, *, max_bytes: int | None = None) -> Any:
    """The parsed JSON document of ``path``; else [`InputError`][afstik.errors.InputError].

    The error names the file and, for a syntax error, the line.

    ``NaN`` and ``Infinity`` (not JSON) are refused: afstik writes ``null`` for them.

    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "m.json"
    >>> _ = p.write_text('{"a": 1,\\n "b": }')
    >>> try:
    ...     read_json(p, "a document")
    ... except InputError as exc:
    ...     print(str(exc).split(", ", 1)[1])
    line 2: got 'not JSON (Expecting value)'; allowed: a document
    """
    raw = read_text(path, what, max_bytes=max_bytes)

    def no_constant(name: str) -> Any:
        raise ValueError(f"{name} is not JSON")

    try:
        return json.loads(raw, parse_constant=no_constant)
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}, line {exc.lineno}", f"not JSON ({exc.msg})", what) from None
    except (ValueError, RecursionError) as exc:
        raise InputError(str(path), f"not JSON ({exc})", what) from None


def number(v: Any) -> bool:
    """A finite int or float (not a bool); an int too large for a float is not."""
    if not isinstance(v, int | float) or isinstance(v, bool):
        return False
    try:
        return math.isfinite(float(v))
    except OverflowError:
        return False


def count(v: Any) -> bool:
    """An int >= 0 (not a bool)."""
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


def text(v: Any) -> bool:
    """A string."""
    return isinstance(v, str)


def text_list(v: Any) -> bool:
    """A list of strings."""
    return isinstance(v, list) and all(isinstance(x, str) for x in v)


def mapping(v: Any) -> bool:
    """A JSON object."""
    return isinstance(v, dict)


def optional(check: Check) -> Check:
    """``check``, or ``null``."""
    return lambda v: v is None or check(v)


_DESCRIBE: dict[Check, str] = {
    number: "a finite number",
    count: "a whole number >= 0",
    text: "a string",
    text_list: "a list of strings",
    mapping: "an object",
}


@dataclass(frozen=True)
class Keys:
    """The keys of a JSON object: ``required`` and ``optional`` ones with their checks.

    ``extra`` (a regular expression) matches further keys that are allowed
    unchecked; any other key is refused, so a document damaged into another
    shape is not read as if it were whole.
    """

    required: dict[str, Check]
    optional: dict[str, Check] = field(default_factory=dict)
    extra: str | None = None
    allowed: dict[str, str] = field(default_factory=dict)

    def check(self, doc: Any, path: str | os.PathLike, what: str) -> dict:
        """``doc`` if it is an object of these keys, else one-line
        [`InputError`][afstik.errors.InputError]."""
        if not isinstance(doc, dict):
            raise InputError(str(path), type(doc).__name__, f"a JSON object ({what})")
        for key, ok in self.required.items():
            if key not in doc:
                raise InputError(f"{path}: key {key}", "missing", f"a required key of {what}")
            self._one(doc, key, ok, path)
        for key, ok in self.optional.items():
            if key in doc:
                self._one(doc, key, ok, path)
        known = set(self.required) | set(self.optional)
        for key in doc:
            if key not in known and not (self.extra and re.match(self.extra, key)):
                raise InputError(f"{path}: key {key}", "unknown", f"the keys of {what}")
        return doc

    def _one(self, doc: dict, key: str, ok: Check, path) -> None:
        if not ok(doc[key]):
            allowed = self.allowed.get(key) or _DESCRIBE.get(ok, "the type afstik writes")
            raise InputError(f"{path}: key {key}", doc[key], allowed)
