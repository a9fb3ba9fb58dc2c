"""Orientation profiles: quaternion waypoints (C2 tangent-space spline) and the path tangent."""

from __future__ import annotations

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")
pytest.importorskip("scipy")

from afstik.errors import InputError  # noqa: E402
from afstik.paths.orientation import (  # noqa: E402
    PosePath,
    SplineOrientation,
    TangentOrientation,
    quaternion_rotations,
)
from afstik.paths.spatial import Line3D, Waypoints, make_path3d, plane_rotation  # noqa: E402


def _vee(W):
    return np.stack([W[..., 2, 1], W[..., 0, 2], W[..., 1, 0]], axis=-1)


def _rates_fd(prof, t, h=1e-6):
    """World angular velocity from dR/dt R^T and its rate, by central differences."""
    R = prof.evaluate(t)[0]
    Rp, wp, _ = prof.evaluate(t + h)
    Rm, wm, _ = prof.evaluate(t - h)
    w = _vee(np.einsum("nij,nkj->nik", (Rp - Rm) / (2 * h), R))
    return w, (wp - wm) / (2 * h)


def _quats(seed, n, spread=0.7):
    rng = np.random.default_rng(seed)
    qs = []
    for _ in range(n):
        c = pin.Quaternion(pin.exp3(spread * rng.normal(size=3))).coeffs()  # x, y, z, w
        q = np.r_[c[3], c[:3]]
        if qs and q @ qs[-1] < 0:
            q = -q
        qs.append(q)
    return np.array(qs)


def test_quaternions_match_pinocchio():
    qs = _quats(1, 6)
    R = quaternion_rotations(qs)
    for q, Rk in zip(qs, R, strict=True):
        ref = pin.Quaternion(q[0], q[1], q[2], q[3]).toRotationMatrix()  # (w, x, y, z)
        np.testing.assert_allclose(Rk, ref, atol=1e-14)


def test_spline_passes_through_waypoints_and_is_c2():
    times = np.array([0.0, 1.0, 2.5, 3.0, 5.0])
    qs = _quats(2, 5, spread=0.4)
    prof = SplineOrientation(times, qs)
    R, w, dw = prof.evaluate(times)
    np.testing.assert_allclose(R, quaternion_rotations(qs), atol=1e-12)
    np.testing.assert_allclose(w[[0, -1]], 0.0, atol=1e-12)  # clamped: at rest at both ends
    # w and dw/dt against finite differences (away from the knots, where d^3/dt^3 jumps).
    t = np.linspace(0.05, 4.95, 23)
    t = t[np.min(np.abs(t[:, None] - times[None, :]), axis=1) > 1e-3]
    _, w, dw = prof.evaluate(t)
    w_fd, dw_fd = _rates_fd(prof, t)
    np.testing.assert_allclose(w, w_fd, atol=1e-8)
    np.testing.assert_allclose(dw, dw_fd, atol=1e-6)
    # Continuous angular velocity and acceleration across each inner knot.
    eps = 1e-9
    _, wl, dwl = prof.evaluate(times[1:-1] - eps)
    _, wr, dwr = prof.evaluate(times[1:-1] + eps)
    np.testing.assert_allclose(wl, wr, atol=1e-7)
    np.testing.assert_allclose(dwl, dwr, atol=1e-6)
    # Held at rest outside [t_0, t_K].
    R2, w2, dw2 = prof.evaluate(np.array([-1.0, 7.0]))
    np.testing.assert_allclose(R2, quaternion_rotations(qs)[[0, -1]])
    assert not w2.any() and not dw2.any()


def test_ninety_degree_turn():
    qs = [[1, 0, 0, 0], [np.cos(np.pi / 4), 0, np.sin(np.pi / 4), 0]]
    prof = SplineOrientation([0.0, 5.0], qs)
    R, w, _ = prof.evaluate(np.linspace(0, 5, 101))
    ang = np.array([np.linalg.norm(pin.log3(Rk)) for Rk in R])
    np.testing.assert_allclose(ang[[0, 50, 100]], [0, np.pi / 4, np.pi / 2], atol=1e-12)
    assert np.all(np.diff(ang) >= 0)
    np.testing.assert_allclose(w[:, [0, 2]], 0.0, atol=1e-14)  # about y only


@pytest.mark.parametrize(
    "qs, match",
    [
        ([[1, 0, 0, 0], [0.9, 0, 0, 0.1]], r"row 2.*unit quaternion.*norm is 0\.9055"),
        ([[1, 0, 0, 0], [-0.99, 0, 0, -np.sqrt(1 - 0.99**2)]], r"row 2.*sign flip"),
        ([[1, 0, 0, 0], [0, 0, 0, 1]], r"row 2.*within 162 degrees"),
    ],
)
def test_bad_quaternions_are_refused(qs, match):
    with pytest.raises(InputError, match=match):
        SplineOrientation([0.0, 1.0], qs)


def _csv(tmp_path, text):
    p = tmp_path / "w.csv"
    p.write_text(text)
    return p


def test_waypoint_csv_with_orientation(tmp_path):
    c, s = np.cos(np.pi / 8), np.sin(np.pi / 8)
    p = _csv(tmp_path, f"t,x,y,z,qw,qx,qy,qz\n0,0.4,0,0.4,1,0,0,0\n2,0.4,0.1,0.4,{c},0,0,{s}\n")
    wp = Waypoints.from_csv(p)
    np.testing.assert_allclose(wp.quaternions, [[1, 0, 0, 0], [c, 0, 0, s]])
    np.testing.assert_allclose(wp.evaluate(np.array([2.0]))[0], [[0.4, 0.1, 0.4]], atol=1e-15)
    assert Waypoints.from_csv(_csv(tmp_path, "t,x,y,z\n0,0,0,0\n1,0,0,1\n")).quaternions is None


@pytest.mark.parametrize(
    "text, match",
    [
        ("t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n1,0,0,0,1.1,0,0,0\n", r"row 3: .*norm is 1\.1"),
        (
            "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n1,0,0,0,0.8,0,0.6,0\n2,0,0,0,-0.8,0,-0.6,0\n",
            r"row 4: .*sign flip",
        ),
        ("t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n0,0,0,0,1,0,0,0\n", r"time \(row 3\).*greater"),
        ("t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n1,0,0,0,1,0,0\n", r"8 numbers"),
        ("t,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n1,0,0,0,0,0,0,1\n", r"header.*qw,qx,qy,qz"),
    ],
)
def test_bad_waypoint_files(tmp_path, text, match):
    with pytest.raises(InputError, match=match) as info:
        Waypoints.from_csv(_csv(tmp_path, text))
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("name", ["circle", "figure-eight", "butterfly"])
def test_tangent_orientation(name):
    rpy = (0.3, -1.0, 0.2)
    P = plane_rotation(rpy)
    path = make_path3d(name, (0.4, 0.0, 0.4), rpy=rpy, period=10.0)
    prof = TangentOrientation(path, P)
    t = np.linspace(0.01, 9.9, 31)
    R, w, dw = prof.evaluate(t)
    _, v, _ = path.evaluate(t)
    x_axis = v / np.linalg.norm(v, axis=1)[:, None]
    np.testing.assert_allclose(R[:, :, 0], x_axis, atol=1e-12)
    np.testing.assert_allclose(R[:, :, 2], np.broadcast_to(P[:, 2], (t.size, 3)), atol=1e-12)
    RtR = np.einsum("nji,njk->nik", R, R)
    np.testing.assert_allclose(RtR, np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    w_fd, dw_fd = _rates_fd(prof, t)
    scale = 1 + np.abs(dw).max()
    np.testing.assert_allclose(w, w_fd, atol=1e-7 * scale)
    np.testing.assert_allclose(dw, dw_fd, atol=1e-5 * scale)


def test_tangent_circle_turns_uniformly():
    path = make_path3d("circle", (0.4, 0.0, 0.4), period=5.0)
    prof = TangentOrientation(path, plane_rotation((0.0, -np.pi / 2, 0.0)))
    _, w, dw = prof.evaluate(np.linspace(0, 5, 11))
    n = plane_rotation((0.0, -np.pi / 2, 0.0))[:, 2]
    np.testing.assert_allclose(w, np.outer(np.full(11, 2 * np.pi / 5), n), atol=1e-12)
    np.testing.assert_allclose(dw, 0.0, atol=1e-6)  # central-difference jerk


def test_tangent_line_keeps_its_direction_and_stops_are_refused():
    P = plane_rotation((0.0, -np.pi / 2, 0.0))
    line = Line3D((0.4, 0.0, 0.4), (0.4, 0.2, 0.4), 4.0)
    R, w, dw = TangentOrientation(line, P, straight=np.subtract(line.b, line.a)).evaluate(
        np.linspace(0, 4, 9)
    )
    np.testing.assert_allclose(R[:, :, 0], np.broadcast_to([0, 1.0, 0], (9, 3)), atol=1e-15)
    assert not w.any() and not dw.any()
    with pytest.raises(InputError, match="stops at t = 0 s"):
        TangentOrientation(line, P).evaluate(np.linspace(0, 4, 9))


def test_pose_path_coordinates():
    R_ref = pin.exp3(np.array([0.0, np.pi * 0.9, 0.0]))
    qs = _quats(5, 3, spread=0.4)
    wp = Waypoints([0.0, 1.0, 2.0], [[0.4, 0, 0.4], [0.4, 0.05, 0.4], [0.4, 0.1, 0.45]])
    prof = SplineOrientation(wp.times, qs)
    path = PosePath(wp, prof, R_ref)
    t = np.linspace(0, 2, 9)
    x, v, a = path.evaluate(t)
    assert x.shape == v.shape == a.shape == (9, 6)
    R, w, dw = prof.evaluate(t)
    for k in range(9):
        np.testing.assert_allclose(pin.exp3(x[k, 3:]) @ R_ref, R[k], atol=1e-12)
    np.testing.assert_allclose(v[:, 3:], w)
    np.testing.assert_allclose(a[:, 3:], dw)


def test_docstring_examples():
    import doctest
    import importlib

    failures, _ = doctest.testmod(
        importlib.import_module("afstik.paths.orientation"),
        optionflags=doctest.NORMALIZE_WHITESPACE,
    )
    assert failures == 0


def test_shipped_waypoint_files_are_valid():
    """docs/data's 90-degree files: unit quaternions, a 90-degree turn, starting at the tool."""
    from pathlib import Path

    from afstik.kinematics.urdf import load_robot

    data = Path(__file__).resolve().parents[2] / "docs" / "data"
    for robot_name, name, t_end in (
        ("ur5", "ur5_turn90.csv", 5.0),
        ("panda", "panda_turn90.csv", 5.0),
        ("ur5", "ur5_turn90_fast.csv", 1.0),
    ):
        wp = Waypoints.from_csv(data / name)
        R = quaternion_rotations(wp.quaternions)
        robot = load_robot(robot_name, task="pose")
        p0, R0 = robot.placement(robot.q_ref)
        np.testing.assert_allclose(wp.points[0], p0, atol=1e-6)
        np.testing.assert_allclose(R[0], R0, atol=1e-8)
        assert wp.times[-1] == t_end
        assert np.isclose(np.linalg.norm(pin.log3(R[-1] @ R[0].T)), np.pi / 2, atol=1e-8)


def test_tangent_pose_path_for_robot():
    """path_for_robot(..., orientation="tangent") on a pose task: x along the velocity."""
    from afstik.kinematics.urdf import load_robot
    from afstik.paths.spatial import path_for_robot

    ur5 = load_robot("ur5", task="pose")
    rpy = (np.pi, 0.0, 0.0)
    path = path_for_robot(ur5, ur5.q_ref, "circle", orientation="tangent", rpy=rpy, period=5.0)
    t = np.linspace(0, 5, 7)
    x, v, _ = path.evaluate(t)
    for k in range(t.size):
        R = ur5.rotation(x[k, 3:])
        np.testing.assert_allclose(R[:, 0], v[k, :3] / np.linalg.norm(v[k, :3]), atol=1e-12)
        np.testing.assert_allclose(R[:, 2], [0.0, 0.0, -1.0], atol=1e-12)
    w_expected = np.outer(np.full(7, -2 * np.pi / 5), [0, 0, 1.0])
    np.testing.assert_allclose(v[:, 3:], w_expected, atol=1e-12)
    pos = load_robot("ur5", task="position")
    with pytest.raises(InputError, match="task without rx, ry, rz"):
        path_for_robot(pos, pos.q_ref, "circle", orientation="tangent")
    with pytest.raises(InputError, match="orientation"):
        path_for_robot(ur5, ur5.q_ref, "circle", orientation="sideways")
