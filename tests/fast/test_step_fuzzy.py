"""The compiled fuzzy evaluation (`afstik.fast.step`) against the readable engine, to 1e-12.

Random supervisor specs of every kind the specs allow (one or two inputs of
any kind, 2 to MAX_SETS sets on non-uniform partitions, both t-norms, both
output and kd modes) and random points, some beyond the partitions (clipping).
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import afstik
from afstik.fast import kernels, step
from afstik.fast.pack import pack_controller
from afstik.fuzzy.spec import (
    INPUT_KINDS,
    MAX_SETS,
    FuzzyInput,
    SupervisorSpec,
    paper_spec,
)
from afstik.fuzzy.supervisor import RULE_BASES, FuzzySupervisor

TOL = 1e-12


@st.composite
def peaks_of(draw, kind):
    """Strictly increasing peaks valid for ``kind`` (magnitudes >= 0, d straddling 0)."""
    n = draw(st.integers(2, MAX_SETS))
    steps = draw(st.lists(st.floats(0.05, 1.0), min_size=n - 1, max_size=n - 1))
    p = np.concatenate([[0.0], np.cumsum(steps)])
    if kind in ("abs_e", "abs_e_dot"):
        p = p + draw(st.floats(0.0, 0.2))
    else:
        frac = draw(st.floats(0.05, 0.95))
        p = p - frac * p[-1]
        if kind == "d" and not p[0] < 0 < p[-1]:
            p = p - 0.5 * (p[0] + p[-1])
    return tuple(float(v) for v in p)


@st.composite
def specs(draw):
    """A random valid `SupervisorSpec`."""
    kinds = draw(st.lists(st.sampled_from(INPUT_KINDS), min_size=1, max_size=2, unique=True))
    inputs = tuple(FuzzyInput(k, draw(peaks_of(k))) for k in kinds)
    n_out = draw(st.integers(1, 7))
    label = st.integers(0, n_out - 1)
    if len(inputs) == 1:
        rules = tuple(draw(st.lists(label, min_size=inputs[0].size, max_size=inputs[0].size)))
    else:
        n0, n1 = inputs[0].size, inputs[1].size
        rules = tuple(tuple(draw(st.lists(label, min_size=n1, max_size=n1))) for _ in range(n0))
    output = draw(st.sampled_from(("absolute", "increment")))
    kd_mode = draw(st.sampled_from(("paper", "critical")))
    gain = st.floats(1.0, 500.0)
    return SupervisorSpec(
        name="random",
        inputs=inputs,
        rules=rules,
        output_labels=tuple(f"L{k}" for k in range(n_out)),
        kp_centres=tuple(draw(st.lists(gain, min_size=n_out, max_size=n_out))),
        kd_centres=tuple(draw(st.lists(gain, min_size=n_out, max_size=n_out))),
        tnorm=draw(st.sampled_from(("product", "min"))),
        kd_mode=kd_mode,
        output=output,
    )


points = st.lists(
    st.tuples(st.floats(-3.0, 3.0, allow_nan=False), st.floats(-3.0, 3.0, allow_nan=False)),
    min_size=1,
    max_size=30,
)


def _check(spec, pts):
    e = np.array([p[0] for p in pts])
    ed = np.array([p[1] for p in pts])
    ref_kp, ref_kd = FuzzySupervisor(spec).gains(e, ed)
    c = pack_controller(afstik.make_controller("rrbsi-afstik", afstik.planar2(), supervisor=spec))
    for fn in (kernels.fuzzy_gains_many, kernels.fuzzy_gains_dense_many):
        kp, kd = np.empty_like(e), np.empty_like(e)
        fn(c, e, ed, kp, kd)
        np.testing.assert_allclose(kp, ref_kp, rtol=0, atol=TOL * max(1.0, np.abs(ref_kp).max()))
        np.testing.assert_allclose(kd, ref_kd, rtol=0, atol=TOL * max(1.0, np.abs(ref_kd).max()))
    # the one-point form the feedback calls
    for k in range(e.size):
        kp1, kd1 = step.fuzzy_gains(c.fz_meta, c.fz_tab, e[k], ed[k])
        assert abs(kp1 - ref_kp[k]) <= TOL * max(1.0, abs(ref_kp[k]))
        assert abs(kd1 - ref_kd[k]) <= TOL * max(1.0, abs(ref_kd[k]))


@settings(max_examples=80, deadline=None)
@given(specs(), points)
def test_random_specs_match_the_readable_engine(spec, pts):
    _check(spec, pts)


@settings(max_examples=20, deadline=None)
@given(points)
def test_paper_rule_bases_match_the_readable_engine(pts):
    """The 49-, 16- and 7-rule bases of the paper, both t-norms and kd modes."""
    for rb in RULE_BASES:
        for tnorm in ("product", "min"):
            spec = paper_spec(rb, tnorm=tnorm)
            _check(spec, pts)
            _check(spec.replace(kd_mode="critical", output="increment"), pts)


def test_supervisor_record_reads_meta_once():
    """`supervisor_of` holds the sizes and the first/last peaks the law reads."""
    spec = paper_spec("rrbsi-afstik")
    c = pack_controller(afstik.make_controller("rrbsi-afstik", afstik.planar2(), supervisor=spec))
    sup = step.supervisor_of(c.fz_meta, c.fz_tab)
    p = spec.inputs[0].peaks
    assert sup.n_in == 1 and sup.n_sets[0] == len(p)
    assert sup.lo[0] == p[0] and sup.hi[0] == p[-1]
    assert not sup.tmin
