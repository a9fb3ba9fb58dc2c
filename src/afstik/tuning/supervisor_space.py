"""The search space of a user's own supervisor spec: ``afstik tune --supervisor FILE``.

A [`SupervisorSpec`][afstik.fuzzy.spec.SupervisorSpec] keeps its structure
(its inputs and their kinds, the number of sets of every input, the labels,
the rule table, the kd mode, the output mode and ``k0``); the tuner changes its
numbers, each a ``around`` parameter of [`afstik.tuning.spaces`][afstik.tuning.spaces]
(log scale about the spec's own value, so the spec as given is the point
``u_0`` the search starts from and evaluates first, bit for bit):

* **input half-widths**: each input's peaks ``p_k`` are scaled together,
  ``p_k' = p_k w' / w``, with ``w = max |p_k|`` (m or rad, per s for rates) in
  `WIDTH_BOX` ``[1e-6, 1]``; a ``d`` input has two, its positive side
  (``d_e_range``, where ``|e|`` is clipped) and its negative side
  (``d_e_dot_range``, where ``|e_dot|`` is clipped), as the paper's fuzzy space;
* **the output levels and so the ranges**: every distinct Kp centre of the
  labels the rules use, in gain units (``k0 + centre`` in increment mode),
  in the Kp box ``[0.1, 1e5]`` 1/s^2 of every tuned method (`KP_BOX`),
  log scale, named ``kp.1`` (the lowest) to ``kp.m``; decoded values are
  sorted, so the labels keep their order and equal centres stay equal; the
  lowest and highest are the range. Kd likewise in ``[0.1, 1e4]`` 1/s
  (`KD_BOX`), unless ``kd_mode = "critical"`` (Kd = 2 sqrt(Kp), the Kd centres
  unused and kept). Centres of labels no rule uses have no effect and are kept;
* **the t-norm** (product, min), with two inputs only (with one they are the
  same), as a thresholded coordinate of the same CMA-ES run, as in the
  paper's fuzzy space.

The output mode is kept: with every centre tuned, ``increment`` (``K = k0 +
dK``) is ``absolute`` with every centre shifted by ``k0`` (the centre average
is affine), so both modes describe the same gain laws and a coordinate for
the choice would only cost budget. A spec whose numbers lie outside the
boxes cannot be searched fairly:
[`supervisor_space`][afstik.tuning.supervisor_space.supervisor_space] refuses it
with a one-line error naming the field.

Example
-------
>>> from afstik.fuzzy.spec import example_spec
>>> s = supervisor_space("rrbsi-afstik", example_spec())
>>> s.names[:3], s.dim
(('abs_e_range', 'e_dot_range', 'tnorm'), 13)
>>> s.spec_at(s.default_u()) == example_spec()
True
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from afstik.errors import InputError
from afstik.fuzzy.spec import SPEC_TNORMS, FuzzyInput, SupervisorSpec
from afstik.tuning.spaces import FUZZY_METHODS, KD_BOX, KP_BOX, WIDTH_BOX, Param, Space

__all__ = ["SupervisorSpace", "supervisor_space", "width_names", "GAIN_BOXES", "FUZZY_ONLY"]

#: The gain boxes (decimal exponents), by gain: the same as every other method's.
GAIN_BOXES = {"kp": KP_BOX, "kd": KD_BOX}
_UNITS = {"kp": "1/s^2", "kd": "1/s"}
#: What ``--method`` allows with a user's spec.
FUZZY_ONLY = "one fuzzy method, " + ", ".join(FUZZY_METHODS) + " (the spec drives the fuzzy law)"


def width_names(inp: FuzzyInput) -> tuple[str, ...]:
    """The half-width parameters of one input: ``<kind>_range``; a ``d`` input has two."""
    return ("d_e_range", "d_e_dot_range") if inp.kind == "d" else (f"{inp.kind}_range",)


def _widths(inp: FuzzyInput) -> tuple[float, ...]:
    p = inp.peaks
    if inp.kind == "d":
        return p[-1], -p[0]
    return (max(abs(p[0]), abs(p[-1])),)


def _scaled(inp: FuzzyInput, old: tuple, new: tuple) -> FuzzyInput:
    """``inp`` with its peaks scaled from half-widths ``old`` to ``new`` (same order)."""
    if inp.kind == "d":
        pos, neg = new[0] / old[0], new[1] / old[1]
        peaks = tuple(p * (pos if p > 0 else neg) for p in inp.peaks)
    else:
        peaks = tuple(p * (new[0] / old[0]) for p in inp.peaks)
    return FuzzyInput(inp.kind, peaks, inp.labels)


def _gain_groups(spec: SupervisorSpec, gain: str) -> tuple[tuple[float, tuple[int, ...]], ...]:
    """``((value, labels), ...)``: the distinct gains (gain units) of the used labels, ascending."""
    used = sorted({int(c) for c in spec.rule_array().ravel()})
    values = spec.gain_centres()[0 if gain == "kp" else 1]
    groups: dict[float, list[int]] = {}
    for c in used:
        groups.setdefault(values[c], []).append(c)
    return tuple((v, tuple(groups[v])) for v in sorted(groups))


def _tuned_gains(spec: SupervisorSpec) -> tuple[str, ...]:
    return ("kp", "kd") if spec.kd_mode == "paper" else ("kp",)


#: Relative rounding allowed at a box's ends (``k0 + centre`` of a written spec).
_ROUNDING = 1e-12


def _check_box(name: str, value, values, box: tuple, allowed: str) -> None:
    lo, hi = 10.0 ** box[0] * (1 - _ROUNDING), 10.0 ** box[1] * (1 + _ROUNDING)
    if not all(lo <= v <= hi for v in values):
        raise InputError(name, value, allowed)


def _check_tunable(spec: SupervisorSpec) -> None:
    """One-line InputError if a number of ``spec`` lies outside the boxes of the search."""
    for n, inp in enumerate(spec.inputs):
        _check_box(f"inputs[{n}].peaks", list(inp.peaks), _widths(inp), WIDTH_BOX,
                   "half-widths (max |peak|; for d each side) in [1e-6, 1] m or rad, the box "
                   "afstik tune searches")  # fmt: skip
    for g in _tuned_gains(spec):
        lo, hi = GAIN_BOXES[g]
        where = f" (k0[{0 if g == 'kp' else 1}] + centre, increment mode)"
        inc = where if spec.output == "increment" else ""
        values = [v for v, _ in _gain_groups(spec, g)]
        _check_box(g, list(spec.kp_centres if g == "kp" else spec.kd_centres), values,
                   GAIN_BOXES[g], f"gains{inc} of the labels the rules use in "
                   f"[{10**lo:g}, {10**hi:g}] {_UNITS[g]}, the {g.capitalize()} box of every "
                   "tuned method")  # fmt: skip


@dataclass(frozen=True)
class SupervisorSpace(Space):
    """The [`Space`][afstik.tuning.spaces.Space] of a user's spec ``base`` (module docstring).

    [`decode`][afstik.tuning.supervisor_space.SupervisorSpace.decode] gives
    ``{"supervisor": <spec as plain data>}``; its arm is labelled by the method
    alone, so its files are ``best_<method>.toml`` and
    ``best_<method>.supervisor.toml``.
    """

    base: SupervisorSpec = field(kw_only=True)

    @property
    def label(self) -> str:
        return self.method

    def spec_at(self, u) -> SupervisorSpec:
        """The tuned spec at ``u`` (shape ``(dim,)``); ``default_u()`` gives ``base`` exactly."""
        v = self.values(u)
        b = self.base
        inputs = []
        for inp in b.inputs:
            names = width_names(inp)
            new = tuple(v[n] for n in names)
            inputs.append(inp if new == _widths(inp) else _scaled(inp, _widths(inp), new))
        own = (b.kp_centres, b.kd_centres)
        centres = {"kp": list(own[0]), "kd": list(own[1])}
        off = b.k0 if b.output == "increment" else (0.0, 0.0)
        for g in _tuned_gains(b):
            k = 0 if g == "kp" else 1
            groups = _gain_groups(b, g)
            tuned = sorted(v[f"{g}.{j + 1}"] for j in range(len(groups)))
            for (default, labels), x in zip(groups, tuned, strict=True):
                for c in labels:
                    # the spec's own centre where its gain is unchanged (no rounding)
                    centres[g][c] = own[k][c] if x == default else x - off[k]
        return b.replace(inputs=tuple(inputs), kp_centres=tuple(centres["kp"]),
                         kd_centres=tuple(centres["kd"]),
                         tnorm=v.get("tnorm", b.tnorm))  # fmt: skip

    def decode(self, u) -> dict:
        """``{"supervisor": spec_at(u).to_dict()}``: plain data for ``tuning.json`` and Dask."""
        return {"supervisor": self.spec_at(u).to_dict()}

    def default_params(self) -> dict:
        """The untuned arm: the user's spec as given."""
        return {"method": self.method, "supervisor": self.base.to_dict()}

    def encode(self, spec: SupervisorSpec) -> np.ndarray:
        """The unit coordinates of ``spec``, a spec of this space's structure.

        ``encode(base)`` is `default_u`, and ``spec_at(encode(base)) == base``
        exactly. InputError if ``spec`` has another structure, or breaks the
        order or ties of ``base``'s gains.
        """
        b = self.base
        allowed = f"a spec of the structure of {b.name!r} (inputs, sets, rules, modes)"
        if [(i.kind, i.size, i.labels) for i in spec.inputs] != [
            (i.kind, i.size, i.labels) for i in b.inputs
        ]:
            raise InputError("supervisor", spec.name, allowed)
        same = b.replace(inputs=spec.inputs, kp_centres=spec.kp_centres,
                         kd_centres=spec.kd_centres, tnorm=spec.tnorm)  # fmt: skip
        if same != spec:
            raise InputError("supervisor", spec.name, allowed)
        values: dict = {}
        for inp in spec.inputs:
            values.update(zip(width_names(inp), _widths(inp), strict=True))
        if "tnorm" in self.names:
            values["tnorm"] = spec.tnorm
        for g in _tuned_gains(b):
            k = 0 if g == "kp" else 1
            mine = spec.gain_centres()[k]
            got = [[mine[c] for c in labels] for _, labels in _gain_groups(b, g)]
            if any(len(set(x)) != 1 for x in got) or any(
                x[0] > y[0] for x, y in zip(got, got[1:], strict=False)
            ):
                raise InputError(g, [x[0] for x in got], f"{g} gains in the order and ties of "
                                 f"{b.name!r}")  # fmt: skip
            values.update({f"{g}.{j + 1}": x[0] for j, x in enumerate(got)})
        return np.array([p.encode(values[p.name], values) for p in self.params])


def supervisor_space(method: str, spec: SupervisorSpec) -> SupervisorSpace:
    """The [`SupervisorSpace`][afstik.tuning.supervisor_space.SupervisorSpace] of ``spec``,
    tuned for the fuzzy method ``method``.

    The spec drives the fuzzy law, so ``method`` is one of
    `afstik.tuning.spaces.FUZZY_METHODS` (with a spec they run the same law;
    the method names the arm and the run file). InputError (one line, naming
    the field) for another method or a spec whose numbers lie outside the boxes.
    """
    if method not in FUZZY_METHODS:
        raise InputError("--method", method, FUZZY_ONLY)
    if not isinstance(spec, SupervisorSpec):
        raise InputError("supervisor", spec, "a SupervisorSpec")
    _check_tunable(spec)
    params = []
    for inp in spec.inputs:
        params += [Param(n, "around", *WIDTH_BOX, default=w)
                   for n, w in zip(width_names(inp), _widths(inp), strict=True)]  # fmt: skip
    if len(spec.inputs) == 2:
        params.append(Param("tnorm", "choice", choices=tuple(SPEC_TNORMS), default=spec.tnorm))
    for g in _tuned_gains(spec):
        params += [Param(f"{g}.{j + 1}", "around", *GAIN_BOXES[g], default=v)
                   for j, (v, _) in enumerate(_gain_groups(spec, g))]  # fmt: skip
    return SupervisorSpace(method, tuple(params), space="supervisor", base=spec)
