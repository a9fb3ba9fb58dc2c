"""Supervisor specs by name or file, in the three formats afstik reads and writes.

* ``toml`` ([`afstik.fuzzy.spec_toml`][afstik.fuzzy.spec_toml]): afstik's own schema, every field;
* ``fll`` ([`afstik.fuzzy.fll`][afstik.fuzzy.fll]): FuzzyLite Language, for fuzzylite/pyfuzzylite;
* ``fis`` ([`afstik.fuzzy.fis`][afstik.fuzzy.fis]): MATLAB / GNU Octave fuzzy-logic-toolkit.

[`resolve`][afstik.fuzzy.formats.resolve] turns a built-in name (``afstik``, ``rrb-afstik``,
``rrbsi-afstik``) or a ``.toml``/``.fll``/``.fis`` path into a validated
[`SupervisorSpec`][afstik.fuzzy.spec.SupervisorSpec].

Example
-------
>>> spec = resolve("rrbsi-afstik")
>>> from_text(dumps(spec, "fis"), "fis") == spec
True
"""

from __future__ import annotations

from pathlib import Path

from afstik.errors import FileError, InputError, check_choice
from afstik.fuzzy import fis, fll, spec_toml
from afstik.fuzzy.spec import PAPER_SPECS, SupervisorSpec
from afstik.io import read_input_text

__all__ = ["FORMATS", "dumps", "from_text", "load", "resolve"]

FORMATS = ("toml", "fll", "fis")
_MODULES = {"toml": spec_toml, "fll": fll, "fis": fis}


def dumps(spec: SupervisorSpec, fmt: str) -> str:
    """The spec as text in ``fmt`` (``toml``, ``fll`` or ``fis``)."""
    return _MODULES[check_choice("format", fmt, FORMATS)].dumps(spec)


def from_text(text: str, fmt: str, name: str = "<supervisor>") -> SupervisorSpec:
    """Parse ``text`` in ``fmt``; errors are prefixed with ``name``."""
    module = _MODULES[check_choice("format", fmt, FORMATS)]
    try:
        return module.loads(text, name)
    except InputError as exc:
        # a spec's own checks (e.g. an input's peaks) do not know the file
        if exc.field.startswith(f"{name}: "):
            raise
        raise InputError(f"{name}: {exc.field}", exc.value, exc.allowed) from None


def load(path) -> SupervisorSpec:
    """Read a ``.toml``, ``.fll`` or ``.fis`` supervisor file (by its suffix)."""
    p = Path(path)
    fmt = p.suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise InputError("supervisor", str(path), "a .toml, .fll or .fis file")
    if fmt == "toml":
        return spec_toml.load(p)
    missing = InputError("supervisor", str(path), "an existing .toml, .fll or .fis file")
    return from_text(read_input_text(p, missing, FileError), fmt, str(path))


def resolve(name_or_path: str | Path) -> SupervisorSpec:
    """A built-in spec by name, or a spec file by path."""
    if isinstance(name_or_path, str) and name_or_path in PAPER_SPECS:
        return PAPER_SPECS[name_or_path]
    p = Path(name_or_path)
    if p.suffix.lower().lstrip(".") not in FORMATS:
        allowed = ", ".join(PAPER_SPECS) + " or a .toml, .fll or .fis file"
        raise InputError("supervisor", str(name_or_path), allowed)
    return load(p)
