"""Numba kernels for planar arms: the whole closed-loop run as one compiled loop.

`run` (one run, every time series recorded) and `run_batch`
(many runs in parallel, metrics only) are short loops over the step helpers
of `afstik.fast.step`, which the URDF step ([`afstik.fast.urdf_step`][afstik.fast.urdf_step])
calls too; this module adds what is planar: the arm's fk, J and Jdot, and the
paths a batch evaluates in the loop. They take the records of
`afstik.fast.records` (whose codes and records are re-exported here);
the packing of afstik objects into them lives in [`afstik.fast.pack`][afstik.fast.pack].

The kernels repeat what the readable path does (``kinematics/planar.py``,
``fuzzy/``, ``controllers/``, ``sim/simulator.py``); the tests check the two
against each other to 1e-9. Units as everywhere in afstik: rad, m, s.

All kernels are compiled with ``cache=True``: the machine code is written
next to this file (``__pycache__``) and reused by the next process.
"""

from __future__ import annotations

import collections
import math
import types

import numpy as np
from numba import prange

from afstik.fast.jit import INLINE, JIT, STEP, compiled
from afstik.fast.records import (  # noqa: F401  (re-exported: the codes and records of the kernels)
    BIG_E,
    BUTTERFLY,
    CIRCLE,
    FIGURE_EIGHT,
    M_MEASURED,
    N_METRIC_ROWS,
    OK,
    ROSE,
    SAT_QD,
    SAT_QDD,
    T_E,
    T_ROWS,
    TRAJ_ARRAYS,
    Dims,
    GainLaw,
    Outcome,
    Path,
    PlanarRobot,
    PlantLimits,
    Recording,
    Setup,
    Summary,
)
from afstik.fast.step import (  # noqa: F401  (re-exported: benchmarks and tests call them)
    accumulate_gain_metrics,
    accumulate_metrics,
    back_substitute,
    big_axis,
    delay_ring,
    delayed_state,
    divergence,
    feedback,
    first_failure,
    fuzzy_gains,
    fuzzy_gains_dense,
    fuzzy_gains_dense_many,
    fuzzy_gains_many,
    gains_of,
    hold,
    limits_active,
    normal_equations,
    record_row,
    reset_metrics,
    saturated_step,
    sym_eig_min,
    task_accel,
    tracking_error,
)


# -- planar kinematics ------------------------------------------------------
@compiled(STEP)
def planar_fk(a, off, q, x, dims):
    """Forward kinematics of a planar arm into ``x`` (m, m[, rad])."""
    th = 0.0
    px = 0.0
    py = 0.0
    for i in range(len(dims.n)):
        th = th + (q[i] + off[i])
        px = px + a[i] * math.cos(th)
        py = py + a[i] * math.sin(th)
    x[0] = px
    x[1] = py
    if len(dims.m) == 3:
        x[2] = th


@compiled(STEP)
def planar_evaluate(geo, q, qd, x, J, Jd, cs, dims):
    """``x``, ``J * S`` and ``Jdot * S`` of a planar arm; ``cs``: (3, n) scratch.

    ``geo`` (2 + m, n): link lengths (m), joint offsets (rad) and the rows of
    the Jacobian scale ``S`` (`arm_geometry`).
    """
    n = len(dims.n)
    pose = len(dims.m) == 3
    th = 0.0
    thd = 0.0
    for i in range(n):
        th = th + (q[i] + geo[1, i])
        thd = thd + qd[i]
        cs[0, i] = math.cos(th)
        cs[1, i] = math.sin(th)
        cs[2, i] = thd
    px = 0.0
    py = 0.0
    for i in range(n):
        px = px + geo[0, i] * cs[0, i]
        py = py + geo[0, i] * cs[1, i]
    x[0] = px
    x[1] = py
    if pose:
        x[2] = th
    # Column j sums the links from j to the tip (accumulated from the tip).
    sc = 0.0
    ss = 0.0
    scw = 0.0
    ssw = 0.0
    for j in range(n - 1, -1, -1):
        ac = geo[0, j] * cs[0, j]
        as_ = geo[0, j] * cs[1, j]
        sc = sc + ac
        ss = ss + as_
        scw = scw + ac * cs[2, j]
        ssw = ssw + as_ * cs[2, j]
        J[0, j] = -ss * geo[2, j]
        J[1, j] = sc * geo[3, j]
        Jd[0, j] = -scw * geo[2, j]
        Jd[1, j] = -ssw * geo[3, j]
        if pose:
            J[2, j] = 1.0 * geo[4, j]
            Jd[2, j] = 0.0 * geo[4, j]


@compiled(INLINE)
def arm_geometry(a, off, S, n, m):
    """The ``geo`` array of `planar_evaluate` (2 + m, n) from lengths, offsets and ``S``."""
    geo = np.empty((2 + m, n))
    for j in range(n):
        geo[0, j] = a[j]
        geo[1, j] = off[j]
        for i in range(m):
            geo[2 + i, j] = S[i, j]
    return geo


# -- desired paths evaluated in the loop (batch runs) ---------------------------------
@compiled(STEP)
def traj_eval(code, P, t, m, xd, vd, ad):
    """Desired ``x_d, xd_d, xdd_d`` at time ``t`` (s) for a path code and parameters ``P``.

    ``P``: figure-eight ``(ax, ay, wx, wy)``; circle ``(cx, cy, radius, omega,
    phase)``; butterfly ``(sx, sy, cx, cy)``; rose ``(cx, cy, radius, omega, phase,
    petals)`` (`afstik.paths.planar.Rose`); ``P[7]`` is phi_d for pose tasks.
    """
    if code == FIGURE_EIGHT:
        ax, ay, wx, wy = P[0], P[1], P[2], P[3]
        sx, cx = math.sin(wx * t), math.cos(wx * t)
        sy, cy = math.sin(wy * t), math.cos(wy * t)
        xd[0], xd[1] = ax * sx, ay * sy
        vd[0], vd[1] = ax * wx * cx, ay * wy * cy
        ad[0], ad[1] = -ax * wx**2 * sx, -ay * wy**2 * sy
    elif code == CIRCLE:
        r, w = P[2], P[3]
        th = w * t + P[4]
        c, s = math.cos(th), math.sin(th)
        xd[0], xd[1] = P[0] + r * c, P[1] + r * s
        vd[0], vd[1] = -r * w * s, r * w * c
        ad[0], ad[1] = -r * w * w * c, -r * w * w * s
    elif code == ROSE:
        r, w, kp = P[2], P[3], P[5]
        th = w * t + P[4]
        c, s = math.cos(th), math.sin(th)
        ck, sk = math.cos(kp * th), math.sin(kp * th)
        k2 = kp * kp + 1.0
        xd[0], xd[1] = P[0] + r * ck * c, P[1] + r * ck * s
        vd[0], vd[1] = -r * w * (kp * sk * c + ck * s), r * w * (ck * c - kp * sk * s)
        ad[0] = -r * w * w * (k2 * ck * c - 2 * kp * sk * s)
        ad[1] = -r * w * w * (k2 * ck * s + 2 * kp * sk * c)
    else:
        c, s = math.cos(t), math.sin(t)
        u = t / 12.0
        su, cu = math.sin(u), math.cos(u)
        ec = math.exp(c)
        b = ec - 2 * math.cos(4 * t) - su**5
        b1 = -s * ec + 8 * math.sin(4 * t) - 5 * su**4 * cu / 12.0
        b2 = (s**2 - c) * ec + 32 * math.cos(4 * t) - (20 * su**3 * cu**2 - 5 * su**5) / 144.0
        xd[0], xd[1] = P[0] * c * b + P[2], P[1] * s * b + P[3]
        vd[0], vd[1] = P[0] * (-s * b + c * b1), P[1] * (c * b + s * b1)
        ad[0] = P[0] * (-c * b - 2 * s * b1 + c * b2)
        ad[1] = P[1] * (-s * b + 2 * c * b1 + s * b2)
    if m == 3:
        xd[2], vd[2], ad[2] = P[7], 0.0, 0.0


# -- the closed loop ---------------------------------------------------------------
@compiled(JIT)
def run(robot, law, path, setup, plant, rec, summary, dims):
    """Simulate one run of a planar arm; returns ``(last, code, axis)``: samples, code, axis.

    ``robot`` (`PlanarRobot`), ``law`` (`GainLaw`), ``path``
    (`Path`), ``setup`` (`Setup`: initial state, dt, samples,
    error bound, noise), ``plant`` (`PlantLimits`: saturates ``qdd``
    before the integration and delays the state the controller sees by
    ``delay`` samples; saturation counts go to its ``counts``), ``rec``
    (`Recording`: the time series when ``rec.record``), ``summary``
    (`Summary`: the metrics accumulate, rows ``M_*`` (none in a buffer of no rows), on the true
    error under noise, and those of the measured one at ``M_MEASURED + M_*``
    when the buffer has the rows; on
    divergence ``fail`` holds q, qd, qdd, e of the last step; ``w_out`` the
    final CSOSM integrator) and ``dims`` (`Dims`).
    """
    # n (joints) and m (task axes) are tuple lengths, so compile-time constants
    # and the small loops unroll; this halves the cost of a step (measured).
    n = len(dims.n)
    m = len(dims.m)
    # The inverse is ``len(dims.inv) - 1``. The batch passes a tuple, which makes
    # it a compile-time constant: a run-time switch made a planar2 step
    # 1.2-1.4x slower (155 -> 201 ns cik, 206 -> 289 ns rrbsi-afstik, CPU). A
    # single run passes an int64 array, which makes it a run-time value: one
    # compilation serves both inverses, and `afstik reproduce`, whose runs
    # spend ~0.2 s in this loop in all, compiles two variants instead of three
    # on a fresh machine (~6 s each; benchmarks/compile_cost.py).
    inv = len(dims.inv) - 1
    # Every record field the loop needs is read here, once: a field read inside
    # the loop costs a reference-count update per step (measured 7x, fuzzy gains).
    geo = arm_geometry(robot.a_m, robot.off_m, robot.S, n, m)
    a_p, off_p, measure = robot.a_p, robot.off_p, robot.measure
    method, gains, eps, lmax, meta, tab = law
    code_p, P, XD, VD, AD = path
    q0, qd0, dt, N, bound, noise = setup
    qd_max, qdd_max, delay, counts = plant
    record = rec.record
    M, transient, settle_tol, fail, w_out = summary
    # qt, qdt: the true state; q, qd: what the controller sees (the same arrays
    # without delay, else filled from the ring buffers of delay + 1 rows).
    qt, qdt = q0.copy(), qd0.copy()
    q = qt if delay == 0 else q0.copy()
    qd = qdt if delay == 0 else qd0.copy()
    hq, hqd = delay_ring(q0, qd0, delay, n)
    saturate = limits_active(qd_max, qdd_max, n)
    counts[:] = 0
    # A single run (`afstik.fast.simulate_fast`) passes a metrics buffer of no rows: its
    # metrics come from the recorded arrays afterwards, and the loop skips the sums.
    keep = M.shape[0] >= N_METRIC_ROWS
    if keep:
        reset_metrics(M, m)
    has_noise = noise.shape[0] > 0
    # Under noise the metrics score the true error, te[T_E] = x_d - x (the plant's
    # x_e before the noise; te[T_PREV] its previous |e|), and the measured one goes
    # to the rows M_MEASURED.. when the buffer has them (the batch's). Without
    # noise te is tk: the loop is the one it was.
    te = tk = np.zeros((T_ROWS, m))
    if has_noise:
        te = np.zeros((T_ROWS, m))
    Mx = M[M_MEASURED:]
    keep_measured = has_noise and Mx.shape[0] >= N_METRIC_ROWS
    if keep_measured:
        reset_metrics(Mx, m)
    x, xm, b, y, w_int = np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m)
    J, Jd, G, W = np.zeros((m, n)), np.zeros((m, n)), np.zeros((m, m)), np.zeros((m, m))
    d3, cs, qdd = np.zeros((3, m)), np.zeros((3, n)), np.zeros(n)
    xd, vd, ad = d3[0], d3[1], d3[2]
    prev_t = 0.0
    last, code, axis = N, OK, -1
    for k in range(N):
        t = k * dt
        if delay > 0:
            delayed_state(hq, hqd, qt, qdt, q, qd, k, dims)
        # (the path and the measurement are written out here: they are this loop's own)
        if code_p == TRAJ_ARRAYS:
            for i in range(m):
                xd[i] = XD[k, i]
                vd[i] = VD[k, i]
                ad[i] = AD[k, i]
        else:
            traj_eval(code_p, P, t, m, xd, vd, ad)
        planar_evaluate(geo, q, qd, xm, J, Jd, cs, dims)
        if measure:
            planar_fk(a_p, off_p, q, x, dims)
            if has_noise:
                for i in range(m):
                    te[T_E, i] = xd[i] - x[i]
                    x[i] = x[i] + noise[k, i]
        else:
            for i in range(m):
                x[i] = xm[i]
        tracking_error(x, xd, vd, J, qd, tk, dims)
        feedback(method, gains, meta, tab, tk, w_int, dt, dims)
        task_accel(ad, Jd, qd, tk, b, dims)
        lam2 = normal_equations(inv, eps, lmax, J, G, W, dims)
        back_substitute(inv, J, G, b, y, qdd, dims)
        if record:
            record_row(rec, k, qt, qdt, tk, lam2, dims)
        if keep:
            accumulate_metrics(M, transient, settle_tol, te, k, t, prev_t, dims)
            accumulate_gain_metrics(M, transient, tk, t, dims)
            if keep_measured:
                accumulate_metrics(Mx, transient, settle_tol, tk, k, t, prev_t, dims)
        prev_t = t
        if divergence(qt, qdt, qdd, tk, bound, fail, dims):
            code = first_failure(fail, bound, n, m)
            last = k + 1
            if code == BIG_E:
                axis = big_axis(fail, bound, m)
            break
        if saturate:
            saturated_step(qd_max, qdd_max, counts, qt, qdt, qdd, dt, dims)
        else:
            hold(qt, qdt, qdd, dt, dims)
    w_out[:] = w_int
    # A plain tuple, not an `Outcome`: numba boxes a namedtuple by unpickling
    # its class, which is Python code. A Ctrl-C that arrived during the loop
    # raises there, and numba then calls the NULL it got back: a segfault.
    return last, code, axis


# The batch's copy of the loop: the same source, compiled with FMA contraction
# (a * b + c in one rounding; metric differences ~1e-14 relative). Measured
# 5-8% less CPU per step than `run` on the 1,000-run planar2 batch
# (benchmarks/batch_throughput.py). The single-run loop stays as it is: no
# new compiled variant for `afstik reproduce`; the batch compiles this copy
# instead of its own specialisation of `run`, as before.
def _renamed(f, name, **globals_):
    """A copy of the Python function ``f`` called ``name`` (its own numba cache entry).

    ``globals_`` replace names of ``f``'s module in the copy only.
    """
    scope = dict(f.__globals__, **globals_) if globals_ else f.__globals__
    g = types.FunctionType(f.__code__, scope, name, f.__defaults__, f.__closure__)
    g.__qualname__ = name
    g.__doc__ = f.__doc__
    return g


def _source(f):
    """The Python function behind a compiled one (``f`` itself with NUMBA_DISABLE_JIT=1,
    the coverage run, where ``njit`` returns the function unchanged)."""
    return getattr(f, "py_func", f)


# In the batch's copy the feedback is a copy too, whose fuzzy gains are
# inlined at the Numba IR level instead of called (a choice measured when the
# helpers still counted references: the call then cost the batch 1.44x against
# 1.2x; not remeasured since). The FMA contraction of the batch's copy covers
# the loop's own arithmetic; the step helpers are compiled once, without it,
# for both loops.
_feedback_inlined = compiled(STEP)(
    _renamed(_source(feedback), "_feedback_inlined", _fuzzy_gains_call=gains_of)
)
_run_batch_loop = compiled(JIT, fastmath={"contract"})(
    _renamed(_source(run), "_run_batch_loop", feedback=_feedback_inlined)
)


# -- many runs in parallel ----------------------------------------------------------
#: The batch's paths: per run a ``code`` and parameters ``P`` (R, 8), or a
#: sampled path shared by several runs, ``samples[path_id[r]]`` ((K, 3, N, m):
#: x_d, xd_d, xdd_d) when ``path_id[r] >= 0`` (then ``code[r] = -1``).
BatchPaths = collections.namedtuple("BatchPaths", ["code", "P", "samples", "path_id"])
#: `Setup` with a run axis on every field; ``noise`` is one flat
#: ``(rows, m)`` buffer, run ``r`` reads rows ``noise_start[r] ..`` when
#: ``noise_start[r] >= 0``.
BatchSetup = collections.namedtuple(
    "BatchSetup", ["q0", "qd0", "dt", "n_samples", "bound", "noise", "noise_start"]
)


@compiled(JIT)
def _batch_run(r, batch, dims):
    """Run ``r`` of `run_batch` (``batch``: its records) through the loop, into ``out[r]``.

    (A function of its own, so that the prange body holds one call: numba's
    parfor array analysis rejected these slices and records in the body, and
    the run's outputs written there from a returned record were lost.)
    """
    robot, law, paths, setup, plant, summary, out = batch
    m = len(dims.m)
    empty = np.zeros((0, m))
    N = setup.n_samples[r]
    nz = empty
    if setup.noise_start[r] >= 0:
        nz = setup.noise[setup.noise_start[r] : setup.noise_start[r] + N]
    pid = paths.path_id[r]
    px, pv, pa = empty, empty, empty
    if pid >= 0:
        px, pv, pa = paths.samples[pid, 0], paths.samples[pid, 1], paths.samples[pid, 2]
    last, code, axis = _run_batch_loop(
        PlanarRobot(
            robot.a_m[r], robot.off_m[r], robot.S[r], robot.a_p[r], robot.off_p[r], robot.measure[r]
        ),
        GainLaw(
            law.method[r], law.gains[r], law.eps[r], law.lmax[r], law.fz_meta[r], law.fz_tab[r]
        ),
        Path(paths.code[r], paths.P[r], px, pv, pa),
        Setup(setup.q0[r], setup.qd0[r], setup.dt[r], N, setup.bound[r], nz),
        PlantLimits(plant.qd_max[r], plant.qdd_max[r], plant.delay[r], plant.counts[r]),
        Recording(False, np.zeros((2, 0, 0)), np.zeros((5, 0, 0)), np.zeros(0)),
        Summary(
            summary.metrics[r],
            summary.transient,
            summary.settle_tol,
            summary.fail[r],
            summary.w_out[r],
        ),
        dims,
    )
    out.last[r] = last
    out.code[r] = code
    out.axis[r] = axis


@compiled({"cache": True, "error_model": "numpy"}, parallel=True)
def run_batch(robot, law, paths, setup, plant, summary, out, dims):
    """Many runs in parallel (``prange``), metrics only; every record has a leading run axis.

    Per run ``r``: the records of `run` indexed by ``r`` (each run has
    its own robot, gain law and fuzzy supervisor, limits); ``paths``
    (`BatchPaths`), ``setup`` (`BatchSetup`), ``summary``
    (`Summary` with scalar ``transient`` and ``settle_tol``), ``out``
    (`Outcome` of arrays (R,)). The sizes and the inverse (``dims``)
    are shared by all runs of one call. Each run is the loop of `run`,
    compiled with FMA contraction (``_run_batch_loop``).
    """
    # The prange body takes records of arrays and scalars only: numba's parfor
    # lowering passes a record's fields one by one, and a field that is itself
    # a tuple (those of ``dims``) failed to compile. The sizes go in as tuples
    # of ints and are rebuilt into a Dims in the body.
    dn, dm, di = dims
    for r in prange(setup.q0.shape[0]):
        _batch_run(r, (robot, law, paths, setup, plant, summary, out), Dims(dn, dm, di))
