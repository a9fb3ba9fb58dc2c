"""The space of a user's own spec: the spec round-trips exactly; every point keeps its structure."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from afstik.errors import InputError
from afstik.fuzzy.spec import (
    INPUT_KINDS,
    MAX_SETS,
    PAPER_SPECS,
    FuzzyInput,
    SupervisorSpec,
    example_spec,
)
from afstik.fuzzy.supervisor import FuzzySupervisor
from afstik.studies.batch import Scenario, _build
from afstik.tuning.spaces import FUZZY_METHODS, KD_BOX, KP_BOX, WIDTH_BOX, scenario_fields
from afstik.tuning.supervisor_space import supervisor_space, width_names

TOL = 1e-12


def _peaks(draw, kind: str, n: int) -> tuple:
    gaps = draw(st.lists(st.floats(0.05, 1.0), min_size=n - 1, max_size=n - 1))
    x = np.concatenate([[0.0], np.cumsum(gaps)])
    x = x / x[-1]
    w = 10.0 ** draw(st.floats(-5.5, -0.1))
    if kind == "d":
        neg = 10.0 ** draw(st.floats(-5.5, -0.1))
        return tuple(float(v) for v in -neg + (neg + w) * x)
    if kind.startswith("abs"):
        return tuple(float(v) for v in w * x)
    return tuple(float(v) for v in w * (2.0 * x - 1.0))


@st.composite
def specs(draw) -> SupervisorSpec:
    """Any valid spec whose numbers lie in the boxes: 1-2 inputs, ties, unused labels, modes."""
    kinds = draw(st.lists(st.sampled_from(INPUT_KINDS), min_size=1, max_size=2, unique=True))
    inputs = tuple(FuzzyInput(k, _peaks(draw, k, draw(st.integers(2, MAX_SETS)))) for k in kinds)
    n_out = draw(st.integers(1, 7))
    shape = tuple(i.size for i in inputs)
    flat = draw(st.lists(st.integers(0, n_out - 1), min_size=int(np.prod(shape)),
                         max_size=int(np.prod(shape))))  # fmt: skip
    rules = np.array(flat).reshape(shape).tolist()
    rules = tuple(rules) if len(shape) == 1 else tuple(tuple(r) for r in rules)
    output = draw(st.sampled_from(("absolute", "increment")))
    k0 = (draw(st.floats(1.0, 1000.0)), draw(st.floats(1.0, 1000.0)))
    off = k0 if output == "increment" else (0.0, 0.0)

    def centres(box, k):
        pool = [10.0 ** draw(st.floats(box[0], box[1])) for _ in range(3)]  # ties are likely
        gains = [draw(st.sampled_from(pool)) if draw(st.booleans()) else 10.0 ** draw(
            st.floats(box[0], box[1])) for _ in range(n_out)]  # fmt: skip
        return tuple(g - off[k] for g in gains)

    kd_mode = draw(st.sampled_from(("paper", "critical")))
    kd = centres(KD_BOX, 1) if kd_mode == "paper" or draw(st.booleans()) else ()
    tnorm = draw(st.sampled_from(("product", "min")))
    labels = tuple(f"L{k}" for k in range(n_out))
    return SupervisorSpec(name="drawn", inputs=inputs, rules=rules, output_labels=labels,
                          kp_centres=centres(KP_BOX, 0), kd_centres=kd, tnorm=tnorm,
                          kd_mode=kd_mode, output=output, k0=k0)  # fmt: skip


@given(specs(), st.sampled_from(FUZZY_METHODS))
def test_decode_of_encode_is_the_spec_exactly(spec, method):
    s = supervisor_space(method, spec)
    u = s.encode(spec)
    assert np.array_equal(u, s.default_u())
    assert s.spec_at(u) == spec
    assert SupervisorSpec.from_dict(s.decode(u)["supervisor"]) == spec
    assert scenario_fields({"method": method, **s.decode(u)})["supervisor"] == spec
    assert s.default_params() == {"method": method, **s.decode(u)}


def _used(spec) -> list:
    return sorted({int(c) for c in spec.rule_array().ravel()})


@given(specs(), st.data())
def test_every_point_keeps_the_structure_and_lies_in_the_boxes(spec, data):
    s = supervisor_space("rrbsi-afstik", spec)
    u = data.draw(st.lists(st.floats(0.0, 1.0), min_size=s.dim, max_size=s.dim))
    t = s.spec_at(u)
    assert [(i.kind, i.size, i.labels) for i in t.inputs] == [
        (i.kind, i.size, i.labels) for i in spec.inputs
    ]
    assert t.rules == spec.rules and t.output_labels == spec.output_labels
    assert (t.kd_mode, t.output, t.k0, t.name) == (spec.kd_mode, spec.output, spec.k0, spec.name)
    if len(spec.inputs) == 1:
        assert t.tnorm == spec.tnorm and "tnorm" not in s.names
    lo, hi = 10.0 ** WIDTH_BOX[0], 10.0 ** WIDTH_BOX[1]
    for a, b in zip(t.inputs, spec.inputs, strict=True):
        sides = (a.peaks[-1], -a.peaks[0]) if a.kind == "d" else (np.max(np.abs(a.peaks)),)
        assert all(lo * (1 - TOL) <= w <= hi * (1 + TOL) for w in sides)
        assert np.array_equal(np.sign(a.peaks), np.sign(b.peaks))  # each side scaled alone
    used = _used(spec)
    gains = ((0, KP_BOX), (1, KD_BOX)) if spec.kd_mode == "paper" else ((0, KP_BOX),)
    for k, box in gains:
        new, old = t.gain_centres()[k], spec.gain_centres()[k]
        for c in used:
            assert 10 ** box[0] * (1 - TOL) <= new[c] <= 10 ** box[1] * (1 + TOL)
            for d in used:  # labels keep their order, equal centres stay equal
                if old[c] < old[d]:
                    assert new[c] <= new[d]
                elif old[c] == old[d]:
                    assert new[c] == new[d]
        for c in set(range(len(old))) - set(used):
            assert (t.kp_centres, t.kd_centres)[k][c] == (spec.kp_centres, spec.kd_centres)[k][c]
    again = s.spec_at(s.encode(t))
    assert np.allclose(again.kp_centres, t.kp_centres, rtol=1e-9, atol=1e-9)
    for a, b in zip(again.inputs, t.inputs, strict=True):
        assert np.allclose(a.peaks, b.peaks, rtol=1e-9, atol=1e-15)
    _build(Scenario(duration=0.01, method="rrbsi-afstik", supervisor=t))  # no InputError


def test_the_parameters_of_a_two_input_spec():
    s = supervisor_space("afstik", example_spec())
    assert s.label == "afstik" and s.space == "supervisor"
    assert s.names == ("abs_e_range", "e_dot_range", "tnorm", *(f"kp.{j}" for j in range(1, 6)),
                       *(f"kd.{j}" for j in range(1, 6)))  # fmt: skip
    d = supervisor_space("rrbsi-afstik", PAPER_SPECS["rrbsi-afstik"])
    assert d.names[:2] == width_names(PAPER_SPECS["rrbsi-afstik"].inputs[0])
    top = d.spec_at(np.ones(d.dim))
    assert top.inputs[0].peaks[-1] == pytest.approx(1.0) and top.inputs[0].peaks[0] == (
        pytest.approx(-1.0)
    )
    assert max(top.kp_centres) == pytest.approx(1e5) and max(top.kd_centres) == pytest.approx(1e4)
    low = d.spec_at(np.zeros(d.dim))
    assert min(low.kp_centres) == pytest.approx(0.1) and min(low.kd_centres) == pytest.approx(0.1)


def test_the_output_mode_is_kept_because_both_modes_make_the_same_laws():
    inc = example_spec().replace(output="increment", k0=(300.0, 20.0),
                                 kp_centres=(-250.0, -150.0, 100.0, 600.0, 2200.0),
                                 kd_centres=(-5.0, 5.0, 20.0, 40.0, 80.0))  # fmt: skip
    kp, kd = inc.gain_centres()
    absolute = inc.replace(output="absolute", kp_centres=kp, kd_centres=kd)
    rng = np.random.default_rng(0)
    e, e_dot = rng.normal(0.0, 0.01, 200), rng.normal(0.0, 0.05, 200)
    a, b = FuzzySupervisor(inc).gains(e, e_dot), FuzzySupervisor(absolute).gains(e, e_dot)
    assert np.allclose(a[0], b[0], rtol=1e-12) and np.allclose(a[1], b[1], rtol=1e-12)
    s = supervisor_space("afstik", inc)
    assert "output" not in s.names and s.spec_at(np.full(s.dim, 0.3)).output == "increment"


def test_critical_kd_mode_keeps_the_kd_centres():
    spec = example_spec().replace(kd_mode="critical")
    s = supervisor_space("afstik", spec)
    assert not any(n.startswith("kd.") for n in s.names)
    assert s.spec_at(np.full(s.dim, 0.9)).kd_centres == spec.kd_centres


WIDE = FuzzyInput("abs_e", (0.0, 0.1, 0.2, 0.5, 2.0))  # 2 m: beyond the half-width box


@pytest.mark.parametrize(
    "change, field",
    [
        ({"kp_centres": (50.0, 150.0, 400.0, 900.0, 2e5)}, "kp"),
        ({"kd_centres": (0.01, 25.0, 40.0, 60.0, 100.0)}, "kd"),
        ({"inputs": (WIDE, FuzzyInput("e_dot", (-0.05, 0.0, 0.05)))}, "inputs[0].peaks"),
        # in increment mode the box is on the gain k0 + centre: 450 - 449.95 = 0.05 < 0.1
        ({"output": "increment", "kd_centres": (-449.95, 25.0, 40.0, 60.0, 100.0)}, "kd"),
    ],
)
def test_numbers_outside_the_boxes_are_refused_naming_the_field(change, field):
    spec = example_spec().replace(**change)
    with pytest.raises(InputError) as exc:
        supervisor_space("afstik", spec)
    assert exc.value.field == field and "box" in str(exc.value)


@pytest.mark.parametrize("method", ["cik", "csosm-aik", "tik"])
def test_only_a_fuzzy_method_drives_a_spec(method):
    with pytest.raises(InputError) as exc:
        supervisor_space(method, example_spec())
    assert exc.value.field == "--method" and "fuzzy" in exc.value.allowed


def test_a_spec_of_another_structure_does_not_encode():
    s = supervisor_space("afstik", example_spec())
    with pytest.raises(InputError):
        s.encode(PAPER_SPECS["afstik"])
    with pytest.raises(InputError):
        s.encode(example_spec().replace(rules=((0, 0, 1), (2, 1, 2), (3, 2, 3), (4, 3, 4),
                                               (4, 4, 4))))  # fmt: skip
    swapped = example_spec().replace(kp_centres=(150.0, 50.0, 400.0, 900.0, 2500.0))
    with pytest.raises(InputError):
        s.encode(swapped)
    assert math.isfinite(s.encode(example_spec()).sum())


def test_a_tuned_increment_spec_at_the_box_edge_tunes_again():
    from afstik.fuzzy.formats import dumps, from_text

    spec = example_spec().replace(output="increment", k0=(1.0, 1.0),
                                  kp_centres=(49.0, 149.0, 399.0, 899.0, 2499.0),
                                  kd_centres=(14.0, 24.0, 39.0, 59.0, 99.0))  # fmt: skip
    s = supervisor_space("afstik", spec)
    low = from_text(dumps(s.spec_at(np.zeros(s.dim)), "toml"), "toml")  # k0 + centre ~ 0.1
    again = supervisor_space("afstik", low)
    assert again.spec_at(again.default_u()) == low
