"""The compiled URDF step (afstik.fast.urdf_step) against the readable path, to 1e-9."""

from __future__ import annotations

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")
pytest.importorskip("scipy")

import afstik  # noqa: E402
from afstik.controllers import METHODS, make_controller  # noqa: E402
from afstik.controllers.nullspace import JointCentring, NullSpaceTask, make_secondary  # noqa: E402
from afstik.errors import InputError  # noqa: E402
from afstik.fast import choose_backend, unsupported_reason  # noqa: E402
from afstik.fast.urdf_step import exp3, log3  # noqa: E402
from afstik.fuzzy.spec import example_spec, paper_spec  # noqa: E402
from afstik.fuzzy.supervisor import FuzzySupervisor  # noqa: E402
from afstik.kinematics.urdf import load_robot, with_tool_offset  # noqa: E402
from afstik.paths.spatial import path_for_robot  # noqa: E402
from afstik.sim.actuators import ActuatorLimits  # noqa: E402
from afstik.sim.limits import JointLimits  # noqa: E402
from afstik.sim.uncertainty import PerturbedJacobian  # noqa: E402

FIELDS = ("t", "q", "qd", "x_d", "x", "e", "e_dot", "kp", "kd", "damping")
TOL = 1e-9


@pytest.fixture(scope="module")
def robots():
    # Pose tasks with both orientation errors: the exact SO(3) rates (the default)
    # and the approximation w_d - w.
    return {
        ("panda", "position"): load_robot("panda", task="position"),
        ("panda", "pose"): load_robot("panda", task="pose"),
        ("ur5", "pose"): load_robot("ur5", task="pose"),
        ("panda", "pose-approx"): load_robot("panda", task="pose", orientation_error="approx"),
        ("ur5", "pose-approx"): load_robot("ur5", task="pose", orientation_error="approx"),
    }


KEYS = [("panda", "position"), ("panda", "pose"), ("ur5", "pose"), ("panda", "pose-approx"),
        ("ur5", "pose-approx")]  # fmt: skip


def assert_same(fast, slow, tol=TOL, rate_tol=None):
    assert fast.meta["backend"] == "fast" and slow.meta["backend"] == "python"
    assert fast.status == slow.status
    assert fast.reason == slow.reason
    for f in FIELDS:
        a, b = getattr(fast, f), getattr(slow, f)
        assert a.shape == b.shape, f
        scale = max(1.0, float(np.nanmax(np.abs(b)))) if f in ("kp", "kd") else 1.0
        atol = rate_tol if rate_tol is not None and f in ("qd", "e_dot") else tol * scale
        np.testing.assert_allclose(a, b, rtol=0, atol=atol, err_msg=f)
    vtol = max(tol, rate_tol or 0.0)  # clamp values include velocities
    _assert_same_report(fast.joint_limits, slow.joint_limits, vtol)
    if slow.clamps is not None:
        np.testing.assert_array_equal(fast.clamps[:, :3], slow.clamps[:, :3])
        np.testing.assert_allclose(fast.clamps[:, 3:], slow.clamps[:, 3:], rtol=0, atol=vtol)


def _assert_same_report(a, b, tol):
    """Joint-limit reports: counts, names and kinds equal, values to ``tol``."""
    if isinstance(b, dict):
        assert a.keys() == b.keys()
        for key in b:
            _assert_same_report(a[key], b[key], tol)
    elif isinstance(b, list):
        assert len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            _assert_same_report(x, y, tol)
    elif isinstance(b, float):
        assert abs(a - b) <= tol, (a, b)
    else:
        assert a == b


def both(make_ctrl, traj, q0, limits=None, **kw):
    out = []
    for backend in ("fast", "python"):
        lim = None if limits is None else limits()
        out.append(afstik.simulate(make_ctrl(), traj, q0, backend=backend, limits=lim, **kw))
    return out


@pytest.mark.parametrize("key", KEYS)
@pytest.mark.parametrize("method", METHODS)
def test_same_as_readable(robots, key, method):
    """Every method on the Panda (position, pose) and the UR5 (pose), limits enforced.

    The pose paths turn the frame (an orientation-varying path) and start 0.02 rad
    off, so that the orientation error and its exact SO(3) terms are exercised.
    """
    robot = robots[key]
    q0 = robot.q_ref.copy()
    pose = key[1] != "position"
    traj = path_for_robot(robot, q0, "figure-eight", orientation="tangent" if pose else "fixed")
    if pose:
        q0 = q0 + 0.02
    rate_tol = None
    if method == "csosm-aik":
        # sign(sigma) at sigma = 0 exactly (the path starts at the frame) would
        # amplify a last-bit difference to Ki dt: start 1 mrad off, and compare
        # the rates as tests/fast/test_fast.py does for CSOSM-AIK (its sqrt|sigma| term
        # is not Lipschitz at 0).
        q0 = q0 + 1e-3
        # Where sigma passes within a last bit of 0, the two paths can flip its
        # sign one sample apart: from then on the rates differ by about
        # k1 sqrt|sigma| dt through J^-1, and the positions by up to the rate
        # difference x the time left. Measured on the UR5's pose task with the
        # approximate orientation error (numba 0.68, pin 4.1): sigma_y within
        # 1e-6 of 0 at 0.31 s, qd within 3.7e-5 after it, q within 3.8e-7; until
        # then every field within 1e-13.
        rate_tol = 1e-4
    tol, duration = TOL, 0.4
    if method == "csosm-aik":
        tol = rate_tol * duration
    fast, slow = both(
        lambda: make_controller(method, robot), traj, q0,
        limits=lambda: JointLimits.from_robot(robot, "enforce"), duration=duration,
    )  # fmt: skip
    assert_same(fast, slow, tol=tol, rate_tol=rate_tol)


@pytest.mark.parametrize("inverse", ["dls", "exact"])
def test_inverses_and_critical_mode(robots, inverse):
    robot = robots[("ur5", "pose")]
    traj = path_for_robot(robot, robot.q_ref, "circle")
    fast, slow = both(
        lambda: make_controller("afstik", robot, inverse, tnorm="min", kd_mode="critical"),
        traj, robot.q_ref + 0.01, duration=0.3,
    )  # fmt: skip
    assert_same(fast, slow)


@pytest.mark.parametrize(
    "spec",
    [
        example_spec(),
        example_spec().replace(output="increment", k0=(100.0, 20.0), tnorm="product"),
        paper_spec("rrbsi-afstik", e_range=0.002, e_dot_range=0.03, output="increment"),
        paper_spec("rrbsi-afstik", tau_in=0.004, tau_gain=0.01),
        example_spec().replace(tau_in=0.01),
    ],
    ids=[
        "custom",
        "custom-increment-product",
        "rrbsi-increment",
        "rrbsi-filtered",
        "custom-input-filter",
    ],
)
def test_custom_supervisors_run_compiled(robots, spec):
    """Any supervisor spec (here 2 inputs with their own set counts, separate Kp/Kd centres)."""
    robot = robots[("panda", "pose")]
    traj = path_for_robot(robot, robot.q_ref, "figure-eight", orientation="tangent")
    ctrl = lambda: make_controller("afstik", robot, supervisor=spec)  # noqa: E731
    assert choose_backend("auto", ctrl()) == "fast"
    fast, slow = both(ctrl, traj, robot.q_ref + 0.02, duration=0.3)
    assert_same(fast, slow)
    assert np.ptp(slow.kp) > 0  # the gains do vary


def test_damping_active_near_a_singularity():
    """UR5 near its wrist singularity (q5 small): sigma_min < eps, the variable damping acts."""
    robot = load_robot("ur5", task="pose", orientation_error="approx")
    q0 = np.array([0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, 0.02, 0.0])
    traj = path_for_robot(robot, q0, "line", size=0.02)
    fast, slow = both(lambda: make_controller("rrbsi-afstik", robot), traj, q0, duration=0.3)
    assert slow.damping.max() > 0
    assert_same(fast, slow)


@pytest.mark.parametrize("secondary", ["centring", "limits"])
def test_null_space_tasks(robots, secondary):
    robot = robots[("panda", "position")]
    q0 = robot.q_ref.copy()
    q0[3] = robot.lower[3] + 0.05  # inside the limit-avoidance margin
    traj = path_for_robot(robot, q0, "figure-eight")

    def ctrl():
        c = make_controller("cik", robot)
        c.secondary = make_secondary(secondary, robot)
        return c

    handling = "avoid" if secondary == "limits" else "off"
    fast, slow = both(ctrl, traj, q0, limits=lambda: JointLimits.from_robot(robot, handling),
                      duration=0.4)  # fmt: skip
    assert_same(fast, slow)


def test_enforced_limits_record_the_same_clamps(robots):
    """Joint 4 driven into its limit and joint 1 past its speed limit: identical clamps."""
    robot = robots[("panda", "position")]
    q0 = robot.q_ref.copy()
    q0[3] = robot.upper[3] - 0.01
    qd0 = np.zeros(robot.n_joints)
    qd0[3] = 1.0
    qd0[0] = robot.velocity_limit[0] + 0.5
    traj = path_for_robot(robot, q0, "figure-eight")
    fast, slow = both(lambda: make_controller("rrbsi-afstik", robot), traj, q0,
                      limits=lambda: JointLimits.from_robot(robot, "enforce"), qd0=qd0,
                      duration=0.3)  # fmt: skip
    assert slow.joint_limits["clamps"] > 0
    assert set(slow.joint_limits["clamps_by_kind"]) >= {"upper", "velocity"}
    assert slow.joint_limits["clamps_by_kind"]["velocity"] > 0
    assert_same(fast, slow)


def test_unknown_tool_noise_and_perturbed_jacobian(robots):
    robot = robots[("panda", "pose")]
    plant = with_tool_offset(robot, [0.0, 0.0, 0.03])
    traj = path_for_robot(plant, robot.q_ref, "figure-eight")
    N = 301
    noise = 1e-5 * np.random.default_rng(3).standard_normal((N, robot.n_axes))
    fast, slow = both(lambda: make_controller("afstik", robot), traj, robot.q_ref,
                      plant=plant, noise=noise, duration=0.3)  # fmt: skip
    assert_same(fast, slow)
    scale = 1 + 0.05 * np.random.default_rng(4).standard_normal((robot.n_axes, robot.n_joints))
    model = PerturbedJacobian(robot, scale)
    fast, slow = both(lambda: make_controller("cik", model), traj, robot.q_ref, duration=0.3)
    assert_same(fast, slow)


def test_subset_task_and_intermediate_frame():
    """Axes x, y, z, rz (rotation as a plain difference) on a frame mid-chain."""
    robot = load_robot("panda", frame="panda_link6", task="x,y,z,rz")
    traj = path_for_robot(robot, robot.q_ref, "circle", size=0.03)
    fast, slow = both(lambda: make_controller("rrb-afstik", robot), traj, robot.q_ref + 0.02,
                      duration=0.3)  # fmt: skip
    assert_same(fast, slow)


def test_divergence_is_reported_the_same(robots):
    robot = robots[("ur5", "pose")]
    traj = path_for_robot(robot, robot.q_ref, "figure-eight")
    fast, slow = both(lambda: make_controller("cik", robot), traj, robot.q_ref + 0.05,
                      duration=0.3, error_bound=0.04)  # fmt: skip
    assert slow.status == "diverged" and "exceeds the error bound" in slow.reason
    assert_same(fast, slow)


def test_so3_helpers_match_pinocchio():
    rng = np.random.default_rng(5)
    R, out = np.zeros((3, 3)), np.zeros(3)
    for scale in (1e-12, 1e-6, 0.3, 2.0, np.pi - 1e-3, np.pi - 1e-7):
        for _ in range(20):
            axis = rng.standard_normal(3)
            r = scale * axis / np.linalg.norm(axis)
            exp3(r, R)
            np.testing.assert_allclose(R, pin.exp3(r), rtol=0, atol=1e-15)
            log3(pin.exp3(r), out, 0)
            ref = pin.log3(pin.exp3(r))
            tol = 1e-7 if scale > np.pi - 1e-6 else 1e-12  # the log map is ill-posed at pi
            np.testing.assert_allclose(out, ref, rtol=0, atol=tol)


def test_dispatch_says_what_stays_readable(robots):
    robot = robots[("panda", "position")]
    ctrl = make_controller("rrbsi-afstik", robot)
    limits = JointLimits.from_robot(robot)
    assert unsupported_reason(ctrl, None, limits) == ""
    assert choose_backend("auto", ctrl, None, limits) == "fast"
    # a custom supervisor or null-space task has no compiled form: auto says python
    sub = type("MySupervisor", (FuzzySupervisor,), {})()
    custom = make_controller("rrbsi-afstik", robot)
    custom.supervisor = sub
    assert "FuzzySupervisor subclasses" in unsupported_reason(custom)
    sec = make_controller("cik", robot)
    sec.secondary = type("Mine", (NullSpaceTask,), {})(1.0, 1.0)
    assert "null-space task Mine" in unsupported_reason(sec)
    with pytest.raises(InputError, match="null-space task Mine"):
        choose_backend("fast", sec)
    other = load_robot("ur5", task="position")
    assert "differ in joints" in unsupported_reason(ctrl, other)
    res = afstik.simulate(custom, path_for_robot(robot, robot.q_ref), robot.q_ref, duration=0.01)
    assert res.meta["backend"] == "python"
    # joint centring runs compiled
    ctrl.secondary = JointCentring(robot.lower, robot.upper)
    assert unsupported_reason(ctrl) == ""
    # both orientation errors run compiled
    assert unsupported_reason(make_controller("cik", robots[("ur5", "pose")])) == ""
    assert unsupported_reason(make_controller("cik", load_robot("ur5", task="x,y,z,rz"))) == ""
    # actuator limits and measurement delay run compiled
    assert unsupported_reason(ctrl, plant_limits=True) == ""
    act = ActuatorLimits.from_values(qd_max=10.0, qdd_max=1e4, n_joints=robot.n_joints)
    path = path_for_robot(robot, robot.q_ref)
    res = afstik.simulate(ctrl, path, robot.q_ref, duration=0.01, actuators=act, delay_steps=2)
    assert res.meta["backend"] == "fast"


def test_cli_backend_flag_reaches_urdf_runs(tmp_path, capsys):
    import json

    from afstik.cli import main

    for backend in ("python", "fast"):
        out = tmp_path / backend
        args = ["run", "--robot", "panda", "--duration", "0.02", "--backend", backend]
        assert main([*args, "--out", str(out)]) == 0
        assert json.loads((out / "metrics.json").read_text())["settings"]["backend"] == backend
    rc = main(["run", "--robot", "panda", "--duration", "0.02", "--backend", "fast",
               "--qd-max", "1", "--delay-steps", "2", "--out", str(tmp_path / "x")])  # fmt: skip
    assert rc == 0
    settings = json.loads((tmp_path / "x" / "metrics.json").read_text())["settings"]
    assert settings["backend"] == "fast"


def test_exact_so3_terms_match_the_readable_module():
    """so3_exact (closed form; series below 1e-2 rad) against afstik.kinematics.so3."""
    from numba import njit

    from afstik.fast.urdf_step import so3_exact
    from afstik.kinematics.so3 import exact_error_terms

    @njit
    def call(E, e, w_d, dw_d, w, ed, G, c, V):
        so3_exact(E, e, w_d, dw_d, w, G, c, V)
        ed[:] = V[2]

    rng = np.random.default_rng(6)
    for th in (1e-9, 1e-5, 5e-3, 1.5e-2, 0.3, 1.0, 2.5):
        for _ in range(10):
            axis = rng.standard_normal(3)
            R = pin.exp3(rng.standard_normal(3))
            R_d = pin.exp3(th * axis / np.linalg.norm(axis)) @ R
            w_d, dw_d, w = rng.standard_normal((3, 3))
            e_ref, ed_ref, G_ref, c_ref = exact_error_terms(R_d, R, w_d, dw_d, w)
            E = R_d @ R.T
            ed, G, c = np.zeros(3), np.zeros((3, 3)), np.zeros(3)
            call(E, pin.log3(E), w_d, dw_d, w, ed, G, c, np.zeros((6, 3)))
            # Pinocchio's Hlog3 (used by so3.py from 1e-2 rad) is good to ~1e-10 there
            for got, ref in ((ed, ed_ref), (G, G_ref), (c, c_ref)):
                np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9)


# -- actuator limits and measurement delay ---------------------------------------------------
def both_limited(make_ctrl, traj, q0, act, delay, limits=None, **kw):
    """`both` with fresh ``ActuatorLimits(*act)`` (or none) and ``delay`` samples of delay;
    returns ``(fast, slow, fast's actuators, slow's actuators)``."""
    out, acts = [], []
    for backend in ("fast", "python"):
        a = None if act is None else ActuatorLimits(np.full(len(q0), act[0]),
                                                    np.full(len(q0), act[1]))  # fmt: skip
        lim = None if limits is None else limits()
        out.append(afstik.simulate(make_ctrl(), traj, q0, backend=backend, limits=lim,
                                   actuators=a, delay_steps=delay, **kw))  # fmt: skip
        acts.append(a)
    return (*out, *acts)


def assert_same_limited(fast, slow, af, as_, **kw):
    assert_same(fast, slow, **kw)
    assert fast.actuators == slow.actuators
    if as_ is not None:
        np.testing.assert_array_equal(af.qd_saturations, as_.qd_saturations)
        np.testing.assert_array_equal(af.qdd_saturations, as_.qdd_saturations)


#: |qd| <= 0.1 rad/s, |qdd| <= 20 rad/s^2: both limits act on several joints of the Panda.
SATURATING = (0.1, 20.0)


@pytest.mark.parametrize(
    "key, method, act, delay",
    [
        (("panda", "position"), "cik", SATURATING, 0),
        (("panda", "position"), "rrbsi-afstik", SATURATING, 0),
        (("panda", "position"), "cik", None, 3),
        # (a delay of 5 samples here makes the loop ring: the two paths' last-bit
        # differences grow to 3e-12 rad in q, and the supervisor's steep Kp to 4e-6)
        (("panda", "pose"), "rrbsi-afstik", None, 3),
        (("panda", "position"), "rrbsi-afstik", SATURATING, 4),
        (("ur5", "pose"), "cik", SATURATING, 2),
    ],
)
def test_actuator_limits_and_delay_equal_readable(robots, key, method, act, delay):
    """The kinematic plant: the held true state saturated, the controller on the delayed one."""
    robot = robots[key]
    traj = path_for_robot(robot, robot.q_ref, "figure-eight")
    fast, slow, af, as_ = both_limited(
        lambda: make_controller(method, robot), traj, robot.q_ref, act, delay,
        limits=lambda: JointLimits.from_robot(robot, "enforce"), duration=0.4,
    )  # fmt: skip
    assert_same_limited(fast, slow, af, as_)
    if act is not None:  # both limits were exercised
        assert as_.qd_saturations.sum() > 0 and as_.qdd_saturations.sum() > 0
        assert np.abs(fast.qd).max() <= act[0]
    if delay:  # the controller saw an older state
        np.testing.assert_allclose(fast.x[delay + 3], robot.fk(fast.q[3]), rtol=0, atol=1e-12)


def test_delay_limits_clamps_noise_and_another_robot_equal_readable(robots):
    """A tool offset measured under noise, enforced joint limits that clamp, saturation, delay."""
    robot = robots[("panda", "position")]
    plant = with_tool_offset(robot, [0.0, 0.0, 0.03])
    q0 = robot.q_ref.copy()
    q0[3] = robot.upper[3] - 0.01
    qd0 = np.zeros(robot.n_joints)
    qd0[3] = SATURATING[0]  # towards the limit at the velocity limit
    traj = path_for_robot(plant, q0, "figure-eight")
    noise = 1e-5 * np.random.default_rng(6).standard_normal((301, robot.n_axes))
    fast, slow, af, as_ = both_limited(
        lambda: make_controller("rrbsi-afstik", robot), traj, q0, SATURATING, 3,
        limits=lambda: JointLimits.from_robot(robot, "enforce"), plant=plant, noise=noise,
        qd0=qd0, duration=0.3,
    )  # fmt: skip
    assert_same_limited(fast, slow, af, as_)
    assert slow.joint_limits["clamps"] > 0
    np.testing.assert_allclose(fast.e_true, slow.e_true, rtol=0, atol=TOL)


def test_divergence_under_delay_is_reported_the_same(robots):
    robot = robots[("ur5", "pose")]
    traj = path_for_robot(robot, robot.q_ref, "figure-eight")
    fast, slow, af, as_ = both_limited(lambda: make_controller("cik", robot), traj,
                                       robot.q_ref + 0.05, SATURATING, 4, duration=0.3,
                                       error_bound=0.04)  # fmt: skip
    assert slow.status == "diverged"
    assert_same_limited(fast, slow, af, as_)


def test_constrained_step_with_actuator_limits_and_delay_equals_readable(robots):
    pytest.importorskip("daqp")
    robot = robots[("panda", "position")]
    traj = path_for_robot(robot, robot.q_ref, "figure-eight")
    fast, slow, af, as_ = both_limited(lambda: make_controller("cik", robot, inverse="qp"), traj,
                                       robot.q_ref, SATURATING, 2, duration=0.3)  # fmt: skip
    assert_same_limited(fast, slow, af, as_)
    for k in ("steps", "held_steps", "active_steps", "solver_failures"):
        assert fast.constraints[k] == slow.constraints[k], k


@pytest.mark.parametrize("name", ["train", "test", "ood"])
def test_every_panda_kinematic_scenario_is_compiled(name):
    """Every tuning scenario of the Panda on the kinematic plant, built as the tuning
    objective builds it, has a compiled loop (saturation and delay classes included)."""
    from afstik.spec.build import build_run
    from afstik.tuning.scenarios import scenario_set

    limited = 0
    for s in scenario_set(name, "panda"):
        b = build_run(s.scenario)
        why = unsupported_reason(b.controller, b.plant, b.limits, b.plant_limited)
        assert why == "", f"{s.name}: {why}"
        limited += b.plant_limited
    assert limited > 0
