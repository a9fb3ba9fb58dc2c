"""The compiled helpers one closed-loop step is made of, written once.

The planar single run and batch (`afstik.fast.kernels`) and the URDF
step ([`afstik.fast.urdf_step`][afstik.fast.urdf_step]) are each a short loop over these: the
fuzzy gains, the tracking error, the feedback laws (CIK, CSOSM, fuzzy), the
task acceleration, the inverse (exact or DLS with variable damping) with the
null-space term, row recording, on-the-fly metrics, the divergence test and
the integration (exact zero-order hold, optionally under actuator limits and
a measurement delay). They take arrays (the fields of the records of
`afstik.fast.records`, which a kernel reads once, before its loop) and the
sizes as a `Dims` record (tuples: compile-time lengths, so the small loops
unroll; arrays in the URDF step: run-time lengths). The per-step helpers are
compiled without reference counting and inlined by LLVM (``STEP`` of
`afstik.fast.records`): a call passing arrays costs more than the work
itself, and inlining at the Numba IR level left reference-count updates on
every step (measured).

The per-axis task quantities of one step live in one array ``tk`` (T_ROWS, m):
rows ``T_X`` (measured x), ``T_E``, ``T_ED``, ``T_KP``, ``T_KD``, ``T_V``
(feedback), ``T_PREV`` (``|e|`` of the previous sample, for the metrics) and
the filtered supervisor's state (``T_FE``, ``T_FED``, ``T_FON``).

They repeat, step for step and in the same floating-point order where it
matters, what the readable path does (``fuzzy/``, ``controllers/``,
``sim/simulator.py``, ``sim/actuators.py``); the tests check the two against
each other to 1e-9. Units: rad, m, s.
"""

from __future__ import annotations

import math

import numpy as np

from afstik.fast.jit import INLINE, JIT, STEP, compiled
from afstik.fast.records import (
    BAD_E,
    BAD_Q,
    BAD_QD,
    BAD_QDD,
    BIG_E,
    CSOSM,
    DLS,
    EXACT,
    FF_GAIN,
    FF_IN,
    FUZZY,
    FZ_CRIT,
    FZ_KIND,
    FZ_MIN,
    FZ_N,
    FZ_NP,
    G_KD,
    G_KP,
    G_LAST,
    G_REF,
    G_S1,
    G_S2,
    G_TV,
    IN_ABS_E,
    IN_ABS_E_DOT,
    IN_E,
    IN_E_DOT,
    M_GN,
    M_GT0,
    M_GT1,
    M_IAE,
    M_ISE,
    M_ITAE,
    M_LAST_ABOVE,
    M_LATE_N,
    M_LATE_SQ,
    M_MAX,
    MAX_SETS,
    N_METRIC_ROWS,
    NS_CENTRING,
    OK,
    SAT_QD,
    SAT_QDD,
    T_E,
    T_ED,
    T_FE,
    T_FED,
    T_FON,
    T_KD,
    T_KP,
    T_PREV,
    T_V,
    T_X,
    TB_CD,
    TB_CP,
    TB_FILT,
    TB_INV,
    TB_PEAKS,
    Supervisor,
)


# -- fuzzy supervisor ---------------------------------------------------------------
# The supervisor is two arrays of the GainLaw record: ``meta`` (int64: FZ_N
# inputs, their kinds FZ_KIND + r, set counts FZ_NP + r, FZ_MIN, FZ_CRIT) and
# ``tab`` (4, MAX_SETS, MAX_SETS): peaks ``tab[TB_PEAKS, r, k]``, inverse cell
# widths ``tab[TB_INV, r, k]``, per-rule Kp and Kd centres ``tab[TB_CP]``,
# ``tab[TB_CD]`` (row 0 for one input). `supervisor_of` reads ``meta`` and the
# scalars of ``tab`` once into a `Supervisor` record; `gains_of` is the law.
@compiled(INLINE)
def supervisor_of(meta, tab):
    """The `Supervisor` record of ``meta``, ``tab`` (read once, before a loop over points)."""
    n0 = meta[FZ_NP]
    n1 = meta[FZ_NP + 1]
    return Supervisor(
        tab,
        meta[FZ_N],
        (meta[FZ_KIND], meta[FZ_KIND + 1]),
        (n0, n1),
        (tab[TB_PEAKS, 0, 0], tab[TB_PEAKS, 1, 0]),
        (tab[TB_PEAKS, 0, n0 - 1], tab[TB_PEAKS, 1, n1 - 1]),
        (tab[TB_INV, 0, 0], tab[TB_INV, 1, 0]),
        meta[FZ_MIN] != 0,
        meta[FZ_CRIT] != 0,
    )


@compiled(INLINE)
def _fz_input(kind, lo, hi, e, ed):
    """A fuzzy input (kind ``kind``) from ``e, e_dot``, clipped to its first and last peak.

    As [`FuzzyInput.value`][afstik.fuzzy.spec.FuzzyInput.value]; ``d = min(|e|, hi) -
    min(|e_dot|, -lo)``.
    """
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


@compiled(INLINE)
def _locate(tab, r, x, n, lo, inv0):
    """Cell ``k`` with ``P[k] <= x < P[k+1]`` (last cell: ``<=``) of input ``r``, ``x`` clipped.

    Guessed from the first cell's width (exact for uniform partitions), then
    corrected; the same cell as ``searchsorted(P[:n], x, "right") - 1``.
    (Rows are indexed, never sliced: a slice is a new array, and its reference
    counting in the loop cost 2x, measured.)
    """
    last = n - 2
    k = int((x - lo) * inv0)
    k = min(max(k, 0), last)
    while k > 0 and x < tab[TB_PEAKS, r, k]:
        k -= 1
    while k < last and x >= tab[TB_PEAKS, r, k + 1]:
        k += 1
    return k


@compiled(INLINE)
def _memberships(sup, r, e, ed):
    """``(k, mu_k, mu_k+1)``: the cell and the two live triangles of input ``r`` (a constant)."""
    tab = sup.tab
    n = sup.n_sets[r]
    lo = sup.lo[r]
    x = _fz_input(sup.kind[r], lo, sup.hi[r], e, ed)
    k = _locate(tab, r, x, n, lo, sup.inv0[r])
    d0 = x - tab[TB_PEAKS, r, k]
    d1 = x - tab[TB_PEAKS, r, k + 1]
    # The readable path's formula: max(min(1 + d / w_left, 1 - d / w_right), 0).
    inv = tab[TB_INV, r, k]
    mu0 = 1.0 - d0 * inv
    mu1 = 1.0 + d1 * inv
    return k, max(mu0, 0.0), max(mu1, 0.0)


@compiled(INLINE)
def gains_of(sup, e, ed):
    """Gains ``(kp, kd)`` of one axis from a `Supervisor` record.

    Centre average over the rules that fire (at most 2 for one input, 4 for
    two): every other rule has zero strength and adds nothing. (Inlined
    helpers keep a single ``return``: several returns made this loop 7x
    slower, measured.)
    """
    tab = sup.tab
    i, a0, a1 = _memberships(sup, 0, e, ed)
    if sup.n_in == 1:
        den = a0 + a1
        kp = (a0 * tab[TB_CP, 0, i] + a1 * tab[TB_CP, 0, i + 1]) / den
        kd = (a0 * tab[TB_CD, 0, i] + a1 * tab[TB_CD, 0, i + 1]) / den
    else:
        j, b0, b1 = _memberships(sup, 1, e, ed)
        if sup.tmin:
            w00, w01, w10, w11 = min(a0, b0), min(a0, b1), min(a1, b0), min(a1, b1)
        else:
            w00, w01, w10, w11 = a0 * b0, a0 * b1, a1 * b0, a1 * b1
        den = w00 + w01 + w10 + w11
        kp = (w00 * tab[TB_CP, i, j] + w01 * tab[TB_CP, i, j + 1] + w10 * tab[TB_CP, i + 1, j]
              + w11 * tab[TB_CP, i + 1, j + 1]) / den  # fmt: skip
        kd = (w00 * tab[TB_CD, i, j] + w01 * tab[TB_CD, i, j + 1] + w10 * tab[TB_CD, i + 1, j]
              + w11 * tab[TB_CD, i + 1, j + 1]) / den  # fmt: skip
    if sup.crit:
        kd = 2.0 * math.sqrt(kp)
    return kp, kd


@compiled(INLINE)
def fuzzy_gains(meta, tab, e, ed):
    """Gains ``(kp, kd)`` of one axis from a supervisor's ``meta`` and ``tab`` (above).

    `gains_of` of `supervisor_of`: a loop over many points builds the record
    once, before it, instead (`fuzzy_gains_many`).
    """
    return gains_of(supervisor_of(meta, tab), e, ed)


# What the feedback calls: the same function as a step helper of its own
# (no reference counting, inlined by LLVM).
_fuzzy_gains_call = compiled(STEP)(getattr(gains_of, "py_func", gains_of))


@compiled(INLINE)
def _dense_mu(tab, r, x, n, out):
    """Every triangle's membership of ``x`` in input ``r`` (the readable path's formula)."""
    for k in range(n):
        d = x - tab[TB_PEAKS, r, k]
        il = tab[TB_INV, r, k - 1] if k > 0 else 0.0
        ir = tab[TB_INV, r, k] if k < n - 1 else 0.0
        out[k] = max(min(1.0 + d * il, 1.0 - d * ir), 0.0)


@compiled(INLINE)
def fuzzy_gains_dense(meta, tab, e, ed, mua, mub):
    """As `fuzzy_gains`, but evaluating every rule of the base (49, 16 or 7).

    This is the textbook cost model behind the paper's complexity claim; the
    simulation uses `fuzzy_gains`. ``mua, mub``: scratch buffers.
    """
    n0 = meta[FZ_NP]
    x0 = _fz_input(meta[FZ_KIND], tab[TB_PEAKS, 0, 0], tab[TB_PEAKS, 0, n0 - 1], e, ed)
    _dense_mu(tab, 0, x0, n0, mua)
    num_p = 0.0
    num_d = 0.0
    den = 0.0
    if meta[FZ_N] == 1:
        for k in range(n0):
            num_p += mua[k] * tab[TB_CP, 0, k]
            num_d += mua[k] * tab[TB_CD, 0, k]
            den += mua[k]
    else:
        n1 = meta[FZ_NP + 1]
        x1 = _fz_input(meta[FZ_KIND + 1], tab[TB_PEAKS, 1, 0], tab[TB_PEAKS, 1, n1 - 1], e, ed)
        _dense_mu(tab, 1, x1, n1, mub)
        for i in range(n0):
            for j in range(n1):
                w = min(mua[i], mub[j]) if meta[FZ_MIN] else mua[i] * mub[j]
                num_p += w * tab[TB_CP, i, j]
                num_d += w * tab[TB_CD, i, j]
                den += w
    kp = num_p / den
    kd = 2.0 * math.sqrt(kp) if meta[FZ_CRIT] else num_d / den
    return kp, kd


@compiled(JIT)
def fuzzy_gains_many(law, e, ed, kp, kd):
    """`fuzzy_gains` of a `GainLaw` over arrays ``e``, ``ed``, into ``kp``, ``kd``.

    The `Supervisor` record is built once, and its input count is made a
    constant of the loop (one loop per count): read from ``meta`` at every
    point, with both rule-base bodies in the loop, the 7-rule evaluation cost
    about 20 ns per point; with the count constant about 9 (measured). The
    other fields (kinds, t-norm, kd mode) are loop invariants LLVM unswitches.
    """
    s = supervisor_of(law.fz_meta, law.fz_tab)
    if s.n_in == 1:
        _points(_with_inputs(s, 1), e, ed, kp, kd)
    else:
        _points(_with_inputs(s, 2), e, ed, kp, kd)


@compiled(INLINE)
def _with_inputs(sup, n_in):
    """``sup`` with its input count ``n_in`` (a literal at the call: a constant of the loop)."""
    return Supervisor(
        sup.tab, n_in, sup.kind, sup.n_sets, sup.lo, sup.hi, sup.inv0, sup.tmin, sup.crit
    )


@compiled(INLINE)
def _points(sup, e, ed, kp, kd):
    """`gains_of` over arrays ``e``, ``ed``, into ``kp``, ``kd``."""
    for k in range(e.size):
        kp[k], kd[k] = gains_of(sup, e[k], ed[k])


@compiled(JIT)
def fuzzy_gains_dense_many(law, e, ed, kp, kd):
    """`fuzzy_gains_dense` over arrays ``e``, ``ed``, into ``kp``, ``kd``."""
    meta = law.fz_meta
    tab = law.fz_tab
    mua = np.empty(MAX_SETS)
    mub = np.empty(MAX_SETS)
    for k in range(e.size):
        kp[k], kd[k] = fuzzy_gains_dense(meta, tab, e[k], ed[k], mua, mub)


# -- linear algebra ------------------------------------------------------------------
@compiled(INLINE)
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


@compiled(INLINE)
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


@compiled(INLINE)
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


@compiled(INLINE)
def damping_for(sigma_min, eps, lmax):
    """Variable DLS damping ``lambda^2`` (as
    [`DampedLeastSquares.damping_for`][afstik.controllers.inverse.DampedLeastSquares.damping_for])."""
    lam2 = 0.0
    if sigma_min < eps:
        r = sigma_min / eps
        lam2 = (1.0 - r * r) * (lmax * lmax)
    return lam2


@compiled(INLINE)
def dls_damping(G, m, eps, lmax, W):
    """Variable DLS damping ``lambda^2`` of ``G = J J^T`` (m x m; ``W``: scratch).

    Above 2 axes a Cholesky test of ``G - eps^2 I`` first: when it succeeds,
    ``sigma_min > eps`` and no eigenvalue is needed.
    """
    lam2 = 0.0
    if m == 2 or not _no_damping_needed(G, m, eps, W):
        lmin = sym_eig_min(G, m, W)
        sigma_min = math.sqrt(lmin) if lmin > 0.0 else 0.0
        lam2 = damping_for(sigma_min, eps, lmax)
    return lam2


@compiled(INLINE)
def _no_damping_needed(G, m, eps, W):
    """True if ``G - eps^2 I`` is positive definite (Cholesky succeeds): ``sigma_min > eps``."""
    e2 = eps * eps
    ok = True
    for i in range(m):
        for j in range(m):
            W[i, j] = G[i, j]
        W[i, i] = W[i, i] - e2
    for j in range(m):
        if ok:
            d = W[j, j]
            for k in range(j):
                d -= W[j, k] * W[j, k]
            if d <= 0.0:
                ok = False
            else:
                d = math.sqrt(d)
                W[j, j] = d
                for i in range(j + 1, m):
                    acc = W[i, j]
                    for k in range(j):
                        acc -= W[i, k] * W[j, k]
                    W[i, j] = acc / d
    return ok


# -- the step -------------------------------------------------------------------------
@compiled(STEP)
def tracking_error(x, xd, vd, J, qd, tk, dims):
    """``e = x_d - x`` and ``e_dot = xd_d - J qd`` into ``tk`` (and ``x`` into its row T_X)."""
    n = len(dims.n)
    m = len(dims.m)
    for i in range(m):
        tk[T_X, i] = x[i]
        tk[T_E, i] = xd[i] - x[i]
        acc = 0.0
        for j in range(n):
            acc += J[i, j] * qd[j]
        tk[T_ED, i] = vd[i] - acc


@compiled(STEP)
def feedback(method, gains, meta, tab, tk, w_int, dt, dims):
    """Gains ``kp, kd`` and the task-space feedback ``v`` of every axis (rows of ``tk``).

    CIK and the fuzzy methods (``meta``, ``tab``: the supervisor): ``v = kd
    e_dot + kp e`` (``controllers/cik.py``, ``controllers/fuzzy.py``);
    CSOSM-AIK: the super-twisting reconstruction on ``sigma = kd e_dot + kp
    e`` (``controllers/csosm.py``), whose integrator ``w_int`` advances by ``dt``.
    ``gains`` (4, m): kp, kd, ki, k1.

    A filtered supervisor (``tab[TB_PEAKS, TB_FILT]``: the factors ``alpha``,
    0 when off) low-passes its inputs into rows ``T_FE``, ``T_FED`` and its
    gains in rows ``T_KP``, ``T_KD`` (the previous step's), ``y += alpha (u -
    y)``; the first sample of a fresh ``tk`` (``T_FON`` 0) initialises both,
    as ``controllers/fuzzy.py`` does. Off, the step is the unfiltered one.
    """
    a_in = tab[TB_PEAKS, TB_FILT, FF_IN]
    a_gain = tab[TB_PEAKS, TB_FILT, FF_GAIN]
    first = tk[T_FON, 0] == 0.0
    sup = supervisor_of(meta, tab)
    for i in range(len(dims.m)):
        e = tk[T_E, i]
        ed = tk[T_ED, i]
        if method == FUZZY:
            ue = e
            ued = ed
            if a_in > 0.0:
                if not first:
                    ue = tk[T_FE, i] + a_in * (e - tk[T_FE, i])
                    ued = tk[T_FED, i] + a_in * (ed - tk[T_FED, i])
                tk[T_FE, i] = ue
                tk[T_FED, i] = ued
            kp, kd = _fuzzy_gains_call(sup, ue, ued)
            if a_gain > 0.0 and not first:
                kp = tk[T_KP, i] + a_gain * (kp - tk[T_KP, i])
                kd = tk[T_KD, i] + a_gain * (kd - tk[T_KD, i])
        else:
            kp = gains[0, i]
            kd = gains[1, i]
        if method == CSOSM:
            sigma = kd * ed + kp * e
            sgn = np.sign(sigma)
            v = (kp * ed + gains[3, i] * math.sqrt(abs(sigma)) * sgn + w_int[i]) / kd
            w_int[i] = w_int[i] + gains[2, i] * sgn * dt
        else:
            v = kd * ed + kp * e
        tk[T_KP, i] = kp
        tk[T_KD, i] = kd
        tk[T_V, i] = v
    tk[T_FON, 0] = 1.0


@compiled(STEP)
def task_accel(ad, Jd, qd, tk, b, dims):
    """The right-hand side ``b = xdd_d + v - Jdot qd`` of ``J qdd = b``."""
    n = len(dims.n)
    m = len(dims.m)
    for i in range(m):
        acc = 0.0
        for j in range(n):
            acc += Jd[i, j] * qd[j]
        b[i] = ad[i] + tk[T_V, i] - acc


@compiled(STEP)
def normal_equations(kind, eps, lmax, J, G, W, dims):
    """``G``: ``J`` (square, exact) or ``J J^T + lambda^2 I``; returns lambda^2 (DLS, else 0).

    ``EXACT``: ``J^-1 b`` (square) or ``J^T (J J^T)^-1 b`` (= ``J^+ b`` at full
    rank) follows from `back_substitute`; ``DLS``: ``J^T (J J^T +
    lambda^2 I)^-1 b`` with the variable damping of `dls_damping`.
    """
    n = len(dims.n)
    m = len(dims.m)
    square = kind == EXACT and m == n
    for i in range(m):
        for j in range(m):
            if square:
                G[i, j] = J[i, j]
            else:
                acc = 0.0
                for k in range(n):
                    acc += J[i, k] * J[j, k]
                G[i, j] = acc
    lam2 = 0.0
    if kind == DLS:
        lam2 = dls_damping(G, m, eps, lmax, W)
        for i in range(m):
            G[i, i] = G[i, i] + lam2
    return lam2


@compiled(STEP)
def back_substitute(kind, J, G, b, y, qdd, dims):
    """``qdd`` from ``G`` of `normal_equations`: ``y = G^-1 b`` (one LU), ``qdd = J^T y``.

    (``qdd = y`` when ``J`` is square and the inverse exact.)
    """
    n = len(dims.n)
    m = len(dims.m)
    for i in range(m):
        y[i] = b[i]
    _solve_inplace(G, y, m)
    square = kind == EXACT and m == n
    for j in range(n):
        if square:
            qdd[j] = y[j]
        else:
            acc = 0.0
            for i in range(m):
                acc += J[i, j] * y[i]
            qdd[j] = acc


@compiled(STEP)
def nullspace_task(kind, gains, vecs, q, qd, J, a0, a1):
    """``a0 = qdd_0`` of the secondary task (controllers/nullspace.py) and ``a1 = J qdd_0``.

    ``kind`` (NS_CENTRING or NS_LIMITS), ``gains`` (kp in 1/s^2, kd in 1/s),
    ``vecs`` (4, n): the centre, lower and upper limits and the margin.
    """
    n = q.size
    kp = gains[0]
    kd = gains[1]
    if kind == NS_CENTRING:
        for j in range(n):
            a0[j] = kp * (vecs[0, j] - q[j]) - kd * qd[j]
    else:
        for j in range(n):
            mg = vecs[3, j]
            d_lo = max(q[j] - vecs[1, j], 1e-3 * mg)
            d_hi = max(vecs[2, j] - q[j], 1e-3 * mg)
            push = 0.0
            if d_lo < mg:
                push += mg * (mg / d_lo - 1.0)
            if d_hi < mg:
                push -= mg * (mg / d_hi - 1.0)
            a0[j] = kp * push - kd * qd[j]
    for i in range(a1.size):
        acc = 0.0
        for j in range(n):
            acc += J[i, j] * a0[j]
        a1[i] = acc


@compiled(STEP)
def nullspace_solve(G, W, a1, m):
    """``a1 <- G^-1 a1`` on a copy ``W`` of ``G`` (before `back_substitute` factorises G)."""
    for i in range(m):
        for j in range(m):
            W[i, j] = G[i, j]
    _solve_inplace(W, a1, m)


@compiled(STEP)
def nullspace_add(J, a0, a1, qdd, m, n):
    """``qdd += (I - J^T G^-1 J) qdd_0`` with ``a0 = qdd_0`` and ``a1 = G^-1 J qdd_0``."""
    for j in range(n):
        acc = 0.0
        for i in range(m):
            acc += J[i, j] * a1[i]
        qdd[j] = qdd[j] + (a0[j] - acc)


@compiled(STEP)
def record_row(rec, k, q, qd, tk, lam2, dims):
    """Row ``k`` of the `Recording` ``rec``: state, x, e, e_dot, gains, damping."""
    QQ, XE, LAM = rec.QQ, rec.XE, rec.LAM
    for j in range(len(dims.n)):
        QQ[0, k, j] = q[j]
        QQ[1, k, j] = qd[j]
    for i in range(len(dims.m)):
        XE[0, k, i] = tk[T_X, i]
        XE[1, k, i] = tk[T_E, i]
        XE[2, k, i] = tk[T_ED, i]
        XE[3, k, i] = tk[T_KP, i]
        XE[4, k, i] = tk[T_KD, i]
    LAM[k] = lam2


@compiled(STEP)
def accumulate_metrics(M, transient, settle_tol, tk, k, t, prev_t, dims):
    """Add sample ``k`` (time ``t``, s) to the on-the-fly metrics ``M`` (rows ``M_*``).

    Trapezoidal IAE, ISE, ITAE over ``t_0 .. t_k``, the largest ``|e|``, the
    squares after ``transient`` (late RMS) and the last sample outside the
    band ``settle_tol`` (``afstik.sim.metrics.tracking_metrics``); ``tk``
    row T_PREV holds ``|e|`` of the previous sample (updated).
    """
    for i in range(len(dims.m)):
        e = tk[T_E, i]
        ae = abs(e)
        pa = tk[T_PREV, i]
        if k > 0:
            h = t - prev_t
            M[M_IAE, i] += 0.5 * (ae + pa) * h
            M[M_ISE, i] += 0.5 * (ae * ae + pa * pa) * h
            M[M_ITAE, i] += 0.5 * (t * ae + prev_t * pa) * h
        if ae > M[M_MAX, i] or ae != ae:
            M[M_MAX, i] = ae
        if t >= transient:
            M[M_LATE_SQ, i] += e * e
            M[M_LATE_N, i] += 1.0
        if ae > settle_tol or ae != ae:
            M[M_LAST_ABOVE, i] = k
        tk[T_PREV, i] = ae


@compiled(STEP)
def accumulate_gain_metrics(M, transient, tk, t, dims):
    """Add the gains of a sample at time ``t`` (s) to rows ``M_GN..`` of ``M`` after ``transient``.

    What [`gain_metrics`][afstik.sim.metrics.gain_metrics] computes from the
    recorded gains: sums of ``K - K_first`` and of its square (shifted, so
    that fixed gains give a standard deviation of exactly 0) and the total
    variation ``sum |K_k - K_{k-1}|``, with the count and the first and last
    sample time (`gain_stats` turns them into the metrics).
    """
    if t >= transient:
        for i in range(len(dims.m)):
            first = M[M_GN, i] == 0.0
            if first:
                M[M_GT0, i] = t
            for g, row in ((G_KP, T_KP), (G_KD, T_KD)):
                k = tk[row, i]
                if first:
                    M[g + G_REF, i] = k
                else:
                    M[g + G_TV, i] += abs(k - M[g + G_LAST, i])
                d = k - M[g + G_REF, i]
                M[g + G_S1, i] += d
                M[g + G_S2, i] += d * d
                M[g + G_LAST, i] = k
            M[M_GT1, i] = t
            M[M_GN, i] += 1.0


def gain_stats(M, i: int) -> dict[str, float]:
    """``kp_sd``, ``kp_tv_per_s``, ``kd_sd``, ``kd_tv_per_s`` of axis ``i`` from the sums of
    `accumulate_gain_metrics` (plain Python: once per run)."""
    n = float(M[M_GN, i])
    span = float(M[M_GT1, i] - M[M_GT0, i])
    out = {}
    for key, g in (("kp", G_KP), ("kd", G_KD)):
        if n > 0:
            mean = M[g + G_S1, i] / n
            out[f"{key}_sd"] = math.sqrt(max(M[g + G_S2, i] / n - mean * mean, 0.0))
        else:
            out[f"{key}_sd"] = math.nan
        out[f"{key}_tv_per_s"] = float(M[g + G_TV, i]) / span if n > 1 and span > 0 else math.nan
    return out


@compiled(INLINE)
def reset_metrics(M, m):
    """Zero the metrics buffer (no sample outside the settling band yet: -1)."""
    for i in range(m):
        for r in range(N_METRIC_ROWS):
            M[r, i] = 0.0
        M[M_LAST_ABOVE, i] = -1.0


@compiled(STEP)
def divergence(q, qd, qdd, tk, bound, fail, dims):
    """True when the step diverged; then q, qd, qdd, e go to ``fail``.

    One cheap test per step (a sum is finite, the largest ``|e|`` within the
    bound); the caller takes the code from `first_failure` on failure
    only (as the readable path's ``_divergence``).
    """
    n = len(dims.n)
    m = len(dims.m)
    tot = 0.0
    big = 0.0
    for j in range(n):
        tot += q[j] + qd[j] + qdd[j]
    for i in range(m):
        tot += tk[T_E, i]
        big = max(big, abs(tk[T_E, i]))
    bad = tot - tot != 0.0 or big > bound
    if bad:
        for j in range(n):
            fail[0, j] = q[j]
            fail[1, j] = qd[j]
            fail[2, j] = qdd[j]
        for i in range(m):
            fail[3, i] = tk[T_E, i]
    return bad


@compiled(JIT)  # only called on failure: not inlined
def first_failure(fail, bound, n, m):
    """The divergence code (``BAD_*``, ``BIG_E``; ``OK``: none) of the rows q, qd, qdd, e."""
    code = OK
    for r, bad in ((0, BAD_Q), (1, BAD_QD), (2, BAD_QDD), (3, BAD_E)):
        for j in range(m if r == 3 else n):
            if code == OK and not math.isfinite(fail[r, j]):
                code = bad
    if code == OK:
        for i in range(m):
            if abs(fail[3, i]) > bound:
                code = BIG_E
    return code


@compiled(JIT)  # only called on failure
def big_axis(fail, bound, m):
    """The first axis with ``|e| > bound`` in the ``fail`` rows, else -1."""
    for i in range(m):
        if abs(fail[3, i]) > bound:
            return i
    return -1


# -- integration: zero-order hold, actuator limits, measurement delay ------------------
@compiled(STEP)
def hold(q, qd, qdd, dt, dims):
    """One exact zero-order-hold step of ``q, qd`` under a constant ``qdd`` (in place)."""
    h2 = 0.5 * dt * dt
    for j in range(len(dims.n)):
        q[j] = q[j] + dt * qd[j] + h2 * qdd[j]
        qd[j] = qd[j] + dt * qdd[j]


@compiled(STEP)
def saturated_accel(qd_max, qdd_max, counts, qd, a, dt, j):
    """The applied acceleration of joint ``j`` for the commanded ``a`` at velocity ``qd[j]``.

    As [`ActuatorLimits.saturate`][afstik.sim.actuators.ActuatorLimits.saturate]: ``a``
    clipped to ``+-qdd_max``, then to ``[(-qd_max - qd) / dt, (qd_max - qd) / dt]``
    (rad/s^2); each change counts one in ``counts`` (rows SAT_QDD, SAT_QD). The
    zero-order hold (`saturated_step`) and the MuJoCo loop, whose torque layer realises
    the applied value, share it.
    """
    a0 = a
    a = max(a, -qdd_max[j])
    a = min(a, qdd_max[j])
    if a != a0:
        counts[SAT_QDD, j] += 1
    a1 = a
    a = max(a, (-qd_max[j] - qd[j]) / dt)
    a = min(a, (qd_max[j] - qd[j]) / dt)
    if a != a1:
        counts[SAT_QD, j] += 1
    return a


@compiled(STEP)
def saturated_step(qd_max, qdd_max, counts, q, qd, qdd, dt, dims):
    """One zero-order-hold step of ``q, qd`` under actuator limits (in place).

    As [`ActuatorLimits.step`][afstik.sim.actuators.ActuatorLimits.step]: clip ``qdd`` to
    ``+-qdd_max``, then to ``[(-qd_max - qd) / dt, (qd_max - qd) / dt]``,
    integrate exactly with the applied value, clip ``qd`` to ``+-qd_max``;
    ``counts`` (rows SAT_QD, SAT_QDD) counts the saturations per joint.
    """
    h2 = 0.5 * dt * dt
    for j in range(len(dims.n)):
        a = saturated_accel(qd_max, qdd_max, counts, qd, qdd[j], dt, j)
        q[j] = q[j] + dt * qd[j] + h2 * a
        v = qd[j] + dt * a
        v = max(v, -qd_max[j])
        qd[j] = min(v, qd_max[j])


@compiled(INLINE)
def limits_active(qd_max, qdd_max, n):
    """True when some joint has a finite velocity or acceleration limit."""
    on = False
    for j in range(n):
        if math.isfinite(qd_max[j]) or math.isfinite(qdd_max[j]):
            on = True
    return on


@compiled(INLINE)
def delay_ring(q0, qd0, delay, n):
    """Ring buffers ``(hq, hqd)`` of ``delay + 1`` rows, filled with the initial state."""
    hq = np.empty((delay + 1, n))
    hqd = np.empty((delay + 1, n))
    for r in range(delay + 1):
        for j in range(n):
            hq[r, j] = q0[j]
            hqd[r, j] = qd0[j]
    return hq, hqd


@compiled(STEP)
def delayed_state(hq, hqd, qt, qdt, q, qd, k, dims):
    """Store the true state of sample ``k``; ``q, qd`` <- the one ``delay`` samples ago."""
    rows = hq.shape[0]
    w_slot = k % rows
    r_slot = (k + 1) % rows
    n = len(dims.n)
    for j in range(n):
        hq[w_slot, j] = qt[j]
        hqd[w_slot, j] = qdt[j]
    for j in range(n):
        q[j] = hq[r_slot, j]
        qd[j] = hqd[r_slot, j]
