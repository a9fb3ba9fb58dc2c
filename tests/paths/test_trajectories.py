import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from afstik.errors import InputError, UnreachablePathError
from afstik.kinematics import PlanarArm, planar2, planar3
from afstik.paths.planar import (
    Butterfly,
    ButterflyPrinted,
    Circle,
    FigureEight,
    Rose,
    WithOrientation,
    check_reachable,
    make_trajectory,
)

ALL = [
    FigureEight(),
    Butterfly(),
    ButterflyPrinted(),
    Circle(),
    Rose(),
    Rose(cx=0.8, cy=-0.2, radius=0.3, petals=3, omega=2.1, phase=0.7),
    WithOrientation(Rose(petals=5), phi=0.3),
    WithOrientation(Butterfly(), phi=0.3),
]


@pytest.mark.parametrize("traj", ALL, ids=lambda t: t.name)
def test_derivatives_match_finite_differences(traj):
    t = np.linspace(0.05, 40.0, 397)
    h = 1e-5
    x, v, a = traj.evaluate(t)
    xp, vp, _ = traj.evaluate(t + h)
    xm, vm, _ = traj.evaluate(t - h)
    assert np.allclose(v, (xp - xm) / (2 * h), atol=1e-6)
    assert np.allclose(a, (vp - vm) / (2 * h), atol=1e-5)


def test_figure_eight_passes_through_the_base():
    x, _, _ = FigureEight().evaluate(np.array([0.0, 40.0, 80.0]))
    assert np.allclose(x, 0.0, atol=1e-12)
    assert FigureEight().period == pytest.approx(80.0)


def test_butterfly_is_fay_curve():
    t = np.array([0.0, 1.0])
    x, _, _ = Butterfly().evaluate(t)
    b = np.exp(np.cos(t)) - 2 * np.cos(4 * t) - np.sin(t / 12) ** 5
    assert np.allclose(x[:, 0], 0.1 * np.cos(t) * b + 1)
    assert np.allclose(x[:, 1], 0.2 * np.sin(t) * b + 1)
    assert Butterfly().period == pytest.approx(12 * np.pi)


def test_butterfly_is_periodic():
    x0 = Butterfly().evaluate(np.array([0.0]))[0]
    x1 = Butterfly().evaluate(np.array([12 * np.pi]))[0]
    assert np.allclose(x0, x1, atol=1e-9)


def test_printed_butterfly_differs_only_in_first_term():
    t = np.linspace(0, 10, 50)
    x, _, _ = ButterflyPrinted().evaluate(t)
    e = np.exp(np.cos(t))
    assert np.allclose(x[:, 0] - x[:, 1], 0.1 * np.cos(t) * e - 0.2 * np.sin(t) * e)


def test_paper_paths_are_reachable():
    t = np.arange(0, 80.0, 1e-3)
    check_reachable(planar2(), FigureEight(), t)
    t = np.arange(0, 12 * np.pi, 1e-3)
    check_reachable(planar3(), WithOrientation(Butterfly()), t)


def test_printed_butterfly_is_refused_with_first_point():
    t = np.arange(0, 12 * np.pi, 1e-3)
    with pytest.raises(UnreachablePathError) as info:
        check_reachable(planar3(), WithOrientation(ButterflyPrinted()), t)
    err = info.value
    x, _, _ = WithOrientation(ButterflyPrinted()).evaluate(t)
    ok, _ = planar3().reachable(x)
    first = int(np.argmin(ok))
    assert err.t == pytest.approx(t[first])
    assert np.allclose(err.point, x[first])
    assert "first point outside" in str(err) and "\n" not in str(err)


def test_figure_eight_base_point_unreachable_with_unequal_links():
    with pytest.raises(UnreachablePathError, match="t = 0 s"):
        check_reachable(PlanarArm([1.0, 0.8]), FigureEight(), np.arange(0, 1, 0.01))


def test_dimension_mismatch_is_an_input_error():
    with pytest.raises(InputError, match="trajectory"):
        check_reachable(planar3(), FigureEight(), np.arange(0, 1, 0.1))


def test_make_trajectory():
    assert make_trajectory("butterfly", 3).dim == 3
    with pytest.raises(InputError, match="trajectory"):
        make_trajectory("spiral")
    with pytest.raises(InputError, match="radius"):
        Circle(radius=-1.0)


@settings(max_examples=60, deadline=None)
@given(
    radius=st.floats(0.05, 0.5),
    petals=st.integers(1, 6),
    omega=st.floats(0.1, 5.0),
    phase=st.floats(-np.pi, np.pi),
    t0=st.floats(0.0, 50.0),
)
def test_rose_derivatives_match_finite_differences(radius, petals, omega, phase, t0):
    traj = Rose(cx=1.0, cy=0.5, radius=radius, petals=petals, omega=omega, phase=phase)
    t = t0 + np.linspace(0.0, 2.0, 41)
    h = 1e-5
    x, v, a = traj.evaluate(t)
    xp, vp, _ = traj.evaluate(t + h)
    xm, vm, _ = traj.evaluate(t - h)
    # central differences err by ~ h^2 / 6 times the next derivative, at most
    # r (w (k + 1))^3 for the velocity and r (w (k + 1))^4 for the acceleration
    wk = omega * (petals + 1)
    np.testing.assert_allclose(v, (xp - xm) / (2 * h), rtol=0, atol=1e-8 + 1e-10 * radius * wk**3)
    np.testing.assert_allclose(a, (vp - vm) / (2 * h), rtol=0, atol=1e-8 + 1e-10 * radius * wk**4)


def test_rose_is_closed_after_one_period_with_its_petals():
    for k, lobes in ((2, 4), (3, 3), (4, 8)):
        rose = Rose(petals=k, omega=1.3, phase=0.2)
        x, v, _ = rose.evaluate(np.array([0.0, rose.period]))
        np.testing.assert_allclose(x[0], x[1], atol=1e-12)
        np.testing.assert_allclose(v[0], v[1], atol=1e-12)
        # petals: the tips, local maxima of the distance to the centre, in one period
        t = np.linspace(0.0, rose.period, 4001)[:-1]
        r = np.hypot(*(rose.evaluate(t)[0] - [rose.cx, rose.cy]).T)
        tips = np.sum((r > np.roll(r, 1)) & (r >= np.roll(r, -1)))
        assert tips == lobes
        assert r.max() == pytest.approx(rose.radius, rel=1e-4)


def test_rose_is_refused_with_bad_parameters():
    with pytest.raises(InputError, match="petals"):
        Rose(petals=2.5)
    with pytest.raises(InputError, match="petals"):
        Rose(petals=0)
    with pytest.raises(InputError, match="radius"):
        Rose(radius=0.0)
    assert make_trajectory("rose", 3).dim == 3
    check_reachable(planar2(), Rose(), np.linspace(0.0, 20.0, 201))
