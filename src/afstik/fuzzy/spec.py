"""Fuzzy supervisors as data: [`SupervisorSpec`][afstik.fuzzy.spec.SupervisorSpec], and the paper's
three as specs.

A spec fixes everything a [`FuzzySupervisor`][afstik.fuzzy.supervisor.FuzzySupervisor]
computes, per task axis, from the error ``e`` (m or rad) and its rate
``e_dot`` (m/s or rad/s):

1. **Fuzzy inputs** (one or two), each one of `INPUT_KINDS` with its own
   triangle peaks ``p_0 < ... < p_{n-1}`` (non-uniform allowed), and clipped
   to its universe ``[p_0, p_{n-1}]``:

   * ``e``, ``e_dot``: the signal; ``abs_e``, ``abs_e_dot``: its magnitude;
   * ``d = |e|_c - |e_dot|_c`` with ``|e|_c = min(|e|, p_{n-1})`` and
     ``|e_dot|_c = min(|e_dot|, -p_0)``, so ``p_0 < 0 < p_{n-1}`` (for the
     paper's universe ``[-0.1, 0.1]`` this clips e and e_dot to
     ``[-0.1, 0.1]`` first, NOTES.md).

2. **Rules**: a complete table, one output label per combination of input
   labels (``rules[i]`` for one input, ``rules[i][j]`` for two, ``i`` indexing
   the first input's labels in ascending peak order). The strength of rule
   ``(i, j)`` is ``mu_i(x_0) * mu_j(x_1)`` (``tnorm="product"``) or
   ``min(mu_i, mu_j)``.

3. **Centre-average defuzzification** with separate centres for the gains:
   ``dKp = sum_r w_r kp_c[r] / sum_r w_r`` (1/s^2) and the same with
   ``kd_centres`` (1/s).

4. **Output mode**: ``"absolute"`` (the default, the paper's text):
   ``kp = dKp``, ``kd = dKd``. ``"increment"`` (the "ΔK_p & ΔK_d" reading of
   Table 1's title): ``kp = kp0 + dKp``, ``kd = kd0 + dKd`` on the nominal
   gains ``k0 = (kp0, kd0)``, by default the CIK gains (450, 450).

5. **kd_mode**: ``"paper"`` (kd from the rules, as above) or ``"critical"``
   (an extension: ``kd = 2 sqrt(kp)``, ``kd_centres`` unused).

6. **Filters** (an extension, off by default: the paper's supervisor is
   unfiltered). ``tau_in`` (s) low-passes both supervisor inputs, ``e`` and
   ``e_dot``, before the fuzzy inputs are formed; ``tau_gain`` (s) low-passes
   the output gains ``kp``, ``kd``. Both are first-order, discretised exactly
   for a zero-order-held input, ``y_k = y_{k-1} + alpha (u_k - y_{k-1})`` with
   ``alpha = 1 - exp(-dt / tau)`` ([`smoothing_factor`][afstik.fuzzy.spec.smoothing_factor]);
   ``tau = 0`` is no filter at all. The feedback law itself keeps the raw
   ``e`` and ``e_dot``: only the gain schedule is smoothed. The filter state
   belongs to the controller
   ([`FuzzySelfTuningCIK`][afstik.controllers.fuzzy.FuzzySelfTuningCIK]), which
   initialises it with its first sample.

[`paper_spec`][afstik.fuzzy.spec.paper_spec] builds the paper's three rule bases (Tables 1-3) as
specs, with the parameters a tuner varies (input half-widths, gain ranges, monotone
consequent levels, t-norm, kd mode, output mode).

Example
-------
>>> spec = paper_spec("rrbsi-afstik")
>>> spec.inputs[0].kind, spec.n_rules, spec.kp_centres[3]
('d', 7, 500.5)
>>> SupervisorSpec.from_dict(spec.to_dict()) == spec
True
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from afstik.errors import InputError, check_choice
from afstik.fuzzy.membership import GAIN_LABELS, INPUT_LABELS, MAGNITUDE_LABELS
from afstik.fuzzy.rulebases import RULE_TABLES
from afstik.spec.defaults import (
    DEFAULTS,
    FUZZY_DEFAULTS,
    KD_MODES,
    MAX_SETS,
    OUTPUT_MODES,
    TNORMS,
)

__all__ = [
    "INPUT_KINDS",
    "OUTPUT_MODES",
    "SPEC_TNORMS",
    "SPEC_KD_MODES",
    "MAX_INPUTS",
    "MAX_SETS",
    "FuzzyInput",
    "SupervisorSpec",
    "paper_spec",
    "PAPER_SPECS",
    "example_spec",
    "smoothing_factor",
]

#: Names of the fuzzy inputs a spec may use (also their names in FLL/FIS files).
INPUT_KINDS = ("e", "e_dot", "abs_e", "abs_e_dot", "d")
SPEC_TNORMS = TNORMS
SPEC_KD_MODES = KD_MODES
#: Limits of the compiled kernels (and of a spec).
MAX_INPUTS = 2


def _floats(field_: str, value, allowed: str) -> tuple[float, ...]:
    if isinstance(value, str | bytes) or not hasattr(value, "__len__"):
        raise InputError(field_, value, allowed)
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating):
            raise InputError(field_, value, allowed)
        f = float(v)
        if not math.isfinite(f):
            raise InputError(field_, value, allowed)
        out.append(f)
    return tuple(out)


def smoothing_factor(dt: float, tau: float) -> float:
    """``alpha = 1 - exp(-dt / tau)`` of a first-order low-pass of time constant ``tau`` (s).

    The exact discretisation, at period ``dt`` (s), of ``tau y' = u - y`` for an
    input held over the period: ``y_k = y_{k-1} + alpha (u_k - y_{k-1})``.
    ``tau = 0`` gives 1 (no filter); ``alpha`` is in ``(0, 1]``.

    >>> smoothing_factor(1e-3, 0.0)
    1.0
    >>> round(smoothing_factor(1e-3, 0.01), 6)
    0.095163
    """
    return 1.0 if tau <= 0.0 else -math.expm1(-dt / tau)


def _tau(field_: str, value) -> float:
    allowed = "a finite number >= 0 (s; 0: no filter)"
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise InputError(field_, value, allowed)
    v = float(value)
    if not (math.isfinite(v) and v >= 0.0):
        raise InputError(field_, value, allowed)
    return v


_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]{0,31}")
_SPEC_NAME = re.compile(r"[A-Za-z0-9_.+-]{1,64}")


def _labels(field_: str, value, n: int) -> tuple[str, ...]:
    # identifiers, so that FLL and FIS files can carry them as they are
    allowed = f"{n} distinct names (letters, digits, _; not starting with a digit)"
    if isinstance(value, str) or not hasattr(value, "__len__") or len(value) != n:
        raise InputError(field_, value, allowed)
    labels = tuple(value)
    ok = all(isinstance(s, str) and _NAME.fullmatch(s) for s in labels)
    if not ok or len(set(labels)) != n:
        raise InputError(field_, value, allowed)
    return labels


@dataclass(frozen=True)
class FuzzyInput:
    """One fuzzy input: its kind (`INPUT_KINDS`), triangle peaks and labels.

    ``peaks`` are strictly increasing (task units: m or rad, per s for
    ``e_dot``); triangle k rises from ``peaks[k-1]`` to 1 at ``peaks[k]`` and
    falls to 0 at ``peaks[k+1]``; the input is clipped to ``[peaks[0],
    peaks[-1]]``. ``labels`` default to ``S0, S1, ...``.
    """

    kind: str
    peaks: tuple[float, ...]
    labels: tuple[str, ...] = ()

    def __post_init__(self):
        check_choice("inputs.kind", self.kind, INPUT_KINDS)
        allowed = f"2 to {MAX_SETS} strictly increasing finite numbers"
        p = _floats(f"inputs.{self.kind}.peaks", self.peaks, allowed)
        if not 2 <= len(p) <= MAX_SETS or any(b <= a for a, b in zip(p, p[1:], strict=False)):
            raise InputError(f"inputs.{self.kind}.peaks", self.peaks, allowed)
        if self.kind in ("abs_e", "abs_e_dot") and p[0] < 0:
            raise InputError(f"inputs.{self.kind}.peaks", self.peaks, "peaks >= 0 (a magnitude)")
        if self.kind == "d" and not p[0] < 0 < p[-1]:
            raise InputError("inputs.d.peaks", self.peaks, "first peak < 0 < last peak")
        object.__setattr__(self, "peaks", p)
        labels = self.labels or tuple(f"S{k}" for k in range(len(p)))
        object.__setattr__(self, "labels", _labels(f"inputs.{self.kind}.labels", labels, len(p)))

    @property
    def size(self) -> int:
        return len(self.peaks)

    def value(self, e, e_dot) -> np.ndarray:
        """This input's clipped value for errors ``e`` and rates ``e_dot`` (any shape)."""
        e = np.asarray(e, dtype=float)
        e_dot = np.asarray(e_dot, dtype=float)
        lo, hi = self.peaks[0], self.peaks[-1]
        if self.kind == "d":
            x = np.minimum(np.abs(e), hi) - np.minimum(np.abs(e_dot), -lo)
        else:
            x = {"e": e, "e_dot": e_dot, "abs_e": np.abs(e), "abs_e_dot": np.abs(e_dot)}[self.kind]
        return np.minimum(np.maximum(x, lo), hi)


@dataclass(frozen=True)
class SupervisorSpec:
    """A fuzzy gain supervisor as data (see the module docstring for the maths).

    Parameters
    ----------
    name : str
        A name for tables and files.
    inputs : tuple of FuzzyInput
        One or two inputs (distinct kinds).
    rules : tuple
        Output-label index per rule: ``(c_0, ..., c_{n0-1})`` for one input,
        ``((c_00, ...), ...)`` (rows: first input) for two.
    output_labels : tuple of str
        Names of the output labels.
    kp_centres : tuple of float
        Centre of each output label for Kp (1/s^2; an increment in ``increment`` mode).
    kd_centres : tuple of float
        Same for Kd (1/s); may be empty with ``kd_mode="critical"``.
    tnorm : {"product", "min"}
    kd_mode : {"paper", "critical"}
    output : {"absolute", "increment"}
    k0 : (float, float)
        Nominal ``(kp0, kd0)`` (1/s^2, 1/s) of ``increment`` mode.
    tau_in : float
        Time constant (s) of the low-pass on the supervisor's inputs ``e`` and
        ``e_dot``; 0 (the default, the paper's): none.
    tau_gain : float
        Time constant (s) of the low-pass on the output gains; 0: none.
    """

    name: str
    inputs: tuple[FuzzyInput, ...]
    rules: tuple
    output_labels: tuple[str, ...]
    kp_centres: tuple[float, ...]
    kd_centres: tuple[float, ...] = ()
    tnorm: str = FUZZY_DEFAULTS["tnorm"]
    kd_mode: str = FUZZY_DEFAULTS["kd_mode"]
    output: str = FUZZY_DEFAULTS["output"]
    k0: tuple[float, float] = (DEFAULTS["cik.kp"], DEFAULTS["cik.kd"])
    description: str = field(default="", compare=False)
    tau_in: float = FUZZY_DEFAULTS["tau_in"]
    tau_gain: float = FUZZY_DEFAULTS["tau_gain"]

    def __post_init__(self):
        if not isinstance(self.name, str) or not _SPEC_NAME.fullmatch(self.name):
            raise InputError("name", self.name, "1 to 64 of A-Z a-z 0-9 _ . + -")
        check_choice("tnorm", self.tnorm, SPEC_TNORMS)
        check_choice("kd_mode", self.kd_mode, SPEC_KD_MODES)
        check_choice("output", self.output, OUTPUT_MODES)
        inputs = tuple(self.inputs)
        if not 1 <= len(inputs) <= MAX_INPUTS or not all(isinstance(i, FuzzyInput) for i in inputs):
            raise InputError("inputs", self.inputs, f"1 to {MAX_INPUTS} fuzzy inputs")
        if len({i.kind for i in inputs}) != len(inputs):
            raise InputError("inputs", [i.kind for i in inputs], "distinct input kinds")
        object.__setattr__(self, "inputs", inputs)
        n_out = len(self.output_labels) if hasattr(self.output_labels, "__len__") else 0
        if n_out < 1:
            raise InputError("output_labels", self.output_labels, "one or more names")
        object.__setattr__(
            self, "output_labels", _labels("output_labels", self.output_labels, n_out)
        )
        allowed = f"{n_out} finite numbers, one per output label"
        kp = _floats("kp", self.kp_centres, allowed)
        if len(kp) != n_out:
            raise InputError("kp", self.kp_centres, allowed)
        object.__setattr__(self, "kp_centres", kp)
        kd = _floats("kd", self.kd_centres, allowed)
        if self.kd_mode == "paper" and len(kd) != n_out or kd and len(kd) != n_out:
            raise InputError("kd", self.kd_centres, allowed)
        object.__setattr__(self, "kd_centres", kd)
        k0 = _floats("k0", self.k0, "two finite numbers (kp0, kd0)")
        if len(k0) != 2:
            raise InputError("k0", self.k0, "two finite numbers (kp0, kd0)")
        object.__setattr__(self, "k0", k0)
        object.__setattr__(self, "tau_in", _tau("tau_in", self.tau_in))
        object.__setattr__(self, "tau_gain", _tau("tau_gain", self.tau_gain))
        self._check_gains()
        object.__setattr__(self, "rules", self._check_rules(self.rules, n_out))

    def _check_gains(self) -> None:
        inc = self.output == "increment"
        for key, cs, k0 in (
            ("kp", self.kp_centres, self.k0[0]),
            ("kd", self.kd_centres, self.k0[1]),
        ):
            low = min(cs, default=1.0) + (k0 if inc else 0.0)
            if not low > 0:
                what = f"{key}0 + every {key} centre > 0" if inc else f"every {key} centre > 0"
                raise InputError(key, cs, what + " (a gain)")

    def _check_rules(self, rules, n_out: int) -> tuple:
        shape = tuple(i.size for i in self.inputs)
        allowed = (
            f"a table of shape {shape} (rows: {self.inputs[0].kind}"
            + (f", columns: {self.inputs[1].kind}" if len(shape) == 2 else "")
            + f") of output-label indices 0..{n_out - 1}"
        )
        try:
            arr = np.asarray(rules)
        except ValueError:
            raise InputError("rules", rules, allowed) from None
        if arr.shape != shape or arr.dtype.kind not in "iu":
            raise InputError("rules", rules, allowed)
        if arr.min() < 0 or arr.max() >= n_out:
            raise InputError("rules", rules, allowed)
        return (
            tuple(int(v) for v in arr)
            if arr.ndim == 1
            else tuple(tuple(int(v) for v in r) for r in arr)
        )

    # -- views ----------------------------------------------------------------------
    @property
    def filtered(self) -> bool:
        """True when an input or gain low-pass is on (``tau_in`` or ``tau_gain`` > 0)."""
        return self.tau_in > 0.0 or self.tau_gain > 0.0

    @property
    def n_rules(self) -> int:
        return int(np.prod([i.size for i in self.inputs]))

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(i.size for i in self.inputs)

    def rule_array(self) -> np.ndarray:
        """Output-label index per rule, shape `shape`."""
        return np.asarray(self.rules, dtype=np.int64)

    def rule_centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-rule Kp and Kd centres (after ``k0`` in increment mode), shape `shape`.

        With ``kd_mode="critical"`` the Kd array holds the Kp centres (unused).
        """
        idx = self.rule_array()
        off = self.k0 if self.output == "increment" else (0.0, 0.0)
        kp = np.asarray(self.kp_centres, dtype=float)[idx] + off[0]
        kd_c = self.kd_centres or self.kp_centres
        kd = np.asarray(kd_c, dtype=float)[idx] + (off[1] if self.kd_centres else off[0])
        return kp, kd

    def gain_centres(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Kp and Kd of each output label in gain units (``k0`` added in increment mode)."""
        off = self.k0 if self.output == "increment" else (0.0, 0.0)
        return (
            tuple(c + off[0] for c in self.kp_centres),
            tuple(c + off[1] for c in self.kd_centres),
        )

    def replace(self, **changes) -> SupervisorSpec:
        """A copy with some fields changed (validated again)."""
        from dataclasses import replace

        return replace(self, **changes)

    # -- plain data ---------------------------------------------------------------
    def to_dict(self) -> dict:
        """The spec as plain data: the TOML schema of ``docs/supervisors.md``."""
        rule_rows = [self.rules] if len(self.inputs) == 1 else self.rules
        doc: dict[str, Any] = {"name": self.name}
        if self.description:
            doc["description"] = self.description
        doc |= {
            "tnorm": self.tnorm,
            "kd_mode": self.kd_mode,
            "output": self.output,
            "k0": list(self.k0),
            "output_labels": list(self.output_labels),
            "kp": list(self.kp_centres),
        }
        if self.kd_centres:
            doc["kd"] = list(self.kd_centres)
        # written only when on, so that every unfiltered spec's file stays as it was
        if self.tau_in:
            doc["tau_in"] = self.tau_in
        if self.tau_gain:
            doc["tau_gain"] = self.tau_gain
        doc["inputs"] = [
            {"kind": i.kind, "peaks": list(i.peaks), "labels": list(i.labels)} for i in self.inputs
        ]
        doc["rules"] = [[self.output_labels[c] for c in row] for row in rule_rows]
        return doc

    @classmethod
    def from_dict(cls, doc: dict, where: str = "") -> SupervisorSpec:
        """Build and validate a spec from [`to_dict`][afstik.fuzzy.spec.SupervisorSpec.to_dict]'s
        plain data.

        ``where`` (a file name) prefixes every error's field, e.g.
        ``sup.toml: inputs[0].peaks: got [...]; allowed: ...``.
        """
        pre = f"{where}: " if where else ""
        if not isinstance(doc, dict):
            raise InputError(f"{pre}supervisor", doc, "a table of keys")
        known = ("name", "description", "tnorm", "kd_mode", "output", "k0", "output_labels",
                 "kp", "kd", "inputs", "rules", "tau_in", "tau_gain")  # fmt: skip
        doc = {str(k).replace("-", "_"): v for k, v in doc.items()}
        for k, v in doc.items():
            if k not in known:
                raise InputError(f"{pre}key {k!r}", v, "keys " + ", ".join(known))
        for k in ("inputs", "output_labels", "kp", "rules"):
            if k not in doc:
                raise InputError(f"{pre}{k}", None, f"the key {k!r} (required)")
        try:
            raw_inputs = doc["inputs"]
            if not isinstance(raw_inputs, list) or not 1 <= len(raw_inputs) <= MAX_INPUTS:
                raise InputError("inputs", raw_inputs, f"a list of 1 to {MAX_INPUTS} input tables")
            inputs = []
            for n, d in enumerate(raw_inputs):
                if (
                    not isinstance(d, dict)
                    or set(d) - {"kind", "peaks", "labels"}
                    or "kind" not in d
                ):
                    raise InputError(f"inputs[{n}]", d, "a table with kind, peaks[, labels]")
                try:
                    inputs.append(FuzzyInput(d["kind"], d.get("peaks"), d.get("labels", ())))  # type: ignore[arg-type]
                except InputError as exc:
                    field_ = exc.field.replace(f"inputs.{d['kind']}.", f"inputs[{n}].")
                    field_ = field_.replace("inputs.kind", f"inputs[{n}].kind")
                    raise InputError(field_, exc.value, exc.allowed) from None
            labels = doc["output_labels"]
            rules = _rule_indices(doc["rules"], labels, inputs)
            return cls(
                name=doc.get("name", "custom"),
                inputs=tuple(inputs),
                rules=rules,
                output_labels=labels,
                kp_centres=doc["kp"],
                kd_centres=doc.get("kd", ()),
                tnorm=doc.get("tnorm", "product"),
                kd_mode=doc.get("kd_mode", "paper"),
                output=doc.get("output", "absolute"),
                k0=doc.get("k0", (450.0, 450.0)),
                description=str(doc.get("description", "")),
                tau_in=doc.get("tau_in", 0.0),
                tau_gain=doc.get("tau_gain", 0.0),
            )
        except InputError as exc:
            if not pre:
                raise
            raise InputError(pre + exc.field, exc.value, exc.allowed) from None


def _rule_indices(rows, labels, inputs) -> tuple:
    """Rule rows of label names (or indices) to a nested tuple of indices."""
    shape = tuple(i.size for i in inputs)
    allowed = (
        f"{shape[0] if len(shape) == 2 else 1} rows of {shape[-1]} output labels "
        f"(rows: {inputs[0].kind} ascending"
        + (f", columns: {inputs[1].kind}" if len(shape) == 2 else "")
        + ")"
    )  # fmt: skip
    if not isinstance(rows, list) or not all(isinstance(r, list) for r in rows):
        raise InputError("rules", rows, allowed)
    if not isinstance(labels, list | tuple):
        raise InputError("output_labels", labels, "a list of names")
    labels = list(labels)
    out = []
    for r in rows:
        row = []
        for c in r:
            if isinstance(c, str) and c in labels:
                row.append(labels.index(c))
            else:
                raise InputError(
                    "rules", c, "one of the output labels " + ", ".join(map(str, labels))
                )
        out.append(tuple(row))
    if len(shape) == 1:
        if len(out) != 1 or len(out[0]) != shape[0]:
            raise InputError("rules", rows, allowed)
        return out[0]
    if len(out) != shape[0] or any(len(r) != shape[1] for r in out):
        raise InputError("rules", rows, allowed)
    return tuple(out)


# -- the paper's rule bases as specs ---------------------------------------------------
def _half_uniform(lo: float, hi: float, n: int) -> tuple[float, ...]:
    """``n`` (odd) peaks: uniform on ``[lo, 0]`` and on ``[0, hi]`` (uniform if -lo == hi)."""
    h = n // 2
    neg = [lo * ((h - k) / h) for k in range(h)]
    pos = [hi * (k / h) for k in range(1, h + 1)]
    if -lo == hi:
        return tuple(np.linspace(lo, hi, n).tolist())
    return tuple(neg + [0.0] + pos)


def paper_spec(
    rule_base: str = "rrbsi-afstik",
    *,
    input_range: float = FUZZY_DEFAULTS["input_range"],
    e_range: float | None = None,
    e_dot_range: float | None = None,
    kp_range=FUZZY_DEFAULTS["kp_range"],
    kd_range=FUZZY_DEFAULTS["kd_range"],
    levels=None,
    tnorm: str = FUZZY_DEFAULTS["tnorm"],
    kd_mode: str = FUZZY_DEFAULTS["kd_mode"],
    output: str = FUZZY_DEFAULTS["output"],
    k0=(DEFAULTS["cik.kp"], DEFAULTS["cik.kd"]),
    tau_in: float = FUZZY_DEFAULTS["tau_in"],
    tau_gain: float = FUZZY_DEFAULTS["tau_gain"],
) -> SupervisorSpec:
    """One of the paper's rule bases (Tables 1-3) as a
    [`SupervisorSpec`][afstik.fuzzy.spec.SupervisorSpec].

    Parameters
    ----------
    rule_base : {"afstik", "rrb-afstik", "rrbsi-afstik"}
        Table 1 (49 rules on ``e_dot, e``), Table 2 (16 rules on ``abs_e_dot,
        abs_e``) or Table 3 (7 rules on ``d``).
    input_range : float
        Half-width ``r`` of the input universes (m or rad; 0.1 in the paper).
    e_range, e_dot_range : float, optional
        Separate half-widths for ``e`` and ``e_dot`` (default ``input_range``);
        for ``d`` the universe is ``[-e_dot_range, e_range]``, uniform on each side.
    kp_range, kd_range : (float, float)
        ``(min, max)`` of the Kp (1/s^2) and Kd (1/s) centres.
    levels : sequence of 7 floats, optional
        The output labels' positions in ``[0, 1]``, non-decreasing (default
        evenly spaced: the paper's 1, 167.5, ..., 1000 for ``[1, 1000]``);
        centre k is ``min + (max - min) * levels[k]``.
    tnorm, kd_mode, output, k0, tau_in, tau_gain
        As in [`SupervisorSpec`][afstik.fuzzy.spec.SupervisorSpec] (the filters'
        time constants in s; 0, the paper's: off).
    """
    check_choice("rule_base", rule_base, tuple(RULE_TABLES))
    re_ = input_range if e_range is None else e_range
    rd = input_range if e_dot_range is None else e_dot_range
    for f, v in (("input_range", input_range), ("e_range", re_), ("e_dot_range", rd)):
        if (
            isinstance(v, bool)
            or not isinstance(v, int | float)
            or not (math.isfinite(v) and v > 0)
        ):
            raise InputError(f, v, "a finite number > 0 (m or rad)")
    lv = np.linspace(0.0, 1.0, len(GAIN_LABELS)) if levels is None else np.asarray(levels, float)
    if lv.shape != (len(GAIN_LABELS),) or not np.all(np.isfinite(lv)) or np.any(np.diff(lv) < 0):
        raise InputError("levels", levels, "7 non-decreasing finite numbers in [0, 1]")
    if lv[0] < 0 or lv[-1] > 1:
        raise InputError("levels", levels, "7 non-decreasing finite numbers in [0, 1]")

    def centres(field_, rng):
        try:
            lo, hi = (float(v) for v in rng)
        except (TypeError, ValueError):
            raise InputError(field_, rng, "two numbers (min, max)") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
            raise InputError(field_, rng, "finite (min, max) with 0 < min < max")
        if levels is None:
            return tuple(np.linspace(lo, hi, len(GAIN_LABELS)).tolist())
        return tuple((lo + (hi - lo) * lv).tolist())

    kp_c, kd_c = centres("kp_range", kp_range), centres("kd_range", kd_range)
    table = RULE_TABLES[rule_base]
    if rule_base == "afstik":
        inputs = (
            FuzzyInput("e_dot", tuple(np.linspace(-rd, rd, 7).tolist()), INPUT_LABELS),
            FuzzyInput("e", tuple(np.linspace(-re_, re_, 7).tolist()), INPUT_LABELS),
        )
    elif rule_base == "rrb-afstik":
        inputs = (
            FuzzyInput("abs_e_dot", tuple(np.linspace(0.0, rd, 4).tolist()), MAGNITUDE_LABELS),
            FuzzyInput("abs_e", tuple(np.linspace(0.0, re_, 4).tolist()), MAGNITUDE_LABELS),
        )
    else:
        inputs = (FuzzyInput("d", _half_uniform(-rd, re_, 7), INPUT_LABELS),)  # type: ignore[assignment]
    cons = np.asarray(table.consequents)
    rules = tuple(cons.tolist()) if cons.ndim == 1 else tuple(tuple(r) for r in cons.tolist())
    return SupervisorSpec(
        name=rule_base,
        inputs=inputs,
        rules=rules,
        output_labels=GAIN_LABELS,
        kp_centres=kp_c,
        kd_centres=kd_c,
        tnorm=tnorm,
        kd_mode=kd_mode,
        output=output,
        k0=tuple(k0),
        description=table.title,
        tau_in=tau_in,
        tau_gain=tau_gain,
    )


#: The paper's three rule bases with the paper's settings.
PAPER_SPECS = {name: paper_spec(name) for name in RULE_TABLES}


def example_spec() -> SupervisorSpec:
    """A custom, non-uniform two-input supervisor (docs, example and tests use it).

    Inputs ``abs_e`` on five peaks bunched near 0 (0, 0.5, 2, 5, 20 mm) and
    ``e_dot`` on three (-50, 0, 50 mm/s); min t-norm; Kd with its own centres,
    so Kd does not follow Kp's label.
    """
    return SupervisorSpec(
        name="custom-nonuniform",
        inputs=(
            FuzzyInput("abs_e", (0.0, 0.0005, 0.002, 0.005, 0.02), ("Z", "T", "S", "M", "L")),
            FuzzyInput("e_dot", (-0.05, 0.0, 0.05), ("N", "Z", "P")),
        ),
        rules=((1, 0, 1), (2, 1, 2), (3, 2, 3), (4, 3, 4), (4, 4, 4)),
        output_labels=("VL", "L", "M", "H", "VH"),
        kp_centres=(50.0, 150.0, 400.0, 900.0, 2500.0),
        kd_centres=(15.0, 25.0, 40.0, 60.0, 100.0),
        tnorm="min",
        description="abs_e and e_dot on non-uniform peaks, min t-norm, own Kd centres",
    )
