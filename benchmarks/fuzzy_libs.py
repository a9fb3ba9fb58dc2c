"""The paper's three rule bases rebuilt in other fuzzy libraries, for timing side by side.

Each builder returns ``(scalar, batched)``: ``scalar(a, b)`` evaluates one
point, ``batched(A, B)`` many (``None`` when the library has no batched call).
Inputs are the rule base's own inputs (``e_dot, e`` for 49 rules; ``|e_dot|,
|e|`` for 16; ``d`` for 7; ``b`` is ignored then), already clipped, so that
every library computes the same centre-average output ``u`` in [0, 1].

* simpful: Sugeno inference, crisp consequents, ``AND_PRODUCT``: the same
  centre average as afstik.
* scikit-fuzzy (control API): Mamdani with min implication and centroid
  defuzzification over narrow output triangles: the closest it offers; its
  output differs (reported as the agreement column).
* pyfuzzylite: Takagi-Sugeno, constant consequents, ``AlgebraicProduct``,
  ``WeightedAverage``: the same centre average. It requires numpy < 2, so it
  runs in a separate virtual environment (see ``benchmarks/README.md``).
"""

from __future__ import annotations

import numpy as np

from afstik.fuzzy.rulebases import RULE_TABLES
from afstik.fuzzy.supervisor import FuzzySupervisor


def spec(rule_base: str) -> dict:
    """Peaks of each input, consequent indices and output centres (plain lists)."""
    sup = FuzzySupervisor(rule_base)
    parts = sup.system.partitions
    return {
        "rule_base": rule_base,
        "peaks": [list(p.peaks) for p in parts],
        "consequents": np.asarray(RULE_TABLES[rule_base].consequents).tolist(),
        "centres": np.linspace(0.0, 1.0, 7).tolist(),
    }


def _tri(peaks, k):
    """Triangle k as (a, b, c), the edge ones extended outwards (inputs are clipped)."""
    p = peaks
    w = p[1] - p[0]
    a = p[k - 1] if k > 0 else p[0] - w
    c = p[k + 1] if k < len(p) - 1 else p[-1] + w
    return a, p[k], c


def simpful_engine(rule_base: str):
    import simpful as sf

    s = spec(rule_base)
    FS = sf.FuzzySystem(operators=["AND_PRODUCT"], show_banner=False, verbose=False)
    names = ["a", "b"][: len(s["peaks"])]
    for name, peaks in zip(names, s["peaks"], strict=True):
        sets = [
            sf.FuzzySet(function=sf.Triangular_MF(*_tri(peaks, k)), term=f"{name}{k}")
            for k in range(len(peaks))
        ]
        FS.add_linguistic_variable(
            name,
            sf.LinguisticVariable(sets, universe_of_discourse=[peaks[0] - 1.0, peaks[-1] + 1.0]),
        )
    for k, c in enumerate(s["centres"]):
        FS.set_crisp_output_value(f"c{k}", c)
    cons = np.atleast_2d(s["consequents"])
    rules = []
    if len(names) == 1:
        rules = [f"IF (a IS a{k}) THEN (u IS c{cons[0, k]})" for k in range(cons.shape[1])]
    else:
        for i in range(cons.shape[0]):
            for j in range(cons.shape[1]):
                rules.append(f"IF (a IS a{i}) AND (b IS b{j}) THEN (u IS c{cons[i, j]})")
    FS.add_rules(rules)

    def scalar(a, b):
        FS.set_variable("a", a)
        if len(names) > 1:
            FS.set_variable("b", b)
        return FS.Sugeno_inference(["u"])["u"]

    return scalar, None


def skfuzzy_engine(rule_base: str):
    import skfuzzy as fuzz
    from skfuzzy import control as ctrl

    s = spec(rule_base)
    names = ["a", "b"][: len(s["peaks"])]
    ants = []
    for name, peaks in zip(names, s["peaks"], strict=True):
        lo, hi = peaks[0], peaks[-1]
        v = ctrl.Antecedent(np.linspace(lo, hi, 401), name)
        for k in range(len(peaks)):
            v[f"{name}{k}"] = fuzz.trimf(v.universe, list(_tri(peaks, k)))
        ants.append(v)
    out = ctrl.Consequent(np.linspace(-0.05, 1.05, 1101), "u", defuzzify_method="centroid")
    for k, c in enumerate(s["centres"]):
        out[f"c{k}"] = fuzz.trimf(out.universe, [c - 0.02, c, c + 0.02])
    cons = np.atleast_2d(s["consequents"])
    rules = []
    if len(names) == 1:
        for k in range(cons.shape[1]):
            rules.append(ctrl.Rule(ants[0][f"a{k}"], out[f"c{cons[0, k]}"]))
    else:
        for i in range(cons.shape[0]):
            for j in range(cons.shape[1]):
                rules.append(ctrl.Rule(ants[0][f"a{i}"] & ants[1][f"b{j}"], out[f"c{cons[i, j]}"]))
    sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), cache=False)

    def scalar(a, b):
        sim.input["a"] = a
        if len(names) > 1:
            sim.input["b"] = b
        sim.compute()
        return sim.output["u"]

    def batched(A, B):
        sim.input["a"] = A
        if len(names) > 1:
            sim.input["b"] = B
        sim.compute()
        return np.asarray(sim.output["u"])

    return scalar, batched
