"""Supervisor specs in FuzzyLite Language (``.fll``), for fuzzylite and pyfuzzylite.

The file describes the supervisor's fuzzy system only; afstik computes the
inputs (clipped, see [`afstik.fuzzy.spec`][afstik.fuzzy.spec]) before it:

* one ``InputVariable`` per fuzzy input, named ``e``, ``e_dot``, ``abs_e``,
  ``abs_e_dot`` or ``d``, ``range`` = the clipping universe ``[p_0, p_{n-1}]``
  (``lock-range: true``), one ``Triangle`` per label with vertices at the
  neighbouring peaks (the edge triangles extended outwards by one cell, which
  changes nothing inside the range);
* two Takagi-Sugeno ``OutputVariable`` s, ``kp`` (1/s^2) and ``kd`` (1/s),
  with one ``Constant`` term per output label in gain units (``k0`` added in
  increment mode), ``aggregation: none`` and ``WeightedAverage``: with no
  aggregation, pyfuzzylite 8 sums the strengths of rules that share a term,
  so the result is afstik's centre average;
* one ``RuleBlock`` with ``conjunction: AlgebraicProduct`` (product t-norm)
  or ``Minimum``, one rule per table cell:
  ``if e_dot is NL and e is NL then kp is M and kd is M``.

A ``# afstik: {...}`` comment line carries what the engine does not express
(the spec's name, output mode, ``k0`` and the exact increments), so that
[`loads`][afstik.fuzzy.fll.loads] of [`dumps`][afstik.fuzzy.fll.dumps] gives back the same spec;
without it the file is read as an absolute-mode spec. ``kd_mode="critical"`` (kd = 2 sqrt(kp)) is
not a rule output and is refused.

Example
-------
>>> from afstik.fuzzy.spec import PAPER_SPECS
>>> loads(dumps(PAPER_SPECS["rrb-afstik"])) == PAPER_SPECS["rrb-afstik"]
True
"""

from __future__ import annotations

import json
import math
from typing import Any, NamedTuple

from afstik.errors import InputError, check_vector
from afstik.files.jsondoc import number
from afstik.fuzzy.spec import FuzzyInput, SupervisorSpec

__all__ = ["dumps", "loads", "triangles", "META_PREFIX", "check_exportable"]

META_PREFIX = "# afstik:"
_CONJ = {"product": "AlgebraicProduct", "min": "Minimum"}


def check_exportable(spec: SupervisorSpec, fmt: str) -> None:
    """Refuse what an FLL or FIS file cannot express (``kd_mode="critical"``)."""
    if spec.kd_mode != "paper":
        raise InputError(
            "kd_mode", spec.kd_mode, f"paper for {fmt} export (kd = 2 sqrt(kp) is no rule output)"
        )


def triangles(peaks) -> list[tuple[float, float, float]]:
    """``(a, b, c)`` of each triangle: the neighbouring peaks, edges extended by one cell."""
    p = list(peaks)
    out = []
    for k, b in enumerate(p):
        a = p[k - 1] if k > 0 else p[0] - (p[1] - p[0])
        c = p[k + 1] if k < len(p) - 1 else p[-1] + (p[-1] - p[-2])
        out.append((a, b, c))
    return out


def _meta(spec: SupervisorSpec) -> str:
    doc = {"name": spec.name, "output": spec.output, "k0": list(spec.k0)}
    if spec.output == "increment":
        doc |= {"kp": list(spec.kp_centres), "kd": list(spec.kd_centres)}
    doc |= {k: getattr(spec, k) for k in ("tau_in", "tau_gain") if getattr(spec, k)}
    return json.dumps(doc)


def dumps(spec: SupervisorSpec) -> str:
    """The spec as FLL text."""
    check_exportable(spec, "FLL")
    kp_c, kd_c = spec.gain_centres()
    lines = [
        f"# afstik fuzzy supervisor {spec.name!r}: inputs clipped by afstik, outputs in 1/s^2, 1/s",
        f"{META_PREFIX} {_meta(spec)}",
        f"Engine: {spec.name}",
    ]
    if spec.description:
        lines.append(f"  description: {' '.join(spec.description.split())}")
    for inp in spec.inputs:
        lines += [
            f"InputVariable: {inp.kind}",
            "  enabled: true",
            f"  range: {inp.peaks[0]!r} {inp.peaks[-1]!r}",
            "  lock-range: true",
        ]
        for lab, (a, b, c) in zip(inp.labels, triangles(inp.peaks), strict=True):
            lines.append(f"  term: {lab} Triangle {a!r} {b!r} {c!r}")
    for name, cs in (("kp", kp_c), ("kd", kd_c)):
        lo, hi = min(cs), max(cs)
        lines += [
            f"OutputVariable: {name}",
            "  enabled: true",
            f"  range: {lo!r} {hi if hi > lo else lo + 1.0!r}",
            "  lock-range: false",
            "  aggregation: none",
            "  defuzzifier: WeightedAverage TakagiSugeno",
            "  default: nan",
            "  lock-previous: false",
        ]
        lines += [
            f"  term: {lab} Constant {c!r}" for lab, c in zip(spec.output_labels, cs, strict=True)
        ]
    lines += [
        "RuleBlock: rules",
        "  enabled: true",
        f"  conjunction: {_CONJ[spec.tnorm]}",  # unused with one input, kept for the round trip
        "  disjunction: none",
        "  implication: none",
        "  activation: General",
    ]
    for cond, out in _rule_cells(spec):
        lab = spec.output_labels[out]
        lines.append(f"  rule: if {cond} then kp is {lab} and kd is {lab}")
    return "\n".join(lines) + "\n"


def _rule_cells(spec: SupervisorSpec):
    a = spec.inputs[0]
    if len(spec.inputs) == 1:
        for i, out in enumerate(spec.rules):
            yield f"{a.kind} is {a.labels[i]}", out
        return
    b = spec.inputs[1]
    for i, row in enumerate(spec.rules):
        for j, out in enumerate(row):
            yield f"{a.kind} is {a.labels[i]} and {b.kind} is {b.labels[j]}", out


def loads(text: str, name: str = "<fll>") -> SupervisorSpec:
    """Parse FLL text written by [`dumps`][afstik.fuzzy.fll.dumps] (or an equivalent engine) into a
    spec.

    Accepts only what a spec can be: 1 or 2 inputs named by their kind, triangle
    partitions whose vertices are the neighbouring peaks, Constant ``kp`` and
    ``kd`` terms with the same labels, one rule per cell, weighted average.
    """
    p = _read(text, name)
    if not p.inputs or len(p.inputs) > 2:
        raise _bad(name, "InputVariable", len(p.inputs), "1 or 2 input variables")
    fin = [_input(d, name) for d in p.inputs]
    out_labels, centres = _outputs(p.outputs, name)
    table = _rules(name, p.rules, fin, out_labels)
    tnorm = {"AlgebraicProduct": "product", "Minimum": "min"}.get(p.conjunction)
    if len(fin) == 2 and tnorm is None:
        raise _bad(name, "conjunction", p.conjunction, "AlgebraicProduct or Minimum")
    return _spec_from(
        name, p.meta, p.engine, p.description, fin, table, out_labels, centres, tnorm or "product"
    )


def _bad(name: str, field: str, value, allowed: str) -> InputError:
    """The one-line error of a field of the file ``name`` (FLL or ``.fis``)."""
    return InputError(f"{name}: {field}", value, allowed)


class _Parsed(NamedTuple):
    """An FLL engine read line by line, before any check of what it says."""

    meta: dict
    engine: str | None
    description: str
    inputs: list[dict]
    outputs: dict[str, dict]
    rules: list[str]
    conjunction: str


def _read(text: str, name: str) -> _Parsed:
    """The afstik comment, the engine's name and description, its variables, rules and t-norm."""
    meta, engine, desc = {}, None, ""
    inputs: list[dict] = []
    outputs: dict[str, dict] = {}
    rules: list[str] = []
    conj = "none"
    cur: dict[str, Any] | None = None
    for raw in text.splitlines():
        if raw.strip().startswith(META_PREFIX):
            try:
                meta = json.loads(raw.strip()[len(META_PREFIX) :])
            except (json.JSONDecodeError, RecursionError):
                raise _bad(name, "afstik comment", raw.strip(), "a JSON object") from None
            if not isinstance(meta, dict):
                raise _bad(name, "afstik comment", raw.strip(), "a JSON object")
            continue
        line = raw.split("#", 1)[0].strip()
        if not line or ":" not in line:
            continue
        key, val = (s.strip() for s in line.split(":", 1))
        if key == "Engine":
            engine = val
        elif key == "description":
            desc = val
        elif key == "InputVariable":
            cur = {"kind": val, "terms": [], "range": None}
            inputs.append(cur)
        elif key == "OutputVariable":
            cur = {"terms": [], "defuzzifier": "", "aggregation": "none"}
            outputs[val] = cur
        elif key == "RuleBlock":
            cur = None
        elif key == "term" and cur is not None:
            parts = val.split()
            cur["terms"].append(parts)
        elif key == "range" and cur is not None:
            cur["range"] = val.split()
        elif key in ("defuzzifier", "aggregation") and cur is not None:
            cur[key] = val
        elif key == "conjunction":
            conj = val
        elif key == "rule":
            rules.append(val)
    return _Parsed(meta, engine, desc, inputs, outputs, rules, conj)


def _input(d: dict, name: str) -> FuzzyInput:
    """One input variable: triangles whose vertices are the neighbouring peaks."""
    peaks, labels = [], []
    for t in d["terms"]:
        if len(t) != 5 or t[1] != "Triangle":
            raise _bad(name, f"{d['kind']}: term", " ".join(t), "'NAME Triangle a b c'")
        labels.append(t[0])
        peaks.append(_num(name, f"{d['kind']}: term {t[0]}", t[3]))
    inp = FuzzyInput(d["kind"], tuple(peaks), tuple(labels))
    for t, (a, b, c) in zip(d["terms"], triangles(inp.peaks), strict=True):
        ta, tc = _num(name, "term", t[2]), _num(name, "term", t[4])
        k = labels.index(t[0])
        ok_a = ta == a if k > 0 else ta <= b
        ok_c = tc == c if k < len(peaks) - 1 else tc >= b
        if not (ok_a and ok_c):
            raise _bad(name, f"{d['kind']}: term {t[0]}", " ".join(t),
                       "triangles whose vertices are the neighbouring peaks")  # fmt: skip
    if d["range"] is not None:
        rng = tuple(_num(name, f"{d['kind']}: range", v) for v in d["range"])
        if rng != (inp.peaks[0], inp.peaks[-1]):
            raise _bad(name, f"{d['kind']}: range", " ".join(d["range"]), "the first and last peak")
    return inp


def _outputs(outputs: dict[str, dict], name: str) -> tuple[list, dict[str, list]]:
    """``(labels, centres)`` of the Constant outputs ``kp`` and ``kd`` (same labels)."""
    out_labels: list | None = None
    centres: dict[str, list] = {}
    for key in ("kp", "kd"):
        if key not in outputs:
            raise _bad(name, "OutputVariable", sorted(outputs), "kp and kd")
        o = outputs[key]
        if not o["defuzzifier"].startswith("WeightedAverage") or o["aggregation"] not in (
            "none",
            "UnboundedSum",
        ):
            raise _bad(
                name, f"{key}: defuzzifier", o["defuzzifier"], "WeightedAverage, aggregation none"
            )
        labs, cs = [], []
        for t in o["terms"]:
            if len(t) != 3 or t[1] != "Constant":
                raise _bad(name, f"{key}: term", " ".join(t), "'NAME Constant value'")
            labs.append(t[0])
            cs.append(_num(name, f"{key}: term {t[0]}", t[2]))
        if out_labels is not None and labs != out_labels:
            raise _bad(name, f"{key}: terms", labs, f"the labels of kp: {out_labels}")
        out_labels, centres[key] = labs, cs
    assert out_labels is not None
    return out_labels, centres


def _numbers(v) -> bool:
    """A list of finite numbers (not bools)."""
    return isinstance(v, list) and all(number(x) for x in v)


def _num(name: str, field: str, text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise InputError(f"{name}: {field}", text, "a number") from None
    return v


def _rules(name, rules, fin, out_labels):
    shape = tuple(i.size for i in fin)
    table: dict = {}
    for r in rules:
        words = r.split()
        try:
            assert words[0] == "if"
            then = words.index("then")
            cond, cons = words[1:then], words[then + 1 :]
            idx = []
            for k, inp in enumerate(fin):
                var, is_, lab = cond[4 * k : 4 * k + 3]
                assert var == inp.kind and is_ == "is"
                idx.append(inp.labels.index(lab))
                assert len(cond) == 4 * len(fin) - 1 and (k == 0 or cond[4 * k - 1] == "and")
            assert cons[0] == "kp" and cons[1] == "is" and cons[3] == "and" and cons[4] == "kd"
            assert cons[5] == "is" and cons[2] == cons[6] and len(cons) == 7
            out = out_labels.index(cons[2])
        except (AssertionError, ValueError, IndexError):
            raise InputError(
                f"{name}: rule", r, "'if IN is L [and IN is L] then kp is O and kd is O' (same O)"
            ) from None
        table[tuple(idx)] = out
    if len(table) != len(rules) or len(table) != math.prod(shape):
        raise InputError(f"{name}: rules", len(rules), f"one rule per cell of {shape}")
    if len(shape) == 1:
        return tuple(table[(i,)] for i in range(shape[0]))
    return tuple(tuple(table[(i, j)] for j in range(shape[1])) for i in range(shape[0]))


def _spec_from(name, meta, engine, desc, fin, table, labels, centres, tnorm) -> SupervisorSpec:
    """The spec, undoing ``k0`` of increment mode (exactly, from the afstik comment)."""
    output = meta.get("output", "absolute")
    kp, kd = centres["kp"], centres["kd"]
    k0 = meta.get("k0", (450.0, 450.0))
    if not isinstance(k0, list | tuple) or len(k0) != 2:
        raise InputError(f"{name}: afstik comment: k0", k0, "two numbers")
    k0 = tuple(check_vector(f"{name}: afstik comment: k0", k0, 2))
    if output == "increment":
        inc_p, inc_d = meta.get("kp"), meta.get("kd")
        if not (_numbers(inc_p) and _numbers(inc_d)):
            inc_p = inc_d = None  # not the comment afstik wrote: the constants are the truth
        tol = lambda a, b: abs(a - b) <= 1e-9 * max(1.0, abs(b))  # noqa: E731
        if (
            isinstance(inc_p, list) and isinstance(inc_d, list)
            and len(inc_p) == len(kp) and len(inc_d) == len(kd)
            and all(tol(k0[0] + float(a), b) for a, b in zip(inc_p, kp, strict=True))
            and all(tol(k0[1] + float(a), b) for a, b in zip(inc_d, kd, strict=True))
        ):  # fmt: skip
            kp, kd = [float(v) for v in inc_p], [float(v) for v in inc_d]
        else:  # the constants were edited: they are the truth
            kp, kd = [v - k0[0] for v in kp], [v - k0[1] for v in kd]
    try:
        return SupervisorSpec(
            name=str(meta.get("name", engine or "imported")),
            inputs=tuple(fin),
            rules=table,
            output_labels=tuple(labels),
            kp_centres=tuple(kp),
            kd_centres=tuple(kd),
            tnorm=tnorm,
            output=output,
            k0=k0,
            description=desc,
            tau_in=meta.get("tau_in", 0.0),  # the filters live in the afstik comment only
            tau_gain=meta.get("tau_gain", 0.0),
        )
    except InputError as exc:
        raise InputError(f"{name}: {exc.field}", exc.value, exc.allowed) from None
