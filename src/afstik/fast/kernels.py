"""Numba kernels: the whole closed-loop IK run as one compiled loop.

These functions repeat, step for step and in the same floating-point order
where it matters, what the readable path does (``kinematics/planar.py``,
``fuzzy/``, ``inverse.py``, ``controllers/`` and ``simulator.py``); the tests
check the two against each other to 1e-9. They work on plain arrays; the
packing of afstik objects into those arrays lives in
[`afstik.fast.simulate_fast`][afstik.fast.simulate_fast].

Units as everywhere in afstik: rad, m, s. Codes used below:

* method: ``CIK = 0`` (fixed PD), ``CSOSM = 1`` (super-twisting
  reconstruction), ``FUZZY = 2`` (a fuzzy supervisor);
* fuzzy input kinds: ``IN_E = 0``, ``IN_E_DOT = 1``, ``IN_ABS_E = 2``,
  ``IN_ABS_E_DOT = 3``, ``IN_D = 4`` (the controller record `Controller`);
* inverse: ``EXACT = 0``, ``DLS = 1``;
* trajectory (batch only; single runs take sampled arrays): ``TRAJ_ARRAYS =
  -1``, ``FIGURE_EIGHT = 0``, ``CIRCLE = 1``, ``BUTTERFLY = 2``;
* divergence: ``OK = 0``, ``BAD_Q = 1``, ``BAD_QD = 2``, ``BAD_QDD = 3``,
  ``BAD_E = 4`` (not finite), ``BIG_E = 5`` (``|e| > error_bound``).

All kernels are compiled with ``cache=True``: the machine code is written
next to this file (``__pycache__``) and reused by the next process.
"""

from __future__ import annotations

import math
import types
from collections import namedtuple
from typing import Any

import numpy as np
from numba import njit, prange

from afstik.spec.defaults import MAX_SETS

CIK, CSOSM, FUZZY = 0, 1, 2
EXACT, DLS = 0, 1
TRAJ_ARRAYS, FIGURE_EIGHT, CIRCLE, BUTTERFLY = -1, 0, 1, 2
OK, BAD_Q, BAD_QD, BAD_QDD, BAD_E, BIG_E = 0, 1, 2, 3, 4, 5
#: Rows of the metrics buffer, per task axis.
M_IAE, M_ISE, M_ITAE, M_MAX, M_LATE_SQ, M_LATE_N, M_LAST_ABOVE = range(7)
N_METRIC_ROWS = 7

# error_model="numpy": x / 0 gives inf or nan as in the readable (numpy) path,
# instead of raising; it also lets LLVM optimise the loop (measured ~2x).
_JIT: dict[str, Any] = {"cache": True, "nogil": True, "error_model": "numpy"}
# Small helpers are inlined into the loop at the Numba IR level: a plain call
# passing arrays costs ~0.4 us here (measured), more than the work itself.
_INLINE = dict(_JIT, inline="always")


# -- planar kinematics ------------------------------------------------------
@njit(**_INLINE)
def planar_fk(a, off, q, pose, x, n):
    """Forward kinematics of a planar arm into ``x`` (m, m[, rad])."""
    th = 0.0
    px = 0.0
    py = 0.0
    for i in range(n):
        th = th + (q[i] + off[i])
        px = px + a[i] * math.cos(th)
        py = py + a[i] * math.sin(th)
    x[0] = px
    x[1] = py
    if pose:
        x[2] = th


@njit(**_INLINE)
def planar_evaluate(a, off, S, q, qd, pose, x, J, Jd, c, s, w, n):
    """``x``, ``J * S`` and ``Jdot * S`` of a planar arm (``c, s, w``: scratch, size n)."""
    th = 0.0
    thd = 0.0
    for i in range(n):
        th = th + (q[i] + off[i])
        thd = thd + qd[i]
        c[i] = math.cos(th)
        s[i] = math.sin(th)
        w[i] = thd
    px = 0.0
    py = 0.0
    for i in range(n):
        px = px + a[i] * c[i]
        py = py + a[i] * s[i]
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
        ac = a[j] * c[j]
        as_ = a[j] * s[j]
        sc = sc + ac
        ss = ss + as_
        scw = scw + ac * w[j]
        ssw = ssw + as_ * w[j]
        J[0, j] = -ss * S[0, j]
        J[1, j] = sc * S[1, j]
        Jd[0, j] = -scw * S[0, j]
        Jd[1, j] = -ssw * S[1, j]
        if pose:
            J[2, j] = 1.0 * S[2, j]
            Jd[2, j] = 0.0 * S[2, j]


# -- fuzzy supervisor ---------------------------------------------------------
#: The controller record of `run`
#: ([`afstik.fast.pack.pack_controller`][afstik.fast.pack.pack_controller]):
#:
#: * ``method`` (CIK, CSOSM or FUZZY), ``gains`` (4, m): kp, kd, ki, k1 per axis
#:   (CIK, CSOSM), ``eps``, ``lmax``: the DLS parameters;
#: * the fuzzy supervisor ([`afstik.fuzzy.spec.SupervisorSpec`][afstik.fuzzy.spec.SupervisorSpec]):
#:   ``fz_n`` inputs (1 or 2), their kinds ``fz_kind`` (2,) (``IN_*``), set counts
#:   ``fz_np`` (2,), peaks ``fz_peaks`` (2, MAX_SETS) and inverse cell widths
#:   ``fz_inv`` (2, MAX_SETS - 1); per-rule Kp and Kd centres in gain units
#:   ``fz_cp``, ``fz_cd`` (MAX_SETS, MAX_SETS; row 0 for one input, ``k0``
#:   already added in increment mode); ``fz_min`` (min t-norm), ``fz_crit``
#:   (kd = 2 sqrt(kp)).
#:
#: `run_batch` takes the same record with a leading run axis on every field.
Controller = namedtuple(
    "Controller",
    ["method", "gains", "eps", "lmax", "fz_n", "fz_kind", "fz_np", "fz_peaks", "fz_inv",
     "fz_cp", "fz_cd", "fz_min", "fz_crit"],
)  # fmt: skip
#: Input kinds, in the order of `afstik.fuzzy.spec.INPUT_KINDS`.
IN_E, IN_E_DOT, IN_ABS_E, IN_ABS_E_DOT, IN_D = 0, 1, 2, 3, 4


@njit(**_INLINE)
def _fz_input(kind, P, r, n, e, ed):
    """Fuzzy input ``r`` (kind ``kind``) from ``e, e_dot``, clipped to ``[P[r, 0], P[r, n-1]]``.

    As [`FuzzyInput.value`][afstik.fuzzy.spec.FuzzyInput.value]; ``d = min(|e|, P[r, n-1]) -
    min(|e_dot|, -P[r, 0])``. (Rows are indexed, never sliced: a slice is a new
    array, and its reference counting in the loop cost 2x, measured.)
    """
    lo = P[r, 0]
    hi = P[r, n - 1]
    if kind == IN_E:
        x = e
    elif kind == IN_E_DOT:
        x = ed
    elif kind == IN_ABS_E:
        x = abs(e)
    elif kind == IN_ABS_E_DOT:
        x = abs(ed)
    else:
        x = min(abs(e), hi) - min(abs(ed), -lo)
    return min(max(x, lo), hi)


@njit(**_INLINE)
def _locate(P, V, r, x, n):
    """Cell ``k`` with ``P[r, k] <= x < P[r, k+1]`` (last cell: ``<=``) for a clipped ``x``.

    Guessed from the first cell's width (exact for uniform partitions), then
    corrected; the same cell as ``searchsorted(P[r, :n], x, "right") - 1``.
    """
    last = n - 2
    k = int((x - P[r, 0]) * V[r, 0])
    k = min(max(k, 0), last)
    while k > 0 and x < P[r, k]:
        k -= 1
    while k < last and x >= P[r, k + 1]:
        k += 1
    return k


@njit(**_INLINE)
def _memberships(P, V, r, x, n):
    """For a clipped ``x``: ``(k, mu_k, mu_k+1)``, the two live triangles of input ``r``."""
    k = _locate(P, V, r, x, n)
    d0 = x - P[r, k]
    d1 = x - P[r, k + 1]
    # The readable path's formula: max(min(1 + d / w_left, 1 - d / w_right), 0).
    mu0 = 1.0 - d0 * V[r, k]
    mu1 = 1.0 + d1 * V[r, k]
    return k, max(mu0, 0.0), max(mu1, 0.0)


@njit(**_INLINE)
def fuzzy_gains(nin, kinds, sizes, P, V, Cp, Cd, tmin, crit, e, ed):
    """Gains ``(kp, kd)`` of one axis from the fuzzy fields of a `Controller` record.

    ``nin = fz_n, kinds = fz_kind, sizes = fz_np, P = fz_peaks, V = fz_inv,
    Cp = fz_cp, Cd = fz_cd, tmin = fz_min, crit = fz_crit`` (unpacked once,
    outside the loop: taking arrays out of the record in the loop cost 2x,
    measured). Centre average over the rules that fire (at most 2 for one
    input, 4 for two): every other rule has zero strength and adds nothing.
    (Inlined helpers keep a single ``return``: several returns made this loop
    7x slower, measured.)
    """
    n0 = sizes[0]
    x0 = _fz_input(kinds[0], P, 0, n0, e, ed)
    i, a0, a1 = _memberships(P, V, 0, x0, n0)
    if nin == 1:
        den = a0 + a1
        kp = (a0 * Cp[0, i] + a1 * Cp[0, i + 1]) / den
        kd = (a0 * Cd[0, i] + a1 * Cd[0, i + 1]) / den
    else:
        n1 = sizes[1]
        x1 = _fz_input(kinds[1], P, 1, n1, e, ed)
        j, b0, b1 = _memberships(P, V, 1, x1, n1)
        if tmin:
            w00, w01, w10, w11 = min(a0, b0), min(a0, b1), min(a1, b0), min(a1, b1)
        else:
            w00, w01, w10, w11 = a0 * b0, a0 * b1, a1 * b0, a1 * b1
        den = w00 + w01 + w10 + w11
        kp = (w00 * Cp[i, j] + w01 * Cp[i, j + 1] + w10 * Cp[i + 1, j]
              + w11 * Cp[i + 1, j + 1]) / den  # fmt: skip
        kd = (w00 * Cd[i, j] + w01 * Cd[i, j + 1] + w10 * Cd[i + 1, j]
              + w11 * Cd[i + 1, j + 1]) / den  # fmt: skip
    if crit:
        kd = 2.0 * math.sqrt(kp)
    return kp, kd


@njit(**_INLINE)
def _dense_mu(P, V, r, x, n, out):
    """Every triangle's membership of ``x`` in input ``r`` (the readable path's formula)."""
    for k in range(n):
        d = x - P[r, k]
        il = V[r, k - 1] if k > 0 else 0.0
        ir = V[r, k] if k < n - 1 else 0.0
        out[k] = max(min(1.0 + d * il, 1.0 - d * ir), 0.0)


@njit(**_INLINE)
def fuzzy_gains_dense(c, e, ed, mua, mub):
    """As `fuzzy_gains`, but evaluating every rule of the base (49, 16 or 7).

    This is the textbook cost model behind the paper's complexity claim; the
    simulation uses `fuzzy_gains`. ``mua, mub``: scratch buffers.
    """
    P = c.fz_peaks
    V = c.fz_inv
    n0 = c.fz_np[0]
    _dense_mu(P, V, 0, _fz_input(c.fz_kind[0], P, 0, n0, e, ed), n0, mua)
    num_p = 0.0
    num_d = 0.0
    den = 0.0
    if c.fz_n == 1:
        for k in range(n0):
            num_p += mua[k] * c.fz_cp[0, k]
            num_d += mua[k] * c.fz_cd[0, k]
            den += mua[k]
    else:
        n1 = c.fz_np[1]
        _dense_mu(P, V, 1, _fz_input(c.fz_kind[1], P, 1, n1, e, ed), n1, mub)
        for i in range(n0):
            for j in range(n1):
                w = min(mua[i], mub[j]) if c.fz_min else mua[i] * mub[j]
                num_p += w * c.fz_cp[i, j]
                num_d += w * c.fz_cd[i, j]
                den += w
    kp = num_p / den
    kd = 2.0 * math.sqrt(kp) if c.fz_crit else num_d / den
    return kp, kd


@njit(**_JIT)
def fuzzy_gains_many(c, e, ed, kp, kd):
    """`fuzzy_gains` over arrays ``e``, ``ed`` (any length), into ``kp``, ``kd``."""
    P, V, Cp, Cd = c.fz_peaks, c.fz_inv, c.fz_cp, c.fz_cd
    kinds, sizes = c.fz_kind, c.fz_np
    for k in range(e.size):
        kp[k], kd[k] = fuzzy_gains(
            c.fz_n, kinds, sizes, P, V, Cp, Cd, c.fz_min, c.fz_crit, e[k], ed[k]
        )


@njit(**_JIT)
def fuzzy_gains_dense_many(c, e, ed, kp, kd):
    """`fuzzy_gains_dense` over arrays ``e``, ``ed``, into ``kp``, ``kd``."""
    mua = np.empty(MAX_SETS)
    mub = np.empty(MAX_SETS)
    for k in range(e.size):
        kp[k], kd[k] = fuzzy_gains_dense(c, e[k], ed[k], mua, mub)


# -- solving J qdd = b ----------------------------------------------------------
@njit(**_INLINE)
def _solve_inplace(A, b, m):
    """Solve ``A y = b`` (m x m) by Gaussian elimination with partial pivoting; ``b`` <- y."""
    for col in range(m):
        piv = col
        big = abs(A[col, col])
        for r in range(col + 1, m):
            if abs(A[r, col]) > big:
                big = abs(A[r, col])
                piv = r
        if piv != col:
            for c in range(m):
                tmp = A[col, c]
                A[col, c] = A[piv, c]
                A[piv, c] = tmp
            tmp = b[col]
            b[col] = b[piv]
            b[piv] = tmp
        for r in range(col + 1, m):
            f = A[r, col] / A[col, col]
            for c in range(col + 1, m):
                A[r, c] = A[r, c] - f * A[col, c]
            b[r] = b[r] - f * b[col]
    for r in range(m - 1, -1, -1):
        acc = b[r]
        for c in range(r + 1, m):
            acc = acc - A[r, c] * b[c]
        b[r] = acc / A[r, r]


@njit(**_INLINE)
def sym_eig_min(G, m, W):
    """Smallest eigenvalue of the symmetric m x m ``G`` by cyclic Jacobi (``W``: scratch).

    Absolute accuracy about ``1e-16 * |G|``; for ``G = J J^T`` this is
    ``sigma_min(J)^2``, which is all the variable damping needs.
    """
    if m == 2:  # closed form, same absolute accuracy
        lo = 0.5 * (G[0, 0] + G[1, 1]) - math.hypot(0.5 * (G[0, 0] - G[1, 1]), G[0, 1])
    else:
        lo = _jacobi_min(G, m, W)
    return lo


@njit(**_INLINE)
def _jacobi_min(G, m, W):
    """Smallest eigenvalue of a symmetric m x m matrix by cyclic Jacobi rotations."""
    for i in range(m):
        for j in range(m):
            W[i, j] = G[i, j]
    for _sweep in range(12):
        off = 0.0
        diag = 0.0
        for i in range(m):
            diag += W[i, i] * W[i, i]
            for j in range(i + 1, m):
                off += W[i, j] * W[i, j]
        if off <= 1e-34 * diag or off == 0.0:
            break
        for p in range(m - 1):
            for q in range(p + 1, m):
                apq = W[p, q]
                if apq == 0.0:
                    continue
                theta = (W[q, q] - W[p, p]) / (2.0 * apq)
                if abs(theta) > 1e150:
                    t = 0.5 / theta
                else:
                    t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
                    if theta < 0.0:
                        t = -t
                cs = 1.0 / math.sqrt(t * t + 1.0)
                sn = t * cs
                W[p, p] = W[p, p] - t * apq
                W[q, q] = W[q, q] + t * apq
                W[p, q] = 0.0
                W[q, p] = 0.0
                for r in range(m):
                    if r != p and r != q:
                        arp = W[r, p]
                        arq = W[r, q]
                        W[r, p] = cs * arp - sn * arq
                        W[p, r] = W[r, p]
                        W[r, q] = sn * arp + cs * arq
                        W[q, r] = W[r, q]
    lo = W[0, 0]
    for i in range(1, m):
        if W[i, i] < lo:
            lo = W[i, i]
    return lo


@njit(**_INLINE)
def damping_for(sigma_min, eps, lmax):
    """Variable DLS damping ``lambda^2`` (as
    [`DampedLeastSquares.damping_for`][afstik.controllers.inverse.DampedLeastSquares.damping_for])."""
    lam2 = 0.0
    if sigma_min < eps:
        r = sigma_min / eps
        lam2 = (1.0 - r * r) * (lmax * lmax)
    return lam2


@njit(**_INLINE)
def solve_inverse(kind, eps, lmax, J, b, m, n, qdd, G, W, y):
    """``qdd`` from ``J qdd = b`` (m <= n); returns the damping ``lambda^2`` used.

    ``EXACT``: ``J^-1 b`` (square) or ``J^T (J J^T)^-1 b`` (= ``J^+ b`` at full
    rank). ``DLS``: ``J^T (J J^T + lambda^2 I)^-1 b``. One LU solve either way
    (a single inlined copy keeps the loop ~25% faster, measured).
    """
    square = kind == EXACT and m == n
    lam2 = 0.0
    for i in range(m):
        y[i] = b[i]
        for j in range(m):
            if square:
                G[i, j] = J[i, j]
            else:
                acc = 0.0
                for k in range(n):
                    acc += J[i, k] * J[j, k]
                G[i, j] = acc
    if kind == DLS:
        lmin = sym_eig_min(G, m, W)
        sigma = math.sqrt(lmin) if lmin > 0.0 else 0.0
        lam2 = damping_for(sigma, eps, lmax)
        for i in range(m):
            G[i, i] = G[i, i] + lam2
    _solve_inplace(G, y, m)
    for j in range(n):
        if square:
            qdd[j] = y[j]
        else:
            acc = 0.0
            for i in range(m):
                acc += J[i, j] * y[i]
            qdd[j] = acc
    return lam2


# -- desired paths evaluated in the loop (batch runs) ---------------------------------
@njit(**_INLINE)
def traj_eval(code, P, t, m, xd, vd, ad):
    """Desired ``x_d, xd_d, xdd_d`` at time ``t`` (s) for a path code and parameters ``P``.

    ``P``: figure-eight ``(ax, ay, wx, wy)``; circle ``(cx, cy, radius, omega,
    phase)``; butterfly ``(sx, sy, cx, cy)``; ``P[7]`` is phi_d for pose tasks.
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


# -- the plant: actuator limits and measurement delay (afstik/sim/actuators.py) ----------
#: The plant-limits record of `run`: ``qd_max, qdd_max`` (n,) in rad/s and
#: rad/s^2 (``inf``: none), ``delay`` in samples (int), and the output ``counts``
#: (2, n) int64: row `SAT_QD` velocity-limit, row `SAT_QDD`
#: acceleration-limit saturations per joint. `run_batch` takes the same
#: record with a leading run axis on every field.
PlantLimits = namedtuple("PlantLimits", ["qd_max", "qdd_max", "delay", "counts"])
SAT_QD, SAT_QDD = 0, 1


@njit(**_INLINE)
def saturated_step(lim, q, qd, qdd, dt, h2, n):
    """One zero-order-hold step of ``q, qd`` under the limits of ``lim`` (in place).

    As [`ActuatorLimits.step`][afstik.sim.actuators.ActuatorLimits.step]: clip ``qdd`` to
    ``+-qdd_max``, then to ``[(-qd_max - qd) / dt, (qd_max - qd) / dt]``,
    integrate exactly with the applied value, clip ``qd`` to ``+-qd_max``.
    """
    vmax = lim.qd_max
    amax = lim.qdd_max
    for j in range(n):
        a = qdd[j]
        a0 = a
        a = max(a, -amax[j])
        a = min(a, amax[j])
        if a != a0:
            lim.counts[SAT_QDD, j] += 1
        a1 = a
        a = max(a, (-vmax[j] - qd[j]) / dt)
        a = min(a, (vmax[j] - qd[j]) / dt)
        if a != a1:
            lim.counts[SAT_QD, j] += 1
        q[j] = q[j] + dt * qd[j] + h2 * a
        v = qd[j] + dt * a
        v = max(v, -vmax[j])
        qd[j] = min(v, vmax[j])


@njit(**_INLINE)
def limits_active(lim, n):
    """True when some joint of ``lim`` has a finite velocity or acceleration limit."""
    on = False
    for j in range(n):
        if math.isfinite(lim.qd_max[j]) or math.isfinite(lim.qdd_max[j]):
            on = True
    return on


# -- the closed loop ---------------------------------------------------------------
@njit(**_JIT)
def run(
    a_m,
    off_m,
    S,
    a_p,
    off_p,
    measure,
    ctrl,
    traj_code,
    traj_p,
    XD,
    VD,
    AD,
    noise,
    q0,
    qd0,
    dt,
    n_samples,
    bound,
    record,
    Q,
    QD,
    X,
    E,
    ED,
    KP,
    KD,
    LAM,
    metrics,
    transient,
    settle_tol,
    fail,
    w_out,
    dims_n,
    dims_m,
    dims_inv,
    plant_lim,
):
    """Simulate one run; returns ``(samples computed, divergence code, axis)``.

    Robot: model lengths ``a_m`` (m), offsets ``off_m`` (rad), Jacobian scale
    ``S`` (m x n); plant ``a_p, off_p``; ``measure``: take ``x`` from the plant
    (plus ``noise[k]`` when ``noise`` has rows). Controller: the record
    ``ctrl`` (`Controller`: method, fixed gains, DLS parameters, fuzzy
    supervisor). Path: sampled arrays
    ``XD, VD, AD`` (``traj_code = -1``) or a code and parameters. With
    ``record`` the time series go to ``Q .. LAM``; the metrics always
    accumulate into ``metrics`` (rows ``M_*``). On divergence ``fail`` holds
    q, qd, qdd, e of the last step; ``w_out`` the final CSOSM integrator.
    Plant: ``plant_lim`` (`PlantLimits`) saturates ``qdd`` before the
    integration and delays the state the controller sees by ``delay`` samples
    (the initial state before that); saturation counts go to its ``counts``.
    """
    # n (joints) and m (task axes) are the lengths of the tuples dims_n, dims_m,
    # so they are compile-time constants and the small loops unroll; this
    # halves the cost of a step (measured). One compilation per (n, m).
    n = len(dims_n)
    m = len(dims_m)
    pose = m == 3
    # qt, qdt: the true state; q, qd: what the controller sees (the same arrays
    # without delay, else filled from the ring buffers hq, hqd of delay + 1 rows).
    qt = q0.copy()
    qdt = qd0.copy()
    delay = plant_lim.delay
    q = qt if delay == 0 else q0.copy()
    qd = qdt if delay == 0 else qd0.copy()
    hq = np.empty((delay + 1, n))
    hqd = np.empty((delay + 1, n))
    for r in range(delay + 1):
        for j in range(n):
            hq[r, j] = q0[j]
            hqd[r, j] = qd0[j]
    saturate = limits_active(plant_lim, n)
    for j in range(n):
        plant_lim.counts[SAT_QD, j] = 0
        plant_lim.counts[SAT_QDD, j] = 0
    qdd = np.zeros(n)
    x = np.zeros(m)
    xm = np.zeros(m)
    J = np.zeros((m, n))
    Jd = np.zeros((m, n))
    c = np.zeros(n)
    s = np.zeros(n)
    wv = np.zeros(n)
    e = np.zeros(m)
    ed = np.zeros(m)
    kp = np.zeros(m)
    kd = np.zeros(m)
    b = np.zeros(m)
    y = np.zeros(m)
    G = np.zeros((m, m))
    Wk = np.zeros((m, m))
    w_int = np.zeros(m)
    xd_k = np.zeros(m)
    vd_k = np.zeros(m)
    ad_k = np.zeros(m)
    prev_ae = np.zeros(m)
    prev_t = 0.0
    for i in range(m):
        for r in range(N_METRIC_ROWS):
            metrics[r, i] = 0.0
        metrics[M_LAST_ABOVE, i] = -1.0
    has_noise = noise.shape[0] > 0
    h2 = 0.5 * dt * dt
    method = ctrl.method
    gains = ctrl.gains
    eps = ctrl.eps
    lmax = ctrl.lmax
    # The inverse is ``len(dims_inv) - 1``. The batch passes a tuple, which makes
    # it a compile-time constant: a run-time switch made a planar2 step
    # 1.2-1.4x slower (155 -> 201 ns cik, 206 -> 289 ns rrbsi-afstik, CPU). A
    # single run passes an int64 array, which makes it a run-time value: one
    # compilation serves both inverses, and `afstik reproduce`, whose runs
    # spend ~0.2 s in this loop in all, compiles two variants instead of three
    # on a fresh machine (~6 s each; benchmarks/compile_cost.py).
    inv_kind = len(dims_inv) - 1
    fz_n, fz_kind, fz_np = ctrl.fz_n, ctrl.fz_kind, ctrl.fz_np
    fz_P, fz_V, fz_cp, fz_cd = ctrl.fz_peaks, ctrl.fz_inv, ctrl.fz_cp, ctrl.fz_cd
    fz_min, fz_crit = ctrl.fz_min, ctrl.fz_crit
    last = n_samples
    code = OK
    axis = -1
    for k in range(n_samples):
        t = k * dt
        if delay > 0:  # measurement: store this sample, see the one delay samples ago
            w_slot = k % (delay + 1)
            r_slot = (k + 1) % (delay + 1)
            for j in range(n):
                hq[w_slot, j] = qt[j]
                hqd[w_slot, j] = qdt[j]
            for j in range(n):
                q[j] = hq[r_slot, j]
                qd[j] = hqd[r_slot, j]
        if traj_code == TRAJ_ARRAYS:
            for i in range(m):
                xd_k[i] = XD[k, i]
                vd_k[i] = VD[k, i]
                ad_k[i] = AD[k, i]
        else:
            traj_eval(traj_code, traj_p, t, m, xd_k, vd_k, ad_k)
        planar_evaluate(a_m, off_m, S, q, qd, pose, xm, J, Jd, c, s, wv, n)
        if measure:
            planar_fk(a_p, off_p, q, pose, x, n)
            if has_noise:
                for i in range(m):
                    x[i] = x[i] + noise[k, i]
        else:
            for i in range(m):
                x[i] = xm[i]
        for i in range(m):
            e[i] = xd_k[i] - x[i]
            acc = 0.0
            for j in range(n):
                acc += J[i, j] * qd[j]
            ed[i] = vd_k[i] - acc
        # task-space feedback v (into b), gains kp, kd
        for i in range(m):
            if method == FUZZY:
                kp[i], kd[i] = fuzzy_gains(
                    fz_n, fz_kind, fz_np, fz_P, fz_V, fz_cp, fz_cd, fz_min, fz_crit, e[i], ed[i]
                )
            else:
                kp[i] = gains[0, i]
                kd[i] = gains[1, i]
            if method == CSOSM:
                # super-twisting on sigma = Kd e_dot + Kp e (controllers/csosm.py)
                sigma = kd[i] * ed[i] + kp[i] * e[i]
                sgn = np.sign(sigma)
                v = (kp[i] * ed[i] + gains[3, i] * math.sqrt(abs(sigma)) * sgn + w_int[i]) / kd[i]
                w_int[i] = w_int[i] + gains[2, i] * sgn * dt
            else:
                v = kd[i] * ed[i] + kp[i] * e[i]
            acc = 0.0
            for j in range(n):
                acc += Jd[i, j] * qd[j]
            b[i] = ad_k[i] + v - acc
        lam2 = solve_inverse(inv_kind, eps, lmax, J, b, m, n, qdd, G, Wk, y)
        if record:
            for j in range(n):
                Q[k, j] = qt[j]
                QD[k, j] = qdt[j]
            for i in range(m):
                E[k, i] = e[i]
                ED[k, i] = ed[i]
                X[k, i] = x[i]
                KP[k, i] = kp[i]
                KD[k, i] = kd[i]
            LAM[k] = lam2
        # metrics: trapezoidal integrals over t_0 .. t_k, max, late RMS, settling
        for i in range(m):
            ae = abs(e[i])
            if k > 0:
                h = t - prev_t
                metrics[M_IAE, i] += 0.5 * (ae + prev_ae[i]) * h
                metrics[M_ISE, i] += 0.5 * (ae * ae + prev_ae[i] * prev_ae[i]) * h
                metrics[M_ITAE, i] += 0.5 * (t * ae + prev_t * prev_ae[i]) * h
            if ae > metrics[M_MAX, i] or ae != ae:
                metrics[M_MAX, i] = ae
            if t >= transient:
                metrics[M_LATE_SQ, i] += e[i] * e[i]
                metrics[M_LATE_N, i] += 1.0
            if ae > settle_tol or ae != ae:
                metrics[M_LAST_ABOVE, i] = k
            prev_ae[i] = ae
        prev_t = t
        # divergence: one cheap test per step, the details only on failure
        tot = 0.0
        big = 0.0
        for j in range(n):
            tot += qt[j] + qdt[j] + qdd[j]
        for i in range(m):
            tot += e[i]
            big = max(big, abs(e[i]))
        if tot - tot != 0.0 or big > bound:
            code = _check(qt, qdt, qdd, e, bound, n, m)
        if code != OK:
            last = k + 1
            if code == BIG_E:
                for i in range(m):
                    if abs(e[i]) > bound:
                        axis = i
                        break
            for j in range(n):
                fail[0, j] = qt[j]
                fail[1, j] = qdt[j]
                fail[2, j] = qdd[j]
            for i in range(m):
                fail[3, i] = e[i]
            break
        if saturate:
            saturated_step(plant_lim, qt, qdt, qdd, dt, h2, n)
        else:
            for j in range(n):
                qt[j] = qt[j] + dt * qdt[j] + h2 * qdd[j]
                qdt[j] = qdt[j] + dt * qdd[j]
    for i in range(m):
        w_out[i] = w_int[i]
    return last, code, axis


@njit(**_JIT)
def _all_finite(v, n):
    for j in range(n):
        if not math.isfinite(v[j]):
            return False
    return True


# The batch's copy of the loop: the same source, compiled with FMA contraction
# (a * b + c in one rounding; metric differences ~1e-14 relative). Measured
# 5-8% less CPU per step than `run` on the 1,000-run planar2 batch
# (benchmarks/batch_throughput.py). The single-run loop stays as it is: no
# new compiled variant for `afstik reproduce`; the batch compiles this copy
# instead of its own specialisation of `run`, as before.
def _renamed(f, name):
    """A copy of the Python function ``f`` called ``name`` (its own numba cache entry)."""
    g = types.FunctionType(f.__code__, f.__globals__, name, f.__defaults__, f.__closure__)
    g.__qualname__ = name
    g.__doc__ = f.__doc__
    return g


# With NUMBA_DISABLE_JIT=1 (the coverage run) ``njit`` returns the Python
# function itself, which has no ``py_func``.
_run_batch_loop = njit(**_JIT, fastmath={"contract"})(
    _renamed(getattr(run, "py_func", run), "_run_batch_loop")
)


@njit(**_JIT)  # only called on failure: not inlined
def _check(q, qd, qdd, e, bound, n, m):
    if not _all_finite(q, n):
        return BAD_Q
    if not _all_finite(qd, n):
        return BAD_QD
    if not _all_finite(qdd, n):
        return BAD_QDD
    if not _all_finite(e, m):
        return BAD_E
    for i in range(m):
        if abs(e[i]) > bound:
            return BIG_E
    return OK


@njit(**_INLINE)
def controller_at(cb, r):
    """Run ``r``'s `Controller` record from a batch record ``cb``."""
    return Controller(
        cb.method[r], cb.gains[r], cb.eps[r], cb.lmax[r], cb.fz_n[r], cb.fz_kind[r], cb.fz_np[r],
        cb.fz_peaks[r], cb.fz_inv[r], cb.fz_cp[r], cb.fz_cd[r], cb.fz_min[r], cb.fz_crit[r],
    )  # fmt: skip


@njit(parallel=True, cache=True, error_model="numpy")
def run_batch(
    a_m,
    off_m,
    S,
    a_p,
    off_p,
    measure,
    ctrl,
    traj_code,
    traj_p,
    paths,
    path_id,
    noise,
    noise_start,
    q0,
    qd0,
    dt,
    n_samples,
    bound,
    transient,
    settle_tol,
    metrics,
    out_last,
    out_code,
    out_axis,
    dims_n,
    dims_m,
    dims_inv,
    plant_lim,
):
    """Many runs in parallel (``prange``), metrics only; every argument has a leading run axis.

    Per run ``r``: the arguments of `run` indexed by ``r``; ``ctrl`` is a
    `Controller` record whose every field has a leading run axis (each
    run has its own controller and fuzzy supervisor). The sizes and the
    inverse (``dims_n, dims_m, dims_inv``) are shared by all runs of one call. ``noise`` is
    one flat ``(rows, m)`` buffer; run ``r`` reads rows ``noise_start[r] ..`` when
    ``noise_start[r] >= 0``. Sampled paths shared by several runs are in
    ``paths[k, 0|1|2]`` (x_d, xd_d, xdd_d; shape ``(K, 3, N, m)``); run ``r``
    uses ``paths[path_id[r]]`` when ``path_id[r] >= 0`` (then
    ``traj_code[r] = -1``), else evaluates its path in the loop. Results go to
    ``metrics[r]``, ``out_last[r]``, ``out_code[r]`` and ``out_axis[r]``;
    ``plant_lim`` is a `PlantLimits` whose fields have a leading run axis
    (saturation counts to ``plant_lim.counts[r]``). Each run is the loop of
    `run`, compiled with FMA contraction (``_run_batch_loop``).
    """
    n = len(dims_n)
    m = len(dims_m)
    R = q0.shape[0]
    for r in prange(R):
        empty = np.zeros((0, m))
        if noise_start[r] >= 0:
            nz = noise[noise_start[r] : noise_start[r] + n_samples[r]]
        else:
            nz = empty
        if path_id[r] >= 0:
            px = paths[path_id[r], 0]
            pv = paths[path_id[r], 1]
            pacc = paths[path_id[r], 2]
        else:
            px = empty
            pv = empty
            pacc = empty
        fail = np.zeros((4, max(n, m)))
        w_out = np.zeros(m)
        last, code, axis = _run_batch_loop(
            a_m[r],
            off_m[r],
            S[r],
            a_p[r],
            off_p[r],
            measure[r],
            controller_at(ctrl, r),
            traj_code[r],
            traj_p[r],
            px,
            pv,
            pacc,
            nz,
            q0[r],
            qd0[r],
            dt[r],
            n_samples[r],
            bound[r],
            False,
            empty,
            empty,
            empty,
            empty,
            empty,
            empty,
            empty,
            np.zeros(0),
            metrics[r],
            transient,
            settle_tol,
            fail,
            w_out,
            dims_n,
            dims_m,
            dims_inv,
            PlantLimits(
                plant_lim.qd_max[r], plant_lim.qdd_max[r], plant_lim.delay[r], plant_lim.counts[r]
            ),
        )
        out_last[r] = last
        out_code[r] = code
        out_axis[r] = axis
