"""Cross-check the hand-written engine against simpful on the paper's rule bases."""

import numpy as np
import pytest

from afstik.fuzzy import (
    GAIN_LABELS,
    INPUT_LABELS,
    MAGNITUDE_LABELS,
    TABLE1,
    TABLE2,
    FuzzySupervisor,
)

simpful = pytest.importorskip("simpful")


def _sets(lo, hi, labels):
    peaks = np.linspace(lo, hi, len(labels))
    step = peaks[1] - peaks[0]
    return [
        simpful.TriangleFuzzySet(p - step, p, p + step, term=lab)
        for p, lab in zip(peaks, labels, strict=True)
    ]


def _simpful_system(table, tnorm):
    ops = ["AND_PRODUCT"] if tnorm == "product" else None
    fs = simpful.FuzzySystem(operators=ops, show_banner=False, verbose=False)
    centres = np.linspace(1.0, 1000.0, 7)
    for lab, c in zip(GAIN_LABELS, centres, strict=True):
        fs.set_crisp_output_value(lab, float(c))
    rules = []
    if table is TABLE1:
        fs.add_linguistic_variable(
            "e",
            simpful.LinguisticVariable(
                _sets(-0.1, 0.1, INPUT_LABELS), universe_of_discourse=[-0.1, 0.1]
            ),
        )
        fs.add_linguistic_variable(
            "ed",
            simpful.LinguisticVariable(
                _sets(-0.1, 0.1, INPUT_LABELS), universe_of_discourse=[-0.1, 0.1]
            ),
        )
        for i, rl in enumerate(INPUT_LABELS):
            for j, cl in enumerate(INPUT_LABELS):
                out = GAIN_LABELS[TABLE1.consequents[i, j]]
                rules.append(f"IF (ed IS {rl}) AND (e IS {cl}) THEN (K IS {out})")
    else:
        fs.add_linguistic_variable(
            "e",
            simpful.LinguisticVariable(
                _sets(0.0, 0.1, MAGNITUDE_LABELS), universe_of_discourse=[0.0, 0.1]
            ),
        )
        fs.add_linguistic_variable(
            "ed",
            simpful.LinguisticVariable(
                _sets(0.0, 0.1, MAGNITUDE_LABELS), universe_of_discourse=[0.0, 0.1]
            ),
        )
        for i, rl in enumerate(MAGNITUDE_LABELS):
            for j, cl in enumerate(MAGNITUDE_LABELS):
                out = GAIN_LABELS[TABLE2.consequents[i, j]]
                rules.append(f"IF (ed IS {rl}) AND (e IS {cl}) THEN (K IS {out})")
    fs.add_rules(rules)
    return fs


@pytest.mark.parametrize("tnorm", ["product", "min"])
@pytest.mark.parametrize("table", [TABLE1, TABLE2], ids=["49 rules", "16 rules"])
def test_matches_simpful_sugeno(table, tnorm, rng):
    fs = _simpful_system(table, tnorm)
    sup = FuzzySupervisor(table.name, tnorm=tnorm)
    pts = rng.uniform(-0.1, 0.1, size=(150, 2))
    grid = np.arange(-3, 4) / 30
    pts = np.vstack([pts, [[a, b] for a in grid for b in grid[::2]]])
    for e, ed in pts:
        if table is TABLE2:
            fs.set_variable("e", abs(e))
            fs.set_variable("ed", abs(ed))
        else:
            fs.set_variable("e", e)
            fs.set_variable("ed", ed)
        ref = fs.Sugeno_inference(["K"])["K"]
        ours = sup.gains(np.array(e), np.array(ed))[0]
        assert ours == pytest.approx(ref, abs=1e-9), (e, ed)


def test_matches_simpful_single_input(rng):
    fs = simpful.FuzzySystem(show_banner=False, verbose=False)
    for lab, c in zip(GAIN_LABELS, np.linspace(1.0, 1000.0, 7), strict=True):
        fs.set_crisp_output_value(lab, float(c))
    fs.add_linguistic_variable(
        "d",
        simpful.LinguisticVariable(
            _sets(-0.1, 0.1, INPUT_LABELS), universe_of_discourse=[-0.1, 0.1]
        ),
    )
    fs.add_rules(
        [f"IF (d IS {a}) THEN (K IS {b})" for a, b in zip(INPUT_LABELS, GAIN_LABELS, strict=True)]
    )
    sup = FuzzySupervisor("rrbsi-afstik")
    for e, ed in rng.uniform(-0.1, 0.1, size=(200, 2)):
        fs.set_variable("d", abs(e) - abs(ed))
        ref = fs.Sugeno_inference(["K"])["K"]
        assert sup.gains(np.array(e), np.array(ed))[0] == pytest.approx(ref, abs=1e-9)


def test_vectorised_equals_scalar(rng):
    sup = FuzzySupervisor("afstik", tnorm="min")
    E = rng.uniform(-0.15, 0.15, size=(5, 3))
    ED = rng.uniform(-0.15, 0.15, size=(5, 3))
    kp, _ = sup.gains(E, ED)
    for idx in np.ndindex(E.shape):
        assert kp[idx] == sup.gains(np.array(E[idx]), np.array(ED[idx]))[0]


@pytest.mark.parametrize("name", ["afstik", "rrb-afstik", "rrbsi-afstik"])
@pytest.mark.parametrize("tnorm", ["product", "min"])
def test_blocks_give_the_same_bits_as_one_evaluation(monkeypatch, name, tnorm, rng):
    from afstik.fuzzy import inference

    sup = FuzzySupervisor(name, tnorm=tnorm)
    E = rng.uniform(-0.15, 0.15, size=(37, 29))
    ED = rng.uniform(-0.15, 0.15, size=(29,))  # broadcast against E
    whole = sup.gains(E, ED)
    monkeypatch.setattr(inference, "BLOCK", 100)  # 11 blocks, the last one short
    blocked = sup.gains(E, ED)
    for a, b in zip(whole, blocked, strict=True):
        assert a.shape == (37, 29)
        np.testing.assert_array_equal(a, b)
