"""pyfuzzylite side of the fuzzy benchmark, run in its own virtual environment.

pyfuzzylite 8 requires numpy < 2, which would downgrade the main environment,
so ``benchmarks/run.py`` calls this script with the interpreter of
``AFSTIK_FUZZYLITE_PYTHON`` (default ``.venv-fuzzylite/bin/python`` in the repository). It reads
one JSON document on stdin (``{"specs": [...], "a": [...], "b": [...],
"repeat": k}``) and prints ``{rule_base: {"scalar_ns", "batched_ns", "u"}}``.
Needs only pyfuzzylite and numpy; it does not import afstik.
"""

from __future__ import annotations

import json
import sys
import time

import fuzzylite as fl
import numpy as np


def _tri(peaks, k):
    w = peaks[1] - peaks[0]
    a = peaks[k - 1] if k > 0 else peaks[0] - w
    c = peaks[k + 1] if k < len(peaks) - 1 else peaks[-1] + w
    return a, peaks[k], c


def engine(spec):
    names = ["a", "b"][: len(spec["peaks"])]
    inputs = []
    for name, peaks in zip(names, spec["peaks"], strict=True):
        terms = [fl.Triangle(f"{name}{k}", *_tri(peaks, k)) for k in range(len(peaks))]
        inputs.append(fl.InputVariable(name, minimum=peaks[0], maximum=peaks[-1], terms=terms))
    out = fl.OutputVariable(
        "u",
        minimum=0.0,
        maximum=1.0,
        defuzzifier=fl.WeightedAverage(),
        terms=[fl.Constant(f"c{k}", c) for k, c in enumerate(spec["centres"])],
    )
    cons = np.atleast_2d(spec["consequents"])
    rules = []
    if len(names) == 1:
        rules = [f"if a is a{k} then u is c{cons[0, k]}" for k in range(cons.shape[1])]
    else:
        for i in range(cons.shape[0]):
            for j in range(cons.shape[1]):
                rules.append(f"if a is a{i} and b is b{j} then u is c{cons[i, j]}")
    block = fl.RuleBlock(
        conjunction=fl.AlgebraicProduct(),
        implication=fl.AlgebraicProduct(),
        activation=fl.General(),
        rules=[fl.Rule.create(r) for r in rules],
    )
    eng = fl.Engine("afstik", input_variables=inputs, output_variables=[out], rule_blocks=[block])
    return eng, names


def main():
    doc = json.load(sys.stdin)
    a = np.asarray(doc["a"], dtype=float)
    b = np.asarray(doc["b"], dtype=float)
    reps = int(doc.get("repeat", 5))
    res = {}
    for spec in doc["specs"]:
        eng, names = engine(spec)
        iv = [eng.input_variable(n) for n in names]
        nsc = min(len(a), 300)

        def scalar_all(eng=eng, iv=iv, nsc=nsc):
            u = []
            for k in range(nsc):
                iv[0].value = float(a[k])
                if len(iv) > 1:
                    iv[1].value = float(b[k])
                eng.process()
                u.append(float(eng.output_variable("u").value))
            return u

        def batched(eng=eng, iv=iv):
            iv[0].value = a
            if len(iv) > 1:
                iv[1].value = b
            eng.process()
            return np.asarray(eng.output_variable("u").value, dtype=float)

        ts, tb = [], []
        u = scalar_all()
        for _ in range(reps):
            t0 = time.perf_counter()
            scalar_all()
            ts.append((time.perf_counter() - t0) / nsc)
        try:
            ub = batched()
            for _ in range(reps):
                t0 = time.perf_counter()
                batched()
                tb.append((time.perf_counter() - t0) / len(a))
        except Exception:  # noqa: BLE001 - a missing batched mode is a result, not a crash
            ub = None
        res[spec["rule_base"]] = {
            "scalar_ns": float(np.median(ts) * 1e9),
            "batched_ns": float(np.median(tb) * 1e9) if tb else None,
            "u": u,
            "u_batched": None if ub is None else ub.tolist(),
            "version": fl.__version__,
        }
    json.dump(res, sys.stdout)


if __name__ == "__main__":
    main()
