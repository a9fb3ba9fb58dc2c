import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from afstik.errors import InputError
from afstik.fuzzy import FuzzySupervisor

signal = st.floats(-0.3, 0.3, allow_nan=False)
ranges = st.tuples(st.floats(0.1, 100.0), st.floats(1.0, 5000.0)).map(lambda t: (t[0], t[0] + t[1]))


@given(
    signal,
    signal,
    st.sampled_from(["afstik", "rrb-afstik", "rrbsi-afstik"]),
    st.sampled_from(["product", "min"]),
    ranges,
    ranges,
)
def test_gains_stay_within_their_range(e, ed, base, tnorm, kp_range, kd_range):
    sup = FuzzySupervisor(base, kp_range=kp_range, kd_range=kd_range, tnorm=tnorm)
    kp, kd = sup.gains(np.array(e), np.array(ed))
    assert kp_range[0] - 1e-9 <= kp <= kp_range[1] + 1e-9
    assert kd_range[0] - 1e-9 <= kd <= kd_range[1] + 1e-9


@given(st.lists(st.floats(-0.2, 0.2), min_size=2, max_size=50))
def test_seven_rule_gain_is_monotone_in_d(ds):
    sup = FuzzySupervisor("rrbsi-afstik")
    d = np.sort(np.array(ds))
    # d = |e| - |e_dot| with e_dot = 0 for d >= 0 and e = 0 for d < 0
    e = np.where(d >= 0, d, 0.0)
    ed = np.where(d < 0, -d, 0.0)
    kp, _ = sup.gains(e, ed)
    assert np.all(np.diff(kp) >= -1e-9)


@given(signal, signal)
def test_49_and_16_rules_agree_under_product(e, ed):
    k49 = FuzzySupervisor("afstik").gains(np.array(e), np.array(ed))[0]
    k16 = FuzzySupervisor("rrb-afstik").gains(np.array(e), np.array(ed))[0]
    assert k49 == pytest.approx(k16, abs=1e-9)


@given(signal, signal)
def test_49_and_16_rules_agree_under_min(e, ed):
    k49 = FuzzySupervisor("afstik", tnorm="min").gains(np.array(e), np.array(ed))[0]
    k16 = FuzzySupervisor("rrb-afstik", tnorm="min").gains(np.array(e), np.array(ed))[0]
    assert k49 == pytest.approx(k16, abs=1e-9)


def test_7_equals_49_at_grid_points():
    g = np.arange(-3, 4) / 30
    E, ED = np.meshgrid(g, g)
    for tnorm in ("product", "min"):
        k49 = FuzzySupervisor("afstik", tnorm=tnorm).gains(E, ED)[0]
        k7 = FuzzySupervisor("rrbsi-afstik").gains(E, ED)[0]
        assert np.allclose(k49, k7, atol=1e-9)


def test_7_and_49_differ_between_grid_points_under_min():
    e, ed = np.array(0.0735), np.array(-0.0932)
    k49 = FuzzySupervisor("afstik", tnorm="min").gains(e, ed)[0]
    k7 = FuzzySupervisor("rrbsi-afstik").gains(e, ed)[0]
    assert abs(k49 - k7) > 20.0


def test_paper_centres():
    sup = FuzzySupervisor("rrbsi-afstik")
    d = np.arange(-3, 4) / 30
    kp, kd = sup.gains(np.maximum(d, 0), np.maximum(-d, 0))
    assert np.allclose(kp, [1, 167.5, 334, 500.5, 667, 833.5, 1000])
    assert np.allclose(kd, kp)


def test_large_error_saturates_to_vvh():
    kp, _ = FuzzySupervisor("afstik").gains(np.array(3.0), np.array(0.0))
    assert kp == pytest.approx(1000.0)


def test_critical_mode():
    kp, kd = FuzzySupervisor("rrbsi-afstik", kd_mode="critical").gains(
        np.array(0.02), np.array(0.0)
    )
    assert kd == pytest.approx(2 * np.sqrt(kp))


def test_separate_ranges():
    kp, kd = FuzzySupervisor("rrbsi-afstik", kp_range=(10, 20), kd_range=(1, 3)).gains(
        np.array(0.1), np.array(0.0)
    )
    assert (kp, kd) == (pytest.approx(20.0), pytest.approx(3.0))


@pytest.mark.parametrize(
    "kwargs,field",
    [
        ({"rule_base": "afstik9"}, "rule_base"),
        ({"kp_range": (10, 1)}, "kp_range"),
        ({"kd_range": (0, 1)}, "kd_range"),
        ({"input_range": -1}, "input_range"),
        ({"tnorm": "max"}, "tnorm"),
        ({"kd_mode": "fast"}, "kd_mode"),
    ],
)
def test_bad_options(kwargs, field):
    with pytest.raises(InputError, match=field):
        FuzzySupervisor(**kwargs)
