"""Supervisor specs as MATLAB Fuzzy Logic Toolbox files (``.fis``).

Read by MATLAB's ``readfis`` and by GNU Octave's fuzzy-logic-toolkit. As in
[`afstik.fuzzy.fll`][afstik.fuzzy.fll], the file holds the fuzzy system only (afstik clips
the inputs before it):

* ``[System]``: ``Type='sugeno'``, ``AndMethod='prod'`` (product t-norm) or
  ``'min'``, ``OrMethod='max'`` (unused), ``ImpMethod='prod'``,
  ``AggMethod='sum'``, ``DefuzzMethod='wtaver'``. ``AggMethod`` matters:
  Octave's toolkit merges rule outputs at the same location with it before
  the weighted average, and only ``'sum'`` keeps afstik's centre average
  (``'max'`` would drop the strength of all but one rule per label);
* ``[InputK]``: ``Name`` = the input's kind (``e``, ``e_dot``, ``abs_e``,
  ``abs_e_dot``, ``d``), ``Range`` = ``[p_0 p_{n-1}]``, ``trimf`` triangles
  at the neighbouring peaks (edges extended outwards by one cell). Neither
  toolbox is relied on to clip: afstik passes the clipped inputs;
* ``[Output1]`` ``kp`` (1/s^2) and ``[Output2]`` ``kd`` (1/s): one
  ``constant`` MF per output label, in gain units;
* ``[Rules]``: one line per table cell, ``i j, c c (1) : 1`` (AND).

A ``% afstik: {...}`` comment carries the name, output mode, ``k0`` and
exact increments (``%`` lines are comments to both readers), so that
[`loads`][afstik.fuzzy.fis.loads] of [`dumps`][afstik.fuzzy.fis.dumps] gives back the same spec.
``kd_mode="critical"`` is refused.

Example
-------
>>> from afstik.fuzzy.spec import PAPER_SPECS
>>> loads(dumps(PAPER_SPECS["afstik"])) == PAPER_SPECS["afstik"]
True
"""

from __future__ import annotations

import json
import math
import re
from typing import NamedTuple

from afstik.errors import InputError
from afstik.fuzzy.fll import _bad, _spec_from, check_exportable, triangles
from afstik.fuzzy.spec import FuzzyInput, SupervisorSpec

__all__ = ["dumps", "loads", "META_PREFIX"]

META_PREFIX = "% afstik:"
_AND = {"product": "prod", "min": "min"}


def _meta(spec: SupervisorSpec) -> str:
    doc = {"name": spec.name, "output": spec.output, "k0": list(spec.k0)}
    if spec.output == "increment":
        doc |= {"kp": list(spec.kp_centres), "kd": list(spec.kd_centres)}
    doc |= {k: getattr(spec, k) for k in ("tau_in", "tau_gain") if getattr(spec, k)}
    return json.dumps(doc)


def _vec(vals) -> str:
    return "[" + " ".join(repr(float(v)) for v in vals) + "]"


def dumps(spec: SupervisorSpec) -> str:
    """The spec as ``.fis`` text."""
    check_exportable(spec, "FIS")
    kp_c, kd_c = spec.gain_centres()
    n_in = len(spec.inputs)
    lines = [
        f"% afstik fuzzy supervisor {spec.name}: inputs clipped by afstik, outputs in 1/s^2, 1/s",
        f"{META_PREFIX} {_meta(spec)}",
        "",
        "[System]",
        f"Name='{spec.name}'",
        "Type='sugeno'",
        "Version=2.0",
        f"NumInputs={n_in}",
        "NumOutputs=2",
        f"NumRules={spec.n_rules}",
        f"AndMethod='{_AND[spec.tnorm]}'",
        "OrMethod='max'",
        "ImpMethod='prod'",
        "AggMethod='sum'",
        "DefuzzMethod='wtaver'",
    ]
    for k, inp in enumerate(spec.inputs, 1):
        lines += ["", f"[Input{k}]", f"Name='{inp.kind}'",
                  f"Range={_vec((inp.peaks[0], inp.peaks[-1]))}", f"NumMFs={inp.size}"]  # fmt: skip
        for j, (lab, tri) in enumerate(zip(inp.labels, triangles(inp.peaks), strict=True), 1):
            lines.append(f"MF{j}='{lab}':'trimf',{_vec(tri)}")
    for k, (name, cs) in enumerate((("kp", kp_c), ("kd", kd_c)), 1):
        lo, hi = min(cs), max(cs)
        lines += ["", f"[Output{k}]", f"Name='{name}'",
                  f"Range={_vec((lo, hi if hi > lo else lo + 1.0))}",
                  f"NumMFs={len(cs)}"]  # fmt: skip
        for j, (lab, c) in enumerate(zip(spec.output_labels, cs, strict=True), 1):
            lines.append(f"MF{j}='{lab}':'constant',[{c!r}]")
    lines += ["", "[Rules]"]
    rules = spec.rule_array()
    if n_in == 1:
        for i, out in enumerate(rules):
            lines.append(f"{i + 1}, {out + 1} {out + 1} (1) : 1")
    else:
        for i in range(rules.shape[0]):
            for j in range(rules.shape[1]):
                out = int(rules[i, j]) + 1
                lines.append(f"{i + 1} {j + 1}, {out} {out} (1) : 1")
    return "\n".join(lines) + "\n"


_KV = re.compile(r"^(\w+)\s*=\s*(.*)$")
_MF = re.compile(r"^MF(\d+)\s*=\s*'([^']*)'\s*:\s*'([^']*)'\s*,\s*\[([^\]]*)\]\s*$")
_RULE = re.compile(r"^([\d\s]+),([\d\s]+)\(\s*([^)]*)\)\s*:\s*(\d+)\s*$")


def loads(text: str, name: str = "<fis>") -> SupervisorSpec:
    """Parse ``.fis`` text written by [`dumps`][afstik.fuzzy.fis.dumps] (or an equivalent system)
    into a spec."""
    meta, sections, rules = _sections(text, name)
    system = sections.get("System")
    if system is None:
        raise _bad(name, "[System]", None, "a [System] section")
    n_in, tnorm = _system(system, name)
    fin = [_input(sections.get(f"Input{k}"), k, n_in, name) for k in range(1, n_in + 1)]
    out_labels, centres = _outputs(sections, name)
    cells = _rule_cells(rules, tuple(i.size for i in fin), len(out_labels), name)
    engine = system.get("Name")
    return _spec_from(name, meta, engine, "", fin, cells, out_labels, centres, tnorm or "product")


class _Parsed(NamedTuple):
    """A ``.fis`` file read line by line: the afstik comment's JSON, the sections, the rules."""

    meta: dict
    sections: dict[str, dict]
    rules: list[str]


def _sections(text: str, name: str) -> _Parsed:
    """``(meta, sections, rules)``: the afstik comment, each section's keys and MFs, the rules."""
    meta: dict = {}
    sections: dict[str, dict] = {}
    rules: list[str] = []
    cur = None
    for raw in text.splitlines():
        line = raw.strip()
        if line.startswith(META_PREFIX):
            try:
                meta = json.loads(line[len(META_PREFIX) :])
            except (json.JSONDecodeError, RecursionError):
                raise _bad(name, "afstik comment", line, "a JSON object") from None
            if not isinstance(meta, dict):
                raise _bad(name, "afstik comment", line, "a JSON object")
            continue
        if not line or line[0] in "%#":
            continue
        if line.startswith("[") and line.endswith("]"):
            cur = line[1:-1]
            sections[cur] = {"mfs": []}
            continue
        if cur == "Rules":
            rules.append(line)
            continue
        m = _MF.match(line)
        if m and cur is not None:
            sections[cur]["mfs"].append((m.group(2), m.group(3), _nums(name, line, m.group(4))))
            continue
        m = _KV.match(line)
        if m and cur is not None:
            sections[cur][m.group(1)] = m.group(2).strip().strip("'")
    return _Parsed(meta, sections, rules)


def _system(system: dict, name: str) -> tuple[int, str | None]:
    """``(number of inputs, t-norm)`` of ``[System]``; only a system afstik evaluates passes."""
    if system.get("Type") != "sugeno" or system.get("DefuzzMethod") != "wtaver":
        raise _bad(name, "Type/DefuzzMethod", (system.get("Type"), system.get("DefuzzMethod")),
                   "sugeno with wtaver")  # fmt: skip
    if system.get("AggMethod", "sum") != "sum":
        raise _bad(name, "AggMethod", system.get("AggMethod"), "sum (keeps the centre average)")
    tnorm = {"prod": "product", "min": "min"}.get(system.get("AndMethod", ""))
    given = _nums(name, "NumInputs", system.get("NumInputs", ""))
    if given not in ([1.0], [2.0]):
        raise _bad(name, "NumInputs", system.get("NumInputs"), "1 or 2")
    n_in = int(given[0])
    if n_in == 2 and tnorm is None:
        raise _bad(name, "AndMethod", system.get("AndMethod"), "prod or min")
    return n_in, tnorm


def _input(sec: dict | None, k: int, n_in: int, name: str) -> FuzzyInput:
    """Input ``k``: triangles whose vertices are the neighbouring peaks, over [first, last peak]."""
    if sec is None:
        raise _bad(name, f"[Input{k}]", None, f"{n_in} input sections")
    kind = sec.get("Name", "")
    if not sec["mfs"]:
        raise _bad(name, f"[Input{k}]", kind, "an input with its MF lines")
    peaks, labels = [], []
    for lab, typ, par in sec["mfs"]:
        if typ != "trimf" or len(par) != 3:
            raise _bad(name, f"{kind}: MF {lab}", (typ, par), "trimf [a b c]")
        labels.append(lab)
        peaks.append(par[1])
    inp = FuzzyInput(kind, tuple(peaks), tuple(labels))
    for k2, ((lab, _, par), (a, b, c)) in enumerate(
        zip(sec["mfs"], triangles(inp.peaks), strict=True)
    ):
        ok_a = par[0] == a if k2 > 0 else par[0] <= b
        ok_c = par[2] == c if k2 < inp.size - 1 else par[2] >= b
        if not (ok_a and ok_c):
            raise _bad(
                name,
                f"{kind}: MF {lab}",
                par,
                "triangles whose vertices are the neighbouring peaks",
            )
    rng = tuple(_nums(name, f"{kind}: Range", sec.get("Range", "").strip("[]")))
    if rng != (inp.peaks[0], inp.peaks[-1]):
        raise _bad(name, f"{kind}: Range", rng, "[first peak, last peak]")
    return inp


def _outputs(sections: dict[str, dict], name: str) -> tuple[list, dict[str, list]]:
    """``(labels, centres)`` of the constant outputs ``kp`` and ``kd`` (same labels)."""
    out_labels: list | None = None
    centres: dict[str, list] = {}
    for k, key in ((1, "kp"), (2, "kd")):
        sec = sections.get(f"Output{k}")
        if sec is None or sec.get("Name") != key:
            raise _bad(
                name,
                f"[Output{k}]",
                None if sec is None else sec.get("Name"),
                f"an output named {key}",
            )
        labs, cs = [], []
        for lab, typ, par in sec["mfs"]:
            if typ != "constant" or len(par) != 1:
                raise _bad(name, f"{key}: MF {lab}", (typ, par), "constant [value]")
            labs.append(lab)
            cs.append(par[0])
        if out_labels is not None and labs != out_labels:
            raise _bad(name, f"{key}: MFs", labs, f"the labels of kp: {out_labels}")
        out_labels, centres[key] = labs, cs
    assert out_labels is not None
    return out_labels, centres


def _rule_cells(rules: list[str], shape: tuple[int, ...], n_out: int, name: str) -> tuple:
    """The rule table (output label index per input cell) from one rule line per cell."""
    n_in = len(shape)
    table: dict = {}
    for r in rules:
        m = _RULE.match(r)
        try:
            assert m
            ante = [int(v) for v in m.group(1).split()]
            cons = [int(v) for v in m.group(2).split()]
            assert float(m.group(3)) == 1.0 and int(m.group(4)) == 1
            assert len(ante) == n_in and len(cons) == 2 and cons[0] == cons[1]
            assert all(1 <= a <= s for a, s in zip(ante, shape, strict=True))
            assert 1 <= cons[0] <= n_out
        except (AssertionError, ValueError):
            raise _bad(
                name, "rule", r, "'i [j], c c (1) : 1' (weight 1, AND, same label)"
            ) from None
        table[tuple(a - 1 for a in ante)] = cons[0] - 1
    if len(table) != len(rules) or len(table) != math.prod(shape):
        raise _bad(name, "[Rules]", len(rules), f"one rule per cell of {shape}")
    if n_in == 1:
        return tuple(table[(i,)] for i in range(shape[0]))
    return tuple(tuple(table[(i, j)] for j in range(shape[1])) for i in range(shape[0]))


def _nums(name: str, field: str, text: str) -> list[float]:
    try:
        return [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        raise InputError(f"{name}: {field}", text, "numbers") from None
