"""3-D paths: placement in a plane, analytic derivatives, splines through waypoints."""

from __future__ import annotations

import numpy as np
import pytest

from afstik.errors import InputError
from afstik.paths.planar import Butterfly, FigureEight
from afstik.paths.spatial import (
    PATHS3D,
    ConstantOrientation,
    Line3D,
    PlacedPath,
    SelectAxes,
    make_path3d,
    plane_rotation,
)

START = np.array([0.3, 0.0, 0.5])


def _fd_check(traj, t_end, n=20001, tol_v=1e-6, tol_a=1e-5):
    t = np.linspace(0.0, t_end, n)
    x, v, a = traj.evaluate(t)
    h = t[1] - t[0]
    np.testing.assert_allclose(np.gradient(x, h, axis=0)[2:-2], v[2:-2], atol=tol_v)
    np.testing.assert_allclose(np.gradient(v, h, axis=0)[2:-2], a[2:-2], atol=tol_a)
    return x, v, a


@pytest.mark.parametrize("name", [n for n in PATHS3D if n != "waypoints"])
def test_named_paths_start_at_the_frame_and_have_consistent_derivatives(name):
    traj = make_path3d(name, START)
    fast = name == "butterfly"  # cos(4t) terms: larger finite-difference error
    x, _, _ = _fd_check(traj, traj.period, 40001, 3e-5 if fast else 1e-6, 3e-4 if fast else 1e-5)
    np.testing.assert_allclose(x[0], START, atol=1e-12)
    np.testing.assert_allclose(x[-1], START, atol=1e-9)  # closed after one period
    # default plane: vertical, facing the robot along x
    assert np.ptp(x[:, 0]) < 1e-12 and np.ptp(x[:, 1]) > 0.09


def test_plane_rotation_and_origin():
    R = plane_rotation((0.3, -0.4, 1.1))
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.isclose(np.linalg.det(R), 1.0)
    p = PlacedPath(FigureEight(ax=0.1, ay=0.2), origin=(1.0, 2.0, 3.0), rotation=R, scale=0.5)
    x, _, _ = _fd_check(p, 80.0, n=8001, tol_v=1e-5, tol_a=1e-5)
    # every point lies in the plane through the origin with normal R[:, 2]
    np.testing.assert_allclose((x - [1.0, 2.0, 3.0]) @ R[:, 2], 0.0, atol=1e-12)
    # the figure-eight crossing (its centre) maps to the origin
    np.testing.assert_allclose(x[0], [1.0, 2.0, 3.0], atol=1e-12)
    centred = make_path3d("circle", START, origin=(0.4, 0.1, 0.6), size=0.05)
    xc, _, _ = centred.evaluate(np.linspace(0, centred.period, 101))
    np.testing.assert_allclose(np.linalg.norm(xc - [0.4, 0.1, 0.6], axis=1), 0.05, atol=1e-12)


def test_time_scale_and_butterfly_centre():
    slow = PlacedPath(Butterfly(), origin=(0, 0, 0), scale=0.3)
    fast = PlacedPath(Butterfly(), origin=(0, 0, 0), scale=0.3, time_scale=2.0)
    assert fast.period == pytest.approx(slow.period / 2)
    t = np.array([0.7, 1.3])
    xs, vs, as_ = slow.evaluate(2 * t)
    xf, vf, af = fast.evaluate(t)
    np.testing.assert_allclose(xf, xs, atol=1e-14)
    np.testing.assert_allclose(vf, 2 * vs, atol=1e-12)
    np.testing.assert_allclose(af, 4 * as_, atol=1e-12)


def test_line_goes_there_and_back():
    line = Line3D((0, 0, 0), (0.1, 0.2, 0.0), 4.0)
    x, v, _ = line.evaluate(np.array([0.0, 2.0, 4.0]))
    np.testing.assert_allclose(x, [[0, 0, 0], [0.1, 0.2, 0], [0, 0, 0]], atol=1e-12)
    np.testing.assert_allclose(v, 0.0, atol=1e-12)


def test_orientation_and_subsets():
    base = make_path3d("circle", START)
    pose = ConstantOrientation(base, (0.1, -0.2, 0.3))
    x, v, a = pose.evaluate(np.linspace(0, 5, 11))
    assert x.shape == (11, 6) and pose.dim == 6
    np.testing.assert_allclose(x[:, 3:], np.tile([0.1, -0.2, 0.3], (11, 1)))
    np.testing.assert_allclose(v[:, 3:], 0.0)
    np.testing.assert_allclose(a[:, 3:], 0.0)
    sub = SelectAxes(pose, (0, 2, 5))
    xs, _, _ = sub.evaluate(np.linspace(0, 5, 11))
    np.testing.assert_allclose(xs, x[:, [0, 2, 5]])
    assert sub.dim == 3 and sub.name == "circle"


def test_waypoints_spline_from_csv(tmp_path):
    pytest.importorskip("scipy")
    from afstik.paths.spatial import Waypoints

    pts = np.array([[0.3, 0.0, 0.5], [0.35, 0.1, 0.5], [0.3, 0.1, 0.4], [0.3, 0.0, 0.5]])
    times = np.array([0.0, 1.0, 2.5, 4.0])
    path = tmp_path / "wp.csv"
    path.write_text(
        "t,x,y,z\n"
        + "".join(f"{t},{p[0]},{p[1]},{p[2]}\n" for t, p in zip(times, pts, strict=True))
    )
    wp = Waypoints.from_csv(path)
    assert wp.period == 4.0
    x, v, _ = wp.evaluate(times)
    np.testing.assert_allclose(x, pts, atol=1e-12)
    np.testing.assert_allclose(v[[0, -1]], 0.0, atol=1e-12)  # clamped: starts and ends at rest
    _fd_check(wp, 4.0, n=40001, tol_v=1e-6, tol_a=1e-3)
    xa, va, aa = wp.evaluate(np.array([5.0]))  # after the end: at rest on the last point
    np.testing.assert_allclose(xa[0], pts[-1], atol=1e-12)
    assert not va.any() and not aa.any()
    # headerless files work too
    path.write_text("".join(f"{t},{p[0]},{p[1]},{p[2]}\n" for t, p in zip(times, pts, strict=True)))
    assert Waypoints.from_csv(path).period == 4.0


@pytest.mark.parametrize(
    "text",
    [
        "t,x,y,z\n0,0,0,0\n",
        "t,x,y,z\n0,0,0,0\n0,1,1,1\n",
        "a,b,c,d\n0,0,0,0\n1,1,1,1\n",
        "t,x,y,z\n0,0,0,zero\n1,1,1,1\n",
    ],
)
def test_bad_waypoints_are_refused(tmp_path, text):
    pytest.importorskip("scipy")
    from afstik.paths.spatial import Waypoints

    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(InputError):
        Waypoints.from_csv(path)


def test_bad_path_inputs():
    with pytest.raises(InputError):
        make_path3d("spiral", START)
    with pytest.raises(InputError):
        make_path3d("waypoints", START)
    with pytest.raises(InputError):
        make_path3d("circle", START, size=-1.0)
    with pytest.raises(InputError):
        PlacedPath(FigureEight(), rotation=np.ones((3, 3)))
