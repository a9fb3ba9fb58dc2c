"""Supervisor specs as TOML files (read with `tomllib`, written by hand).

The schema is [`SupervisorSpec.to_dict`][afstik.fuzzy.spec.SupervisorSpec.to_dict]
(``docs/supervisors.md``):

    name = "my-supervisor"
    tnorm = "product"            # or "min"
    kd_mode = "paper"            # or "critical" (kd = 2 sqrt(kp); kd unused)
    output = "absolute"          # or "increment": K = k0 + dK
    k0 = [450.0, 450.0]          # nominal kp0 (1/s^2), kd0 (1/s), increment mode
    output_labels = ["L", "M", "H"]
    kp = [50.0, 400.0, 900.0]    # 1/s^2, one centre per output label
    kd = [20.0, 40.0, 60.0]      # 1/s
    rules = [["H", "M", "L"]]    # one row per label of the first input
                                 # (one row in all for a single input)
    [[inputs]]
    kind = "d"                   # e, e_dot, abs_e, abs_e_dot or d
    peaks = [-0.01, 0.0, 0.002]  # strictly increasing, 2 to 9
    labels = ["N", "Z", "P"]

Every error names the file, the key, the value and what is allowed, e.g.
``sup.toml: inputs[0].peaks: got [0.1, 0.0]; allowed: 2 to 9 strictly
increasing finite numbers``.

Example
-------
>>> from afstik.fuzzy.spec import PAPER_SPECS
>>> text = dumps(PAPER_SPECS["afstik"])
>>> loads(text) == PAPER_SPECS["afstik"]
True
"""

from __future__ import annotations

import tomllib

from afstik.errors import FileError, InputError
from afstik.fuzzy.spec import SupervisorSpec
from afstik.io import MAX_INPUT_BYTES, read_input_text
from afstik.spec.toml import value as _value

__all__ = ["dumps", "loads", "load", "MAX_FILE_BYTES"]

#: Largest supervisor file read, in bytes.
MAX_FILE_BYTES = MAX_INPUT_BYTES


def dumps(spec: SupervisorSpec) -> str:
    """The spec as TOML text (floats written losslessly, [`loads`][afstik.fuzzy.spec_toml.loads]
    gives it back)."""
    doc = spec.to_dict()
    lines = [f"# afstik supervisor spec: {spec.n_rules} rules on "
             + ", ".join(i.kind for i in spec.inputs)]  # fmt: skip
    for key, v in doc.items():
        if key in ("inputs", "rules"):
            continue
        lines.append(f"{key} = {_value(v)}")
    lines.append("rules = [")
    lines += [f"    {_value(row)}," for row in doc["rules"]]
    lines.append("]")
    for inp in doc["inputs"]:
        lines += ["", "[[inputs]]"] + [f"{k} = {_value(v)}" for k, v in inp.items()]
    return "\n".join(lines) + "\n"


def loads(text: str, name: str = "<supervisor>") -> SupervisorSpec:
    """Parse and validate TOML text; errors are prefixed with ``name``."""
    try:
        doc = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, RecursionError, ValueError) as exc:
        msg = " ".join(str(exc).split())[:200]
        raise FileError(f"{name}: not valid TOML: {msg}") from None
    return SupervisorSpec.from_dict(doc, where=name)


def load(path) -> SupervisorSpec:
    """Read and validate a ``.toml`` supervisor file."""
    name = str(path)
    missing = InputError("supervisor", name, "an existing .toml, .fll or .fis file")
    return loads(read_input_text(path, missing, FileError), name)
