"""Parameter spaces of ``afstik tune``: what each method may change, on the unit box.

The optimizer works on ``u`` in the unit box ``[0, 1]^d``;
[`Space.decode`][afstik.tuning.spaces.Space.decode] maps ``u`` to the fields of
[`afstik.studies.batch.Scenario`][afstik.spec.run.RunSpec] that the method reads. Three kinds of
parameter:

* ``log``: ``value = 10 ** (lo + u (hi - lo))`` (gains, half-widths);
* ``ratio``: the upper end of a range, ``value = low_end * 10 ** (lo + u (hi - lo))``,
  so ``max > min`` by construction;
* ``choice``: a categorical parameter encoded as a continuous ``u``, thresholded:
  ``index = min(floor(u k), k - 1)`` for ``k`` choices. One CMA-ES run then
  searches continuous and categorical parameters together with the same
  budget for every method (the alternative, one CMA-ES per combination of
  choices, would split the budget unevenly between methods).

* ``log_or_off``: a filter time constant that may be off, ``value = 0`` at
  ``u = 0`` (and below: ``u`` is clipped), else ``10 ** (lo + u (hi - lo))``;
  the paper's "no filter" is ``u = 0`` exactly, the optimizer's start.
* ``upper``: the upper end of a range above the parameter ``of``,
  ``value = 10 ** (a + u (hi - a))`` with ``a = log10(values[of]) + lo``, so
  ``max >= min * 10**lo`` and ``max <= 10**hi``: both ends stay in the box.
* ``around``: log scale about the default ``d``,
  ``value = d * 10 ** ((u - u_d) (hi - lo))`` with ``u_d`` the coordinate of ``d``,
  clipped to ``[10**lo, 10**hi]`` (widened to ``d`` if ``d`` is outside by a
  rounding error): the same box as ``log``, and ``u = u_d`` gives ``d`` exactly
  (no rounding), so a user's own numbers are evaluated as given
  ([`afstik.tuning.supervisor_space`][afstik.tuning.supervisor_space]).

Parameters with the same meaning have the same box in every method
(`KP_BOX`, `KD_BOX`, decimal exponents; gains in 1/s^2 and 1/s,
half-widths in m or rad):

* ``cik`` (2): ``kp`` in [0.1, 1e5], ``kd`` in [0.1, 1e4];
* ``csosm-aik`` (4): ``kp``, ``kd`` as CIK; ``ki``, ``k1`` in [1, 10**4.5];
* fuzzy methods (``afstik``, ``rrb-afstik``, ``rrbsi-afstik``), ``full`` (15):
  the half-widths ``e_range`` and ``e_dot_range`` of the e and e_dot universes,
  each in [1e-6, 1] (log scale); the Kp range ``kp_range = (min, max)`` with
  both ends in the Kp box and ``max >= min * 10**0.05``, the Kd range likewise
  in the Kd box; the consequent centres as monotone ``levels`` in [0, 1] (six
  gaps ``gap1..gap6`` in [0.02, 1], ``levels = cumsum(gaps) / sum(gaps)``, so
  level 0 is the range's min and level 6 its max); the kd mode, the t-norm
  and the output mode (absolute or increment).
  [`scenario_fields`][afstik.tuning.spaces.scenario_fields] turns them into a ``supervisor`` spec
  via [`afstik.fuzzy.spec.paper_spec`][afstik.fuzzy.spec.paper_spec].
* fuzzy methods, ``reduced`` (4, as many as CSOSM-AIK): ``e_range``,
  ``e_dot_range``, the top of the Kp range and the top of the Kd range (boxes
  as above); the rest is fixed at the paper's values (ranges from 1, evenly
  spaced levels, paper kd mode, product t-norm, absolute output). Its arm is
  labelled ``<method>-reduced``.
* fuzzy methods, ``full-filtered`` (17) and ``reduced-filtered`` (6): the
  ``full`` and ``reduced`` spaces plus the supervisor's filter time constants
  ``tau_in`` and ``tau_gain`` (s, `TAU_BOX`: 0, off, or ``[1e-4, 0.05]`` on a log
  scale; [`afstik.controllers.fuzzy`][afstik.controllers.fuzzy]). Their start is
  the paper's unfiltered supervisor. ``full`` and ``reduced`` stay as they were,
  so that the committed tuning study (made with them) is repeated by its own
  command. Arms ``<method>-full-filtered``, ``<method>-reduced-filtered``.
* peers (``pink``, ``mink``; `PEER_METHODS`, [`afstik.peers`][afstik.peers]) (3): the
  FrameTask gain ``task_gain`` in [1e-3, 1] (`TASK_GAIN_BOX`; the libraries take
  ``alpha`` in [0, 1]) and the joint-space computed-torque layer's ``kp``, ``kd`` in
  the Kp and Kd boxes (the same meaning: the gains of ``e'' + Kd e' + Kp e = 0``, in
  joint space); defaults 1, 1e4 and 200 (`afstik.peers.DEFAULT_GAINS`). Their
  untuned arm is those defaults exactly.

Example
-------
>>> s = space_for("cik")
>>> s.names
('kp', 'kd')
>>> {k: round(v, 6) for k, v in s.decode(s.default_u()).items()}
{'kp': 450.0, 'kd': 450.0}
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from afstik.errors import InputError, check_choice
from afstik.peers.base import DEFAULT_GAINS, PEERS

__all__ = [
    "Param",
    "Space",
    "space_for",
    "scenario_fields",
    "TUNABLE_METHODS",
    "FUZZY_METHODS",
    "SPACES",
    "KP_BOX",
    "KD_BOX",
    "WIDTH_BOX",
    "has_supervisor",
    "PEER_METHODS",
    "TASK_GAIN_BOX",
    "TAU_BOX",
    "FILTERED_SPACES",
]

#: The methods ``afstik tune`` can tune, in the order ``--method all`` runs them.
TUNABLE_METHODS = ("cik", "csosm-aik", "afstik", "rrb-afstik", "rrbsi-afstik")
FUZZY_METHODS = ("afstik", "rrb-afstik", "rrbsi-afstik")
#: The peer libraries ``afstik tune`` also tunes (named in ``--method``; not in ``all``).
PEER_METHODS = PEERS
#: Fuzzy search spaces: ``full`` (15 parameters) and ``reduced`` (4), and both with the
#: supervisor's two filter time constants (17 and 6).
SPACES = ("full", "reduced", "full-filtered", "reduced-filtered")
#: The spaces that search the filters' time constants.
FILTERED_SPACES = ("full-filtered", "reduced-filtered")
#: The box of a filter time constant, decimal exponents: [1e-4, 0.05] s, and 0 (off) at
#: its lower end. 1e-4 s is a tenth of the 1 ms step (``alpha = 1 - exp(-10)``: no
#: filtering); 0.05 s keeps the filter's lag far below the paths' periods (seconds)
#: while it averages some 50 samples of white noise.
TAU_BOX = (-4.0, math.log10(0.05))
#: The Kp box of every method, decimal exponents: Kp in [0.1, 1e5] 1/s^2.
KP_BOX = (-1.0, 5.0)
#: The Kd box of every method, decimal exponents: Kd in [0.1, 1e4] 1/s.
KD_BOX = (-1.0, 4.0)
#: The box of every input half-width, decimal exponents: [1e-6, 1] m or rad (per s for rates).
WIDTH_BOX = (-6.0, 0.0)
#: Smallest max/min of a fuzzy gain range, decimal exponent (max >= 1.12 min).
MIN_SPREAD = 0.05
#: The box of a peer's FrameTask gain, decimal exponents: [1e-3, 1] (dimensionless).
TASK_GAIN_BOX = (-3.0, 0.0)


@dataclass(frozen=True)
class Param:
    """One tunable parameter: ``kind`` is ``log``, ``linear``, ``ratio``, ``upper``, ``around``,
    ``log_or_off`` or ``choice``.

    ``lo``/``hi`` are decimal exponents (``log``, ``ratio``); ``of`` names the
    parameter whose value a ``ratio`` multiplies; ``default`` is the paper's
    value (a number, or one of ``choices``).
    """

    name: str
    kind: str
    lo: float = 0.0
    hi: float = 1.0
    choices: tuple = ()
    of: str = ""
    default: object = None

    def decode(self, u: float, values: dict):
        """The value at unit coordinate ``u`` (clipped to [0, 1])."""
        u = min(max(float(u), 0.0), 1.0)
        if self.kind == "choice":
            return self.choices[min(int(u * len(self.choices)), len(self.choices) - 1)]
        if self.kind == "linear":
            return self.lo + u * (self.hi - self.lo)
        if self.kind == "log_or_off" and u == 0.0:
            return 0.0
        if self.kind == "upper":
            a = math.log10(values[self.of]) + self.lo
            return 10.0 ** (a + u * (self.hi - a))
        if self.kind == "around":
            d = self._number()
            v = d * 10.0 ** ((u - self._u_default()) * (self.hi - self.lo))
            return min(max(v, min(d, 10.0**self.lo)), max(d, 10.0**self.hi))
        v = 10.0 ** (self.lo + u * (self.hi - self.lo))
        return values[self.of] * v if self.kind == "ratio" else v

    def encode(self, value, values: dict) -> float:
        """The unit coordinate of ``value`` (the centre of its bin for a choice)."""
        if self.kind == "choice":
            return (self.choices.index(value) + 0.5) / len(self.choices)
        if self.kind == "linear":
            return min(max((float(value) - self.lo) / (self.hi - self.lo), 0.0), 1.0)
        if self.kind == "log_or_off" and float(value) <= 0.0:
            return 0.0
        if self.kind == "upper":
            a = math.log10(values[self.of]) + self.lo
            return min(max((math.log10(float(value)) - a) / (self.hi - a), 0.0), 1.0)
        if self.kind == "around":
            step = math.log10(float(value) / self._number()) / (self.hi - self.lo)
            return min(max(self._u_default() + step, 0.0), 1.0)
        v = float(value) / values[self.of] if self.kind == "ratio" else float(value)
        return min(max((math.log10(v) - self.lo) / (self.hi - self.lo), 0.0), 1.0)

    def _u_default(self) -> float:
        """The unit coordinate of the default (``around``: in the box, up to rounding)."""
        u = (math.log10(self._number()) - self.lo) / (self.hi - self.lo)
        return min(max(u, 0.0), 1.0)

    def _number(self) -> float:
        d = self.default
        if isinstance(d, bool) or not isinstance(d, int | float):
            raise InputError(self.name, d, "a number (the default of an around parameter)")
        return float(d)


@dataclass(frozen=True)
class Space:
    """The parameters of one method; ``fixed`` holds ``(name, value)`` pairs not searched.

    ``space`` is ``full`` or ``reduced`` (fuzzy methods); `label` names
    the arm in results and file names.
    """

    method: str
    params: tuple
    fixed: tuple = ()
    space: str = "full"

    @property
    def label(self) -> str:
        """The arm's name: the method, with ``-reduced`` for the reduced space."""
        return self.method if self.space == "full" else f"{self.method}-{self.space}"

    @property
    def names(self) -> tuple:
        return tuple(p.name for p in self.params)

    @property
    def dim(self) -> int:
        return len(self.params)

    def values(self, u) -> dict:
        """Parameter values (by name) at ``u`` (shape ``(dim,)``)."""
        u = np.asarray(u, dtype=float).reshape(-1)
        if u.shape != (self.dim,):
            raise InputError("u", u.tolist(), f"{self.dim} numbers in [0, 1]")
        out: dict = dict(self.fixed)
        for p, x in zip(self.params, u, strict=True):
            out[p.name] = p.decode(x, out)
        return out

    def decode(self, u) -> dict:
        """The tuned settings at ``u`` (plain data;
        [`scenario_fields`][afstik.tuning.spaces.scenario_fields] makes them runnable)."""
        v = self.values(u)
        out: dict[str, Any] = {}
        gaps = [v[n] for n in v if n.startswith("gap")]
        for name, x in v.items():
            if name.endswith("_min") or name.startswith("gap"):
                continue
            if name.endswith("_max"):
                base = name[: -len("_max")]
                out[base + "_range"] = (v[base + "_min"], x)
            else:
                out[name] = x
        if gaps:
            c = np.concatenate([[0.0], np.cumsum(gaps)])
            out["levels"] = tuple(float(x) for x in c / c[-1])
        return out

    def default_params(self) -> dict:
        """The settings of the untuned arm (``tuned = no``): the method's paper defaults
        (a peer's: `afstik.peers.DEFAULT_GAINS`, exactly)."""
        if self.method in PEER_METHODS:
            return {"method": self.method, **DEFAULT_GAINS}
        return {"method": self.method}

    def default_u(self) -> np.ndarray:
        """The unit coordinates of the paper's defaults (the optimizer's start)."""
        values: dict = dict(self.fixed)
        u = []
        for p in self.params:
            u.append(p.encode(p.default, values))
            values[p.name] = p.default
        return np.array(u)


def _gain(name, lo, hi, default) -> Param:
    return Param(name, "log", lo, hi, default=default)


def _range(name: str, box: tuple, default: tuple) -> tuple:
    """``name_min`` (log, in the box below its top by the least spread) and ``name_max``."""
    lo, hi = box
    return (
        Param(f"{name}_min", "log", lo, hi - MIN_SPREAD, default=default[0]),
        Param(f"{name}_max", "upper", MIN_SPREAD, hi, of=f"{name}_min", default=default[1]),
    )


#: The paper's fuzzy settings (ranges [1, 1000], half-widths 0.1, evenly spaced levels).
_PAPER_FUZZY: dict[str, Any] = {
    "kp": (1.0, 1000.0), "kd": (1.0, 1000.0), "half_width": 0.1, "gap": 0.51,
    "kd_mode": "paper", "tnorm": "product", "output": "absolute",
}  # fmt: skip


def _fuzzy_params(space: str) -> tuple:
    """``(params, fixed)`` of the fuzzy space ``space`` (`SPACES`)."""
    if space in FILTERED_SPACES:
        params, fixed = _fuzzy_params(space.removesuffix("-filtered"))
        taus = tuple(Param(n, "log_or_off", *TAU_BOX, default=0.0) for n in ("tau_in", "tau_gain"))
        return (*params, *taus), fixed
    from afstik.fuzzy.spec import OUTPUT_MODES, SPEC_KD_MODES, SPEC_TNORMS

    d = _PAPER_FUZZY
    widths = (Param("e_range", "log", *WIDTH_BOX, default=d["half_width"]),
              Param("e_dot_range", "log", *WIDTH_BOX, default=d["half_width"]))  # fmt: skip
    kp_min, kp_max = _range("kp", KP_BOX, d["kp"])
    kd_min, kd_max = _range("kd", KD_BOX, d["kd"])
    gap_names = [f"gap{k}" for k in range(1, 7)]
    choices = (("kd_mode", SPEC_KD_MODES), ("tnorm", SPEC_TNORMS), ("output", OUTPUT_MODES))
    if space == "reduced":
        fixed = (("kp_min", d["kp"][0]), ("kd_min", d["kd"][0]),
                 *((g, d["gap"]) for g in gap_names), *((n, d[n]) for n, _ in choices))  # fmt: skip
        return (*widths, kp_max, kd_max), fixed
    gaps = tuple(Param(g, "linear", 0.02, 1.0, default=d["gap"]) for g in gap_names)
    cats = tuple(Param(n, "choice", choices=tuple(c), default=d[n]) for n, c in choices)
    return (*widths, kp_min, kp_max, kd_min, kd_max, *gaps, *cats), ()


def scenario_fields(params: dict) -> dict:
    """The [`Scenario`][afstik.spec.run.RunSpec] fields of tuned settings.

    From [`Space.decode`][afstik.tuning.spaces.Space.decode].

    Settings with ``levels`` become a ``supervisor`` spec built by
    [`afstik.fuzzy.spec.paper_spec`][afstik.fuzzy.spec.paper_spec] for the method's rule base;
    settings with ``supervisor`` (a user's tuned spec as plain data,
    [`SupervisorSpace.decode`][afstik.tuning.supervisor_space.SupervisorSpace.decode]) carry it.
    """
    from afstik.fuzzy.spec import SupervisorSpec, paper_spec

    if "supervisor" in params:
        sup = params["supervisor"]
        spec = sup if isinstance(sup, SupervisorSpec) else SupervisorSpec.from_dict(sup)
        return {"method": params["method"], "supervisor": spec}
    if "levels" not in params:
        return dict(params)

    p: dict[str, Any] = dict(params)
    method = p.pop("method")
    options: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in p.items()}
    spec = paper_spec(method, **options)
    return {"method": method, "supervisor": spec}


def has_supervisor(params: dict) -> bool:
    """Whether tuned settings make a supervisor spec (``levels`` or ``supervisor`` in them)."""
    return "levels" in params or "supervisor" in params


def space_for(method: str, space: str = "full") -> Space:
    """The [`Space`][afstik.tuning.spaces.Space] of ``method`` (one of `TUNABLE_METHODS` or
    `PEER_METHODS`).

    ``space`` (`SPACES`) picks the fuzzy methods' full or reduced space;
    CIK, CSOSM-AIK and the peers have one space, which ``space`` does not change.
    """
    check_choice("method", method, (*TUNABLE_METHODS, *PEER_METHODS))
    check_choice("space", space, SPACES)
    if method in PEER_METHODS:
        d = DEFAULT_GAINS
        gain = _gain("task_gain", *TASK_GAIN_BOX, d["task_gain"])
        return Space(method, (gain, _gain("kp", *KP_BOX, d["kp"]), _gain("kd", *KD_BOX, d["kd"])))
    kp, kd = _gain("kp", *KP_BOX, 450.0), _gain("kd", *KD_BOX, 450.0)
    if method == "cik":
        return Space(method, (kp, kd))
    if method == "csosm-aik":
        extra = tuple(_gain(n, 0.0, 4.5, v) for n, v in (("ki", 400.0), ("k1", 150.0)))
        return Space(method, (kp, _gain("kd", *KD_BOX, 200.0), *extra))
    params, fixed = _fuzzy_params(space)
    return Space(method, params, fixed, space)
