"""The compiled path against the readable one (the oracle), to 1e-9."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import afstik
from afstik.controllers import make_controller
from afstik.controllers.cik import ConventionalCIK
from afstik.errors import InputError
from afstik.fast import choose_backend, kernels
from afstik.fast.pack import pack_controller
from afstik.fuzzy.spec import example_spec, paper_spec
from afstik.fuzzy.supervisor import RULE_BASES, FuzzySupervisor
from afstik.kinematics import PlanarArm
from afstik.sim.metrics import gain_metrics, tracking_metrics
from afstik.sim.uncertainty import Uncertainty
from afstik.studies.experiments import EXPERIMENTS

#: A custom supervisor: non-uniform peaks, two inputs (abs_e, e_dot), min t-norm.
CUSTOM = example_spec()
FIELDS = ("t", "q", "qd", "x_d", "x", "e", "e_dot", "kp", "kd", "damping")
TOL = 1e-9
SRC = Path(__file__).resolve().parents[2] / "src"


#: CSOSM-AIK's K1 |sigma|^(1/2) term is not Lipschitz at sigma = 0: while
#: sigma is driven to zero in finite time, last-bit differences between numpy's
#: BLAS dot products and the kernel's loops grow by orders of magnitude within a
#: few steps (measured: 1e-17 -> 1e-7 in e_dot over 15 steps). The rates are
#: therefore compared to 1e-5; positions, errors and gains stay to 1e-9.
RATE_TOL_CSOSM = 1e-5


def assert_same(fast, slow, tol=TOL, rate_tol=RATE_TOL_CSOSM):
    assert fast.meta["backend"] == "fast" and slow.meta["backend"] == "python"
    assert fast.status == slow.status
    assert fast.reason == slow.reason
    csosm = slow.meta["method"] == "csosm-aik"
    for f in FIELDS:
        a, b = getattr(fast, f), getattr(slow, f)
        assert a.shape == b.shape, f
        # gains are O(1000): compare relative to their scale
        scale = max(1.0, float(np.nanmax(np.abs(b)))) if f in ("kp", "kd") else 1.0
        atol = rate_tol if csosm and f in ("qd", "e_dot") else tol * scale
        np.testing.assert_allclose(a, b, rtol=0, atol=atol, err_msg=f)
    assert (fast.e_true is None) == (slow.e_true is None)
    if slow.e_true is not None:
        np.testing.assert_allclose(fast.e_true, slow.e_true, rtol=0, atol=tol, err_msg="e_true")


def both(ctrl, traj, q0, **kw):
    fast = afstik.simulate(ctrl, traj, q0, backend="fast", **kw)
    slow = afstik.simulate(ctrl, traj, q0, backend="python", **kw)
    return fast, slow


def _uncertain(robot):
    n = EXPERIMENTS[robot].kinematics().n_joints
    return Uncertainty(
        link_errors=tuple([0.02, 0.0, 0.0][:n]),  # equal links: the base stays reachable
        tool_extension=0.02,
        joint_offsets=tuple([0.01, -0.01, 0.005][:n]),
        jacobian_error=0.05,
        noise_std=1e-4,
        seed=3,
    )


CASES = [
    (method, robot, inverse, tnorm, unc)
    for method in afstik.METHODS
    for robot in ("planar2", "planar3")
    for inverse in ("dls", "exact")
    for tnorm in (("product", "min") if method in ("afstik", "rrb-afstik") else ("product",))
    for unc in (False, True)
]


@pytest.mark.parametrize("method,robot,inverse,tnorm,unc", CASES)
def test_same_time_series(method, robot, inverse, tnorm, unc):
    exp = EXPERIMENTS[robot]
    nominal = exp.kinematics()
    kw = {"dt": 1e-3, "duration": 0.4}
    model, plant = nominal, None
    if unc:
        u = _uncertain(robot)
        model, plant = u.model(nominal), u.plant(nominal)
        kw["noise"] = u.noise(401, nominal.n_axes)
        kw["plant"] = plant
    opts = {"tnorm": tnorm} if method.endswith("afstik") else {}
    ctrl = make_controller(method, model, inverse, **opts)
    q0 = np.array(exp.q0)
    if method == "csosm-aik" and robot == "planar3":
        q0[2] += 1e-3  # keep sigma_phi off round-off level: see test_csosm_sign_of_round_off
    assert_same(*both(ctrl, exp.path(), q0, **kw))


def test_csosm_sign_of_round_off():
    """At the paper's planar3 q0, e_phi = e_dot_phi = 0 up to round-off, so CSOSM's
    sign(sigma_phi) is the sign of round-off noise, and ``K1 |sigma|^(1/2)`` is not
    Lipschitz there: a last-bit difference (numpy's BLAS dot vs the kernel's loop)
    flips one sign, which moves qd by ``Ki dt``-sized steps times the small J^-1 terms.
    Both paths are equally valid; they agree to ~1e-5 in qd and ~1e-8 in q."""
    exp = EXPERIMENTS["planar3"]
    ctrl = make_controller("csosm-aik", exp.kinematics())
    fast, slow = both(ctrl, exp.path(), exp.q0, duration=0.4)
    assert np.abs(fast.q - slow.q).max() < 1e-8
    assert np.abs(fast.qd - slow.qd).max() < 1e-4
    assert np.abs(slow.e[:, 2]).max() < 1e-3  # the phi axis only chatters


@pytest.mark.parametrize("method", ["afstik", "rrbsi-afstik"])
def test_critical_kd_and_custom_ranges(method):
    exp = EXPERIMENTS["planar2"]
    ctrl = make_controller(
        method,
        exp.kinematics(),
        kd_mode="critical",
        kp_range=(5.0, 600.0),
        input_range=0.05,
    )
    assert_same(*both(ctrl, exp.path(), exp.q0, duration=0.5))


@pytest.mark.parametrize(
    "spec",
    [
        CUSTOM,
        CUSTOM.replace(output="increment", k0=(100.0, 20.0)),
        CUSTOM.replace(kd_mode="critical", tnorm="product"),
        paper_spec("rrbsi-afstik", e_range=0.002, e_dot_range=0.03, output="increment"),
    ],
    ids=["custom", "custom-increment", "custom-critical", "rrbsi-increment"],
)
@pytest.mark.parametrize("robot", ["planar2", "planar3"])
def test_custom_supervisors_run_compiled(spec, robot):
    exp = EXPERIMENTS[robot]
    ctrl = make_controller("afstik", exp.kinematics(), supervisor=spec)
    assert choose_backend("auto", ctrl) == "fast"
    assert_same(*both(ctrl, exp.path(), exp.q0, duration=0.5))


def test_singular_crossing_with_dls():
    """Through the base point (q2 = pi): damping active; both paths agree."""
    exp = EXPERIMENTS["planar2"]
    ctrl = make_controller("rrbsi-afstik", exp.kinematics(), "dls")
    fast, slow = both(ctrl, exp.path(), [0.0, np.pi - 1e-3], duration=0.3)
    assert fast.damping.max() > 0
    assert_same(fast, slow)


@pytest.mark.parametrize("bound", [1e-3, 0.05])
def test_divergence_is_reported_the_same(bound):
    exp = EXPERIMENTS["planar2"]
    ctrl = make_controller("cik", exp.kinematics(), "exact", kp=50.0, kd=5.0)
    fast, slow = both(ctrl, exp.path(), [0.3, 2.0], duration=0.5, error_bound=bound)
    assert slow.status == "diverged"
    assert_same(fast, slow)


def test_redundant_arm_circle_and_joint_offsets():
    arm = PlanarArm([0.8, 0.7, 0.5], task="position", joint_offsets=[0.01, 0.0, -0.02])
    for method in ("csosm-aik", "afstik"):
        for inverse in ("dls", "exact"):
            ctrl = make_controller(method, arm, inverse)
            traj = afstik.Circle(cx=1.0, cy=0.4, radius=0.3)
            # CSOSM on a redundant arm: the round-off growth above also drifts q
            # along the self-motion, which no feedback restores (measured 2e-7 rad
            # in q, 5e-5 rad/s in qd).
            tol, rate = (1e-6, 1e-4) if method == "csosm-aik" else (TOL, TOL)
            assert_same(*both(ctrl, traj, [0.2, 0.9, 0.6], duration=0.4), tol=tol, rate_tol=rate)


def test_controller_end_state_matches():
    exp = EXPERIMENTS["planar2"]
    c1 = make_controller("csosm-aik", exp.kinematics())
    c2 = make_controller("csosm-aik", exp.kinematics())
    afstik.simulate(c1, exp.path(), exp.q0, duration=0.2, backend="fast")
    afstik.simulate(c2, exp.path(), exp.q0, duration=0.2, backend="python")
    for f in ("e", "e_dot", "kp", "kd", "w"):
        np.testing.assert_allclose(getattr(c1, f), getattr(c2, f), atol=1e-9)


def test_backend_choice():
    arm = afstik.planar2()

    class Custom(ConventionalCIK):
        def feedback(self, e, e_dot, dt):
            return super().feedback(e, e_dot, dt)

    ctrl = make_controller("cik", arm)
    assert choose_backend("auto", ctrl) == "fast"
    assert choose_backend("python", ctrl) == "python"
    custom = Custom(arm)
    assert choose_backend("auto", custom) == "python"
    with pytest.raises(InputError):
        choose_backend("fast", custom)
    with pytest.raises(InputError):
        choose_backend("numba", ctrl)
    res = afstik.simulate(custom, afstik.FigureEight(), [0.0, 0.9 * np.pi], duration=0.01)
    assert res.meta["backend"] == "python"


# -- kernels on their own -------------------------------------------------------------
finite = st.floats(-0.3, 0.3, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(finite, finite), min_size=1, max_size=40))
def test_fuzzy_kernels_match_supervisor(points):
    e = np.array([p[0] for p in points])
    ed = np.array([p[1] for p in points])
    specs = [paper_spec(rb, tnorm=t) for rb in RULE_BASES for t in ("product", "min")]
    specs += [CUSTOM, CUSTOM.replace(output="increment", kd_mode="critical")]
    for spec in specs:
        sup = FuzzySupervisor(spec)
        ref_kp, ref_kd = sup.gains(e, ed)
        c = pack_controller(make_controller("rrbsi-afstik", afstik.planar2(), supervisor=spec))
        for fn in (kernels.fuzzy_gains_many, kernels.fuzzy_gains_dense_many):
            kp, kd = np.empty_like(e), np.empty_like(e)
            fn(c, e, ed, kp, kd)
            np.testing.assert_allclose(kp, ref_kp, rtol=0, atol=1e-9)
            np.testing.assert_allclose(kd, ref_kd, rtol=0, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(
    st.integers(2, 3),
    st.lists(st.floats(-3, 3, allow_nan=False), min_size=9, max_size=9),
    st.floats(0.0, 1.0),
)
def test_sigma_min_matches_svd(m, vals, shrink):
    J = np.array(vals[: m * m]).reshape(m, m)
    J[-1] = J[0] + shrink * J[-1] * 1e-3  # near-singular examples too
    G = J @ J.T
    lam = kernels.sym_eig_min(G, m, np.empty((m, m)))
    s = np.linalg.svd(J, compute_uv=False)[-1]
    assert abs(lam - s**2) <= 1e-12 * max(1.0, np.abs(G).max())


@pytest.mark.parametrize(
    "traj",
    [
        afstik.FigureEight(),
        afstik.Circle(cx=0.9, cy=0.3, radius=0.25, omega=0.7, phase=0.4),
        afstik.Butterfly(),
        afstik.WithOrientation(afstik.Butterfly(), phi=0.3),
        afstik.Rose(cx=0.9, cy=0.3, radius=0.25, petals=3, omega=0.7, phase=0.4),
        afstik.WithOrientation(afstik.Rose(), phi=-0.2),
    ],
    ids=["figure-eight", "circle", "butterfly", "butterfly+phi", "rose", "rose+phi"],
)
def test_in_loop_paths_match_the_trajectory_classes(traj):
    """kernels.traj_eval re-states trajectories.py for batch runs: same numbers, same codes."""
    from afstik.studies.batch import _traj_code

    code, P = _traj_code(traj)
    assert (
        code
        == {
            "figure-eight": kernels.FIGURE_EIGHT,
            "circle": kernels.CIRCLE,
            "butterfly": kernels.BUTTERFLY,
            "rose": kernels.ROSE,
        }[traj.name]
    )
    t = np.linspace(0.0, 40.0, 101)
    X, V, A = traj.evaluate(t)
    m = X.shape[1]
    xd, vd, ad = np.empty(m), np.empty(m), np.empty(m)
    for k, tk in enumerate(t):
        kernels.traj_eval(code, P, tk, m, xd, vd, ad)
        np.testing.assert_allclose([xd, vd, ad], [X[k], V[k], A[k]], rtol=0, atol=1e-12)


# -- actuator limits and measurement delay (afstik.sim.actuators) ---------------------------
PLANT_CASES = [
    (method, robot, qd_max, qdd_max, delay)
    for method in afstik.METHODS
    for robot in ("planar2", "planar3")
    for qd_max, qdd_max, delay in ((None, 20.0, 0), (1.2, None, 2), (1.5, 30.0, 1))
]


@pytest.mark.parametrize("method,robot,qd_max,qdd_max,delay", PLANT_CASES)
def test_plant_limits_and_delay_match(method, robot, qd_max, qdd_max, delay):
    from afstik.sim.actuators import ActuatorLimits

    exp = EXPERIMENTS[robot]
    model = exp.kinematics()
    traj = afstik.make_trajectory("circle", model.n_axes)
    q0 = np.array(exp.q0) + 0.05  # off the path: the limits bite
    # csosm-aik: stop before sigma first reaches 0 (see RATE_TOL_CSOSM), at ~0.23 s here
    duration = 0.2 if method == "csosm-aik" else 0.6
    runs = []
    for backend in ("fast", "python"):
        lim = ActuatorLimits.from_values(qd_max, qdd_max, n_joints=model.n_joints)
        ctrl = make_controller(method, model)
        res = afstik.simulate(ctrl, traj, q0, duration=duration, actuators=lim, delay_steps=delay,
                              backend=backend, check_reach=False)  # fmt: skip
        runs.append(res)
    fast, slow = runs
    assert_same(fast, slow)
    assert fast.actuators == slow.actuators
    assert (
        sum(slow.actuators["qd_saturations"].values())
        + sum(slow.actuators["qdd_saturations"].values())
        > 0
    )


@pytest.mark.compiler
def test_both_inverses_share_one_compiled_single_run():
    # the inverse is a run-time value of the single-run kernel (a compile-time
    # one in the batch): a fresh machine compiles one variant for both, which
    # keeps the first `afstik reproduce` short (benchmarks/compile_cost.py)
    exp = EXPERIMENTS["planar2"]
    traj = afstik.make_trajectory(exp.trajectory, 2)
    for inverse in ("dls", "exact"):
        ctrl = make_controller("cik", exp.kinematics(), inverse)
        afstik.simulate(ctrl, traj, exp.q0, duration=0.01, backend="fast")
        if inverse == "dls":
            after_dls = len(kernels.run.signatures)
    assert len(kernels.run.signatures) == after_dls


# -- metrics on the true error under measurement noise ---------------------------------------
@pytest.mark.parametrize("method", ["cik", "rrbsi-afstik"])
@pytest.mark.parametrize("robot", ["planar2", "planar3"])
@pytest.mark.parametrize("delay", [0, 3])
def test_noise_metrics_are_on_the_true_error(method, robot, delay):
    """Under noise both loops give e_true = x_d - k_plant(q seen); the metrics score it."""
    exp = EXPERIMENTS[robot]
    nominal = exp.kinematics()
    u = Uncertainty(link_errors=tuple([0.02, 0.0, 0.0][: nominal.n_joints]), noise_std=2e-3,
                    seed=5)  # fmt: skip
    model, plant = u.model(nominal), u.plant(nominal)
    noise = u.noise(501, nominal.n_axes)
    ctrl = make_controller(method, model)
    traj = afstik.make_trajectory("rose", nominal.n_axes)
    kw = {"dt": 1e-3, "duration": 0.5, "plant": plant, "noise": noise, "delay_steps": delay}
    from afstik.studies.scenarios import planar_ik

    q0 = planar_ik(nominal, traj.evaluate([0.0])[0][0], 1) + 0.02  # near the path
    fast, slow = both(ctrl, traj, q0, **kw)
    assert slow.status == "ok"
    assert_same(fast, slow)
    # the true error is the plant's x_e (of the state the controller saw) against x_d
    seen = np.vstack([np.repeat(slow.q[:1], delay, axis=0), slow.q[: len(slow.q) - delay]])
    x_true = np.array([plant.fk(q) for q in seen])
    np.testing.assert_allclose(slow.e_true, slow.x_d - x_true, rtol=0, atol=1e-12)
    np.testing.assert_allclose(slow.e - slow.e_true, -noise, rtol=0, atol=1e-12)
    for res in (fast, slow):
        true, meas = res.metrics(), res.measured_metrics()
        gains = gain_metrics(res.t, res.kp, res.kd, res.axes)
        np.testing.assert_equal(true, tracking_metrics(res.t, res.e_true, res.axes) | gains)
        np.testing.assert_equal(meas, tracking_metrics(res.t, res.e, res.axes) | gains)
        assert true["max_abs_error"] != meas["max_abs_error"]
        doc = res.summary()
        assert doc["IAE"] == true["IAE"]
        np.testing.assert_equal(doc["measured"], meas)


def test_without_noise_true_and_measured_are_the_same():
    exp = EXPERIMENTS["planar2"]
    ctrl = make_controller("rrbsi-afstik", exp.kinematics())
    fast, slow = both(ctrl, exp.path(), exp.q0, duration=0.3)
    for res in (fast, slow):
        assert res.e_true is None
        np.testing.assert_equal(res.metrics(), res.measured_metrics())
        assert "measured" not in res.summary()


#: A child process that signals itself while it is inside the compiled loop:
#: SIGALRM, whose handler raises KeyboardInterrupt as Ctrl-C's does, armed for
#: a tenth of the loop's measured time just before the kernel is called.
_CTRL_C_IN_THE_LOOP = r"""
import signal, time
import afstik
from afstik.controllers import make_controller
from afstik.fast import kernels
from afstik.studies.experiments import EXPERIMENTS

exp = EXPERIMENTS["planar2"]
real, timing = kernels.run, {"delay": 0.0, "took": 0.0}

def armed(*records):
    if timing["delay"]:
        signal.setitimer(signal.ITIMER_REAL, timing["delay"])
    t0 = time.perf_counter()
    out = real(*records)
    timing["took"] = time.perf_counter() - t0
    return out

def ctrl_c(signum, frame):
    raise KeyboardInterrupt

kernels.run = armed
signal.signal(signal.SIGALRM, ctrl_c)

def run(duration):
    ctrl = make_controller("afstik", exp.kinematics())
    afstik.simulate(ctrl, exp.path(), exp.q0, duration=duration, dt=1e-4, backend="fast")

run(0.01)  # compiled or loaded from the cache here, outside the timed call
run(50.0)
timing["delay"] = timing["took"] / 10  # well inside the loop, however noisy the machine
try:
    run(50.0)
except KeyboardInterrupt as exc:
    frames = []
    tb = exc.__traceback__
    while tb is not None:
        frames.append(tb.tb_frame.f_code.co_name)
        tb = tb.tb_next
    # the handler ran from `armed` itself: the compiled call had returned
    print("interrupted in", " > ".join(frames[-2:]))
"""


@pytest.mark.compiler  # the boxing of a compiled call: nothing to see under NUMBA_DISABLE_JIT
@pytest.mark.skipif(not hasattr(signal, "setitimer"), reason="POSIX interval timers")
def test_ctrl_c_inside_the_compiled_loop_is_an_interrupt_not_a_crash():
    # A run returning a namedtuple segfaulted here: numba boxes one by
    # unpickling its class, the pending interrupt raised in that Python code,
    # and numba called the NULL it got back.
    env = {**os.environ, "PYTHONPATH": str(SRC) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.run([sys.executable, "-c", _CTRL_C_IN_THE_LOOP], env=env,
                          capture_output=True, text=True, timeout=600)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stdout.strip() == "interrupted in armed > ctrl_c"


# -- the filtered supervisor (tau_in, tau_gain) ---------------------------------------
FILTERS = [(0.01, 0.0), (0.0, 0.02), (0.005, 0.01)]


@pytest.mark.parametrize("tau_in, tau_gain", FILTERS)
@pytest.mark.parametrize("method", ["afstik", "rrb-afstik", "rrbsi-afstik"])
def test_planar_filtered_equals_readable_under_noise(method, tau_in, tau_gain):
    exp = EXPERIMENTS["planar2"]
    nominal = exp.kinematics()
    u = Uncertainty(noise_std=2e-4, seed=5)
    spec = paper_spec(method, tau_in=tau_in, tau_gain=tau_gain)
    ctrl = make_controller(method, nominal, supervisor=spec)
    assert choose_backend("auto", ctrl) == "fast"
    kw = {"duration": 0.4, "noise": u.noise(401, nominal.n_axes), "plant": u.plant(nominal)}
    assert_same(*both(ctrl, exp.path(), exp.q0, **kw))


def test_custom_two_input_spec_filtered_on_planar3():
    exp = EXPERIMENTS["planar3"]
    spec = example_spec().replace(tau_in=0.003, tau_gain=0.007)
    ctrl = make_controller("afstik", exp.kinematics(), supervisor=spec)
    assert_same(*both(ctrl, exp.path(), exp.q0, duration=0.4))


def test_filter_changes_the_gains_and_off_is_the_paper_exactly():
    exp = EXPERIMENTS["planar2"]
    nominal = exp.kinematics()
    u = Uncertainty(noise_std=2e-4, seed=5)
    kw = {"duration": 0.4, "noise": u.noise(401, nominal.n_axes), "plant": u.plant(nominal)}
    runs = {}
    for name, spec in {
        "paper": paper_spec("rrbsi-afstik"),
        "zero": paper_spec("rrbsi-afstik", tau_in=0.0, tau_gain=0.0),
        "on": paper_spec("rrbsi-afstik", tau_in=0.01, tau_gain=0.01),
    }.items():
        ctrl = make_controller("rrbsi-afstik", nominal, supervisor=spec)
        runs[name] = afstik.simulate(ctrl, exp.path(), exp.q0, **kw)
    np.testing.assert_array_equal(runs["paper"].kp, runs["zero"].kp)
    np.testing.assert_array_equal(runs["paper"].q, runs["zero"].q)
    late = runs["on"].t > 0.2
    sd_on, sd_paper = runs["on"].kp[late].std(axis=0), runs["paper"].kp[late].std(axis=0)
    assert sd_on.max() < 0.1 * sd_paper.max()


@pytest.mark.parametrize("method", ["cik", "rrbsi-afstik"])
def test_single_run_skips_the_loops_metrics(method):
    """A metrics buffer of no rows (a single run's) records the same series; a full one
    accumulates the batch's metrics, which agree with the pass over the recorded arrays."""
    from afstik.fast.pack import new_recording, pack_plant_limits, pack_robot, recorded_arrays
    from afstik.fast.records import M_IAE, M_ISE, M_ITAE, M_MAX, Dims, Path, Setup, Summary
    from afstik.fast.run_metrics import run_metrics

    exp = EXPERIMENTS["planar2"]
    arm = exp.kinematics()
    ctrl = make_controller(method, arm)
    N, dt = 6001, 1e-3
    t = np.arange(N) * dt
    ref = [np.ascontiguousarray(v) for v in exp.path().evaluate(t)]
    out = []
    for rows in (0, kernels.N_METRIC_ROWS):
        rec = new_recording(N, 2, 2)
        summary = Summary(np.zeros((rows, 2)), 2.0, 1e-3, np.zeros((4, 2)), np.zeros(2))
        kernels.run(
            pack_robot(arm, arm, False), pack_controller(ctrl, dt),
            Path(kernels.TRAJ_ARRAYS, np.zeros(8), *ref),
            Setup(np.array(exp.q0, dtype=float), np.zeros(2), dt, N, 10.0, np.zeros((0, 2))),
            pack_plant_limits(None, 0, 2), rec, summary,
            Dims((0, 0), (0, 0), np.zeros(2, np.int64)),
        )  # fmt: skip
        out.append((recorded_arrays(rec), summary.metrics))
    (a, empty), (b, M) = out
    assert empty.shape == (0, 2)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    got = run_metrics(t, a["E"], a["KP"], a["KD"], arm.axes)
    for name, row in (("IAE", M_IAE), ("ISE", M_ISE), ("ITAE", M_ITAE), ("max_abs_error", M_MAX)):
        np.testing.assert_allclose(M[row], [got[name][x] for x in arm.axes], rtol=1e-12)
