"""Supervisor specs: the paper's bases as specs, validation, and TOML/FLL/FIS round trips."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from afstik.errors import AfstikError, InputError
from afstik.fuzzy import FuzzySupervisor, fis, fll, formats, spec_toml
from afstik.fuzzy.spec import (
    INPUT_KINDS,
    PAPER_SPECS,
    FuzzyInput,
    SupervisorSpec,
    example_spec,
    paper_spec,
)


def test_paper_specs_give_the_old_closed_form():
    """Table 1's 3 + |i_e| - |i_edot| on the grid, for every base (product t-norm)."""
    g = np.arange(-3, 4) / 30
    E, ED = np.meshgrid(g, g)
    want = 1.0 + 999.0 * (3 + np.abs(np.round(E * 30)) - np.abs(np.round(ED * 30))) / 6
    for name in PAPER_SPECS:
        kp, kd = FuzzySupervisor(name).gains(E, ED)
        np.testing.assert_allclose(kp, want, atol=1e-9)
        np.testing.assert_allclose(kd, want, atol=1e-9)


def test_increment_adds_k0():
    e, ed = np.linspace(-0.2, 0.2, 9), np.linspace(0.1, -0.1, 9)
    a = FuzzySupervisor("afstik").gains(e, ed)
    i = FuzzySupervisor("afstik", output="increment", k0=(450.0, 200.0)).gains(e, ed)
    np.testing.assert_allclose(i[0], a[0] + 450.0, atol=1e-9)
    np.testing.assert_allclose(i[1], a[1] + 200.0, atol=1e-9)


def test_separate_half_widths_and_levels():
    s = paper_spec(
        "rrbsi-afstik", e_range=0.01, e_dot_range=0.2, levels=[0, 0, 0.1, 0.2, 0.5, 0.9, 1]
    )
    assert s.inputs[0].peaks[0] == -0.2 and s.inputs[0].peaks[-1] == 0.01
    kp, _ = FuzzySupervisor(s).gains(np.array([1.0, 0.0]), np.array([0.0, 1.0]))
    assert kp.tolist() == pytest.approx([1000.0, 1.0])


@pytest.mark.parametrize(
    "make, field",
    [
        (lambda: FuzzyInput("x", (0.0, 1.0)), "inputs.kind"),
        (lambda: FuzzyInput("e", (0.0, 0.0)), "peaks"),
        (lambda: FuzzyInput("e", tuple(range(10))), "peaks"),
        (lambda: FuzzyInput("abs_e", (-1.0, 1.0)), "peaks"),
        (lambda: FuzzyInput("d", (0.0, 1.0)), "peaks"),
        (lambda: FuzzyInput("e", (0.0, 1.0), ("a b", "c")), "labels"),
        (lambda: example_spec().replace(tnorm="max"), "tnorm"),
        (lambda: example_spec().replace(output="delta"), "output"),
        (lambda: example_spec().replace(kp_centres=(1.0,) * 4), "kp"),
        (lambda: example_spec().replace(kp_centres=(-1.0, 1, 2, 3, 4)), "kp"),
        (lambda: example_spec().replace(kd_centres=()), "kd"),
        (lambda: example_spec().replace(rules=((0, 1, 2),)), "rules"),
        (lambda: example_spec().replace(rules=((9,) * 3,) * 5), "rules"),
        (lambda: example_spec().replace(name="a b"), "name"),
        (lambda: paper_spec("rrbsi-afstik", levels=[1, 0, 0, 0, 0, 0, 0]), "levels"),
    ],
)
def test_bad_specs_name_the_field(make, field):
    with pytest.raises(InputError, match=field):
        make()


def test_increment_may_have_negative_centres_if_gains_stay_positive():
    s = example_spec().replace(output="increment", kp_centres=(-40.0, 0, 1, 2, 3), k0=(50.0, 450.0))
    assert FuzzySupervisor(s).gains(np.array(0.0), np.array(0.0))[0] > 0
    with pytest.raises(InputError, match="kp0"):
        s.replace(k0=(10.0, 450.0))


def test_toml_errors_name_file_key_value_and_allowed(tmp_path):
    p = tmp_path / "sup.toml"
    text = spec_toml.dumps(example_spec()).replace("0.0005", "0.05")
    p.write_text(text)
    with pytest.raises(InputError) as exc:
        spec_toml.load(p)
    msg = str(exc.value)
    assert msg.startswith(f"{p}: inputs[0].peaks: got ") and "strictly increasing" in msg
    p.write_text("colour = 3\n" + spec_toml.dumps(example_spec()))
    with pytest.raises(InputError, match="key 'colour'"):
        spec_toml.load(p)
    p.write_text("name = [")
    with pytest.raises(AfstikError, match="not valid TOML"):
        spec_toml.load(p)
    with pytest.raises(InputError, match="rules"):
        spec_toml.loads(spec_toml.dumps(example_spec()).replace('"VL", "L"', '"VL", "Q"', 1))


def test_critical_mode_is_not_exported_to_fll_or_fis():
    s = example_spec().replace(kd_mode="critical")
    assert spec_toml.loads(spec_toml.dumps(s)) == s
    for mod in (fll, fis):
        with pytest.raises(InputError, match="kd_mode"):
            mod.dumps(s)


def test_formats_resolve_files_and_names(tmp_path):
    s = example_spec()
    for fmt in formats.FORMATS:
        p = tmp_path / f"s.{fmt}"
        p.write_text(formats.dumps(s, fmt))
        assert formats.resolve(str(p)) == s
    assert formats.resolve("afstik") == PAPER_SPECS["afstik"]
    with pytest.raises(InputError, match="supervisor"):
        formats.resolve("nope")


# -- round trips over random specs ----------------------------------------------------
def _peaks(kind):
    lo, hi = {"abs_e": (0.0, 1.0), "abs_e_dot": (0.0, 1.0), "d": (-1.0, 1.0)}.get(kind, (-1.0, 1.0))
    vals = st.floats(lo, hi, allow_nan=False, allow_subnormal=False)
    base = st.lists(vals, min_size=2, max_size=9, unique=True).map(sorted)
    if kind == "d":
        base = base.filter(lambda p: p[0] < 0 < p[-1])
    return base.filter(lambda p: all(b > a for a, b in zip(p, p[1:], strict=False)))


@st.composite
def specs(draw):
    kinds = draw(st.lists(st.sampled_from(INPUT_KINDS), min_size=1, max_size=2, unique=True))
    inputs = tuple(FuzzyInput(k, tuple(draw(_peaks(k)))) for k in kinds)
    n_out = draw(st.integers(1, 9))
    labels = tuple(f"O{k}" for k in range(n_out))
    idx = st.integers(0, n_out - 1)
    if len(inputs) == 1:
        rules = tuple(draw(st.lists(idx, min_size=inputs[0].size, max_size=inputs[0].size)))
    else:
        row = st.lists(idx, min_size=inputs[1].size, max_size=inputs[1].size).map(tuple)
        rules = tuple(draw(st.lists(row, min_size=inputs[0].size, max_size=inputs[0].size)))
    gain = st.floats(1e-3, 1e4, allow_nan=False)
    output = draw(st.sampled_from(["absolute", "increment"]))
    return SupervisorSpec(
        name=draw(st.from_regex(r"[A-Za-z0-9_.+-]{1,12}", fullmatch=True)),
        inputs=inputs,
        rules=rules,
        output_labels=labels,
        kp_centres=tuple(draw(st.lists(gain, min_size=n_out, max_size=n_out))),
        kd_centres=tuple(draw(st.lists(gain, min_size=n_out, max_size=n_out))),
        tnorm=draw(st.sampled_from(["product", "min"])),
        output=output,
        k0=(draw(st.floats(0.0, 1e3)), draw(st.floats(0.0, 1e3))),
        tau_in=draw(st.sampled_from([0.0, 0.002, 0.05])),
        tau_gain=draw(st.sampled_from([0.0, 0.01, 1.5])),
    )


@given(specs())
def test_export_then_import_gives_the_same_spec(spec):
    for fmt in formats.FORMATS:
        back = formats.from_text(formats.dumps(spec, fmt), fmt)
        assert back == spec, fmt


@given(specs(), st.floats(-2, 2), st.floats(-2, 2))
def test_imported_spec_gives_the_same_gains(spec, e, ed):
    ref = FuzzySupervisor(spec).gains(np.array(e), np.array(ed))
    for fmt in formats.FORMATS:
        got = FuzzySupervisor(formats.from_text(formats.dumps(spec, fmt), fmt)).gains(
            np.array(e), np.array(ed)
        )
        assert got == ref


@pytest.mark.parametrize("field", ["tau_in", "tau_gain"])
@pytest.mark.parametrize("bad", [-1e-3, float("inf"), float("nan"), "0.1", True])
def test_filter_constants_are_finite_and_non_negative(field, bad):
    with pytest.raises(InputError, match=field):
        paper_spec("rrbsi-afstik", **{field: bad})


def test_filters_round_trip_through_toml_and_stay_out_of_unfiltered_files():
    spec = paper_spec("afstik", tau_in=0.004, tau_gain=0.02)
    assert spec.filtered and not PAPER_SPECS["afstik"].filtered
    assert spec_toml.loads(spec_toml.dumps(spec)) == spec
    assert SupervisorSpec.from_dict(spec.to_dict()) == spec
    assert "tau_in" not in spec_toml.dumps(PAPER_SPECS["afstik"])
    assert spec != PAPER_SPECS["afstik"]
