"""Parameter spaces: every point of the unit box decodes to valid settings."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from afstik.errors import InputError
from afstik.studies.batch import Scenario, _build
from afstik.tuning.spaces import (
    FUZZY_METHODS,
    KD_BOX,
    KP_BOX,
    SPACES,
    TUNABLE_METHODS,
    scenario_fields,
    space_for,
)


@pytest.mark.parametrize("space", SPACES)
@pytest.mark.parametrize("method", TUNABLE_METHODS)
def test_default_point_is_the_papers_defaults(method, space):
    s = space_for(method, space)
    p = s.decode(s.default_u())
    ref = Scenario(method=method)
    if method == "cik":
        assert p == pytest.approx({"kp": 450.0, "kd": 450.0})
    elif method == "csosm-aik":
        assert p == pytest.approx({"kp": 450.0, "kd": 200.0, "ki": 400.0, "k1": 150.0})
    else:
        assert p["kd_mode"] == ref.kd_mode and p["tnorm"] == ref.tnorm
        assert p["kp_range"] == pytest.approx(ref.kp_range)
        assert p["kd_range"] == pytest.approx(ref.kd_range)
        f = scenario_fields({"method": method, **p})
        if "supervisor" not in f:
            assert p["input_range"] == pytest.approx(ref.input_range)
            return
        from afstik.fuzzy.spec import paper_spec

        a, b = f["supervisor"], paper_spec(method)
        assert np.allclose(a.kp_centres, b.kp_centres) and np.allclose(a.kd_centres, b.kd_centres)
        for x, y in zip(a.inputs, b.inputs, strict=True):
            assert x.kind == y.kind and np.allclose(x.peaks, y.peaks)
        assert (a.tnorm, a.kd_mode, a.output, a.rules) == (b.tnorm, b.kd_mode, b.output, b.rules)


@given(st.sampled_from(TUNABLE_METHODS), st.sampled_from(SPACES), st.data())
def test_every_point_builds_a_controller(method, space, data):
    s = space_for(method, space)
    u = data.draw(st.lists(st.floats(0.0, 1.0), min_size=s.dim, max_size=s.dim))
    p = s.decode(u)
    for k, box in (("kp_range", KP_BOX), ("kd_range", KD_BOX)):
        if k in p:
            assert 0 < p[k][0] < p[k][1]
            assert 10 ** box[0] * (1 - 1e-12) <= p[k][0] and p[k][1] <= 10 ** box[1] * (1 + 1e-12)
    for k in ("input_range", "e_range", "e_dot_range"):
        if k in p:
            assert 1e-6 * (1 - 1e-12) <= p[k] <= 1.0 * (1 + 1e-12)
    if "levels" in p:
        assert p["levels"][0] == 0.0 and p["levels"][-1] == 1.0
        assert np.all(np.diff(p["levels"]) > 0)
    fields = scenario_fields({"method": method, **p})
    _build(Scenario(duration=0.01, **fields))  # no InputError


def test_choices_are_thresholded_and_round_trip():
    s = space_for("afstik")
    i = s.names.index("tnorm")
    u = s.default_u()
    for x, want in ((0.0, "product"), (0.49, "product"), (0.51, "min"), (1.0, "min")):
        u[i] = x
        assert s.values(u)["tnorm"] == want
    assert np.allclose(s.default_u(), [p.encode(p.default, s.values(s.default_u()))
                                       for p in s.params])  # fmt: skip


def test_bad_method_and_shape():
    with pytest.raises(InputError):
        space_for("tik")
    with pytest.raises(InputError):
        space_for("cik").values([0.5])


def _gain_ends(method: str, space: str, u) -> dict:
    """``{"kp": [values], "kd": [values]}`` a method's gains can take at ``u``."""
    p = space_for(method, space).decode(u)
    return {g: list(p.get(f"{g}_range", ())) + ([p[g]] if g in p else []) for g in ("kp", "kd")}


@pytest.mark.parametrize("method", TUNABLE_METHODS)
def test_kp_and_kd_have_the_same_box_in_every_method(method):
    s = space_for(method)
    lo, hi = _gain_ends(method, "full", np.zeros(s.dim)), _gain_ends(method, "full", np.ones(s.dim))
    for g, box in (("kp", KP_BOX), ("kd", KD_BOX)):
        assert min(lo[g]) == pytest.approx(10 ** box[0])
        assert max(hi[g]) == pytest.approx(10 ** box[1])


@pytest.mark.parametrize("method", FUZZY_METHODS)
def test_the_reduced_space_has_as_many_parameters_as_csosm_aik(method):
    r = space_for(method, "reduced")
    assert r.dim == space_for("csosm-aik").dim == 4
    assert r.label == f"{method}-reduced" and space_for(method).label == method
    top = _gain_ends(method, "reduced", np.ones(4))
    assert top["kp"] == pytest.approx([1.0, 10 ** KP_BOX[1]])
    assert top["kd"] == pytest.approx([1.0, 10 ** KD_BOX[1]])


@pytest.mark.parametrize("method", ["afstik", "rrb-afstik", "rrbsi-afstik"])
def test_filtered_spaces_add_the_two_time_constants_and_keep_the_old_spaces(method):
    from afstik.tuning.spaces import TAU_BOX

    assert (space_for(method, "full").dim, space_for(method, "reduced").dim) == (15, 4)
    for base in ("full", "reduced"):
        old, new = space_for(method, base), space_for(method, f"{base}-filtered")
        assert new.names == (*old.names, "tau_in", "tau_gain")
        assert new.label == f"{method}-{base}-filtered"
        u = new.default_u()
        assert u[-2:].tolist() == [0.0, 0.0]  # the start: the paper's unfiltered supervisor
        d = new.decode(u)
        assert d["tau_in"] == d["tau_gain"] == 0.0
        assert {k: v for k, v in d.items() if not k.startswith("tau")} == old.decode(u[:-2])
        u[-2:] = [1e-9, 1.0]
        d = new.decode(u)
        assert d["tau_in"] == pytest.approx(10 ** TAU_BOX[0], rel=1e-6)
        assert d["tau_gain"] == pytest.approx(0.05)
        spec = scenario_fields({"method": method, **d})["supervisor"]
        assert spec.tau_gain == pytest.approx(0.05) and spec.filtered


def test_frozen_ablation_runs_a_filtered_supervisor():
    from afstik.tuning.ablation import frozen_fields
    from afstik.tuning.scenarios import scenario_set

    s = space_for("rrbsi-afstik", "reduced-filtered")
    u = s.default_u()
    u[-2:] = [0.6, 0.6]
    params = {"method": "rrbsi-afstik", **s.decode(u)}
    (f,) = frozen_fields(params, scenario_set("train", "planar2", quick=True)[:1])
    assert f["method"] == "cik" and len(f["kp"]) == 2 and all(k > 0 for k in f["kp"])
