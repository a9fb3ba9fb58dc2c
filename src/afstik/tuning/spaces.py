"""Parameter spaces of ``afstik tune``: what each method may change, on the unit box.

The optimizer works on ``u`` in the unit box ``[0, 1]^d``; :meth:`Space.decode`
maps ``u`` to the fields of :class:`afstik.studies.batch.Scenario` that the method
reads. Three kinds of parameter:

* ``log``: ``value = 10 ** (lo + u (hi - lo))`` (gains, half-widths);
* ``ratio``: the upper end of a range, ``value = low_end * 10 ** (lo + u (hi - lo))``,
  so ``max > min`` by construction;
* ``choice``: a categorical parameter encoded as a continuous ``u``, thresholded:
  ``index = min(floor(u k), k - 1)`` for ``k`` choices. One CMA-ES run then
  searches continuous and categorical parameters together with the same
  budget for every method (the alternative, one CMA-ES per combination of
  choices, would split the budget unevenly between methods).

The spaces (gains in 1/s^2 and 1/s, half-widths in m or rad):

* ``cik``: ``kp`` in [1, 1e5], ``kd`` in [1, 10**3.5];
* ``csosm-aik``: ``kp``, ``kd``, ``ki``, ``k1``, each in [1, 10**4.5];
* fuzzy methods (``afstik``, ``rrb-afstik``, ``rrbsi-afstik``): the
  half-widths ``e_range`` and ``e_dot_range`` of the e and e_dot universes,
  each in [1e-6, 1] (log scale); the Kp range ``kp_range = (min, max)`` with
  ``min`` in [0.1, 1e3] and ``max / min`` in [10**0.05, 1e4], the Kd range
  likewise; the consequent centres as monotone ``levels`` in [0, 1] (six gaps
  ``gap1..gap6`` in [0.02, 1], ``levels = cumsum(gaps) / sum(gaps)``, so
  level 0 is the range's min and level 6 its max); the kd mode, the t-norm
  and the output mode (absolute or increment). :func:`scenario_fields` turns
  them into a ``supervisor`` spec via :func:`afstik.fuzzy.spec.paper_spec`.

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

__all__ = [
    "Param",
    "Space",
    "space_for",
    "scenario_fields",
    "TUNABLE_METHODS",
    "FUZZY_METHODS",
]

#: The methods ``afstik tune`` can tune, in the order ``--method all`` runs them.
TUNABLE_METHODS = ("cik", "csosm-aik", "afstik", "rrb-afstik", "rrbsi-afstik")
FUZZY_METHODS = ("afstik", "rrb-afstik", "rrbsi-afstik")


@dataclass(frozen=True)
class Param:
    """One tunable parameter: ``kind`` is ``log``, ``ratio`` or ``choice``.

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
        v = 10.0 ** (self.lo + u * (self.hi - self.lo))
        return values[self.of] * v if self.kind == "ratio" else v

    def encode(self, value, values: dict) -> float:
        """The unit coordinate of ``value`` (the centre of its bin for a choice)."""
        if self.kind == "choice":
            return (self.choices.index(value) + 0.5) / len(self.choices)
        if self.kind == "linear":
            return min(max((float(value) - self.lo) / (self.hi - self.lo), 0.0), 1.0)
        v = float(value) / values[self.of] if self.kind == "ratio" else float(value)
        return min(max((math.log10(v) - self.lo) / (self.hi - self.lo), 0.0), 1.0)


@dataclass(frozen=True)
class Space:
    """The parameters of one method; ``fields`` maps them to Scenario fields."""

    method: str
    params: tuple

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
        out: dict = {}
        for p, x in zip(self.params, u, strict=True):
            out[p.name] = p.decode(x, out)
        return out

    def decode(self, u) -> dict:
        """The tuned settings at ``u`` (plain data; :func:`scenario_fields` makes them runnable)."""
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

    def default_u(self) -> np.ndarray:
        """The unit coordinates of the paper's defaults (the optimizer's start)."""
        values: dict = {}
        u = []
        for p in self.params:
            u.append(p.encode(p.default, values))
            values[p.name] = p.default
        return np.array(u)


def _gain(name, lo, hi, default) -> Param:
    return Param(name, "log", lo, hi, default=default)


def _fuzzy_params() -> tuple:
    from afstik.fuzzy.spec import OUTPUT_MODES, SPEC_KD_MODES, SPEC_TNORMS

    gaps = tuple(Param(f"gap{k}", "linear", 0.02, 1.0, default=0.51) for k in range(1, 7))
    return (
        Param("e_range", "log", -6.0, 0.0, default=0.1),
        Param("e_dot_range", "log", -6.0, 0.0, default=0.1),
        Param("kp_min", "log", -1.0, 3.0, default=1.0),
        Param("kp_max", "ratio", 0.05, 4.0, of="kp_min", default=1000.0),
        Param("kd_min", "log", -1.0, 3.0, default=1.0),
        Param("kd_max", "ratio", 0.05, 4.0, of="kd_min", default=1000.0),
        *gaps,
        Param("kd_mode", "choice", choices=tuple(SPEC_KD_MODES), default="paper"),
        Param("tnorm", "choice", choices=tuple(SPEC_TNORMS), default="product"),
        Param("output", "choice", choices=tuple(OUTPUT_MODES), default="absolute"),
    )


def scenario_fields(params: dict) -> dict:
    """The :class:`~afstik.studies.batch.Scenario` fields of tuned settings.

    From :meth:`Space.decode`.

    Settings with ``levels`` become a ``supervisor`` spec built by
    :func:`afstik.fuzzy.spec.paper_spec` for the method's rule base.
    """
    if "levels" not in params:
        return dict(params)
    from afstik.fuzzy.spec import paper_spec

    p: dict[str, Any] = dict(params)
    method = p.pop("method")
    options: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in p.items()}
    spec = paper_spec(method, **options)
    return {"method": method, "supervisor": spec}


def space_for(method: str) -> Space:
    """The :class:`Space` of ``method`` (one of :data:`TUNABLE_METHODS`)."""
    check_choice("method", method, TUNABLE_METHODS)
    if method == "cik":
        return Space(method, (_gain("kp", 0.0, 5.0, 450.0), _gain("kd", 0.0, 3.5, 450.0)))
    if method == "csosm-aik":
        defaults = (("kp", 450.0), ("kd", 200.0), ("ki", 400.0), ("k1", 150.0))
        params = tuple(_gain(n, 0.0, 4.5, d) for n, d in defaults)
        return Space(method, params)
    return Space(method, _fuzzy_params())
