"""The compiled helpers one closed-loop step is made of, written once.

The planar single run and batch (:mod:`afstik.fast.kernels`) and the URDF
step (:mod:`afstik.fast.urdf_step`) are each a short loop over these: the
fuzzy gains, the tracking error, the feedback laws (CIK, CSOSM, fuzzy), the
task acceleration, the inverse (exact or DLS with variable damping) with the
null-space term, row recording, on-the-fly metrics, the divergence test and
the integration (exact zero-order hold, optionally under actuator limits and
a measurement delay). They take the records of :mod:`afstik.fast.records`
and are inlined into the loops (a call passing arrays costs more than the
work itself).

They repeat, step for step and in the same floating-point order where it
matters, what the readable path does (``fuzzy/``, ``controllers/``,
``sim/simulator.py``, ``sim/actuators.py``); the tests check the two against
each other to 1e-9. Units: rad, m, s.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from afstik.fast.records import (
    BAD_E,
    BAD_Q,
    BAD_QD,
    BAD_QDD,
    BIG_E,
    CSOSM,
    DLS,
    EXACT,
    FUZZY,
    IN_ABS_E,
    IN_ABS_E_DOT,
    IN_E,
    IN_E_DOT,
    INLINE,
    JIT,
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
    NS_NONE,
    OK,
    SAT_QD,
    SAT_QDD,
    Work,
)

_JIT = JIT
_INLINE = INLINE


# -- fuzzy supervisor ---------------------------------------------------------------
@njit(**_INLINE)
def _fz_input(kind, P, r, n, e, ed):
    """Fuzzy input ``r`` (kind ``kind``) from ``e, e_dot``, clipped to ``[P[r, 0], P[r, n-1]]``.

    As :meth:`afstik.fuzzy.spec.FuzzyInput.value`; ``d = min(|e|, P[r, n-1]) -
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
def fuzzy_gains(law, e, ed):
    """Gains ``(kp, kd)`` of one axis from the fuzzy fields of a :data:`GainLaw` record.

    Centre average over the rules that fire (at most 2 for one input, 4 for
    two): every other rule has zero strength and adds nothing. (Inlined
    helpers keep a single ``return``: several returns made this loop 7x
    slower, measured.)
    """
    P = law.fz_peaks
    V = law.fz_inv
    Cp = law.fz_cp
    Cd = law.fz_cd
    n0 = law.fz_np[0]
    x0 = _fz_input(law.fz_kind[0], P, 0, n0, e, ed)
    i, a0, a1 = _memberships(P, V, 0, x0, n0)
    if law.fz_n == 1:
        den = a0 + a1
        kp = (a0 * Cp[0, i] + a1 * Cp[0, i + 1]) / den
        kd = (a0 * Cd[0, i] + a1 * Cd[0, i + 1]) / den
    else:
        n1 = law.fz_np[1]
        x1 = _fz_input(law.fz_kind[1], P, 1, n1, e, ed)
        j, b0, b1 = _memberships(P, V, 1, x1, n1)
        if law.fz_min:
            w00, w01, w10, w11 = min(a0, b0), min(a0, b1), min(a1, b0), min(a1, b1)
        else:
            w00, w01, w10, w11 = a0 * b0, a0 * b1, a1 * b0, a1 * b1
        den = w00 + w01 + w10 + w11
        kp = (w00 * Cp[i, j] + w01 * Cp[i, j + 1] + w10 * Cp[i + 1, j]
              + w11 * Cp[i + 1, j + 1]) / den  # fmt: skip
        kd = (w00 * Cd[i, j] + w01 * Cd[i, j + 1] + w10 * Cd[i + 1, j]
              + w11 * Cd[i + 1, j + 1]) / den  # fmt: skip
    if law.fz_crit:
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
    """As :func:`fuzzy_gains`, but evaluating every rule of the base (49, 16 or 7).

    This is the textbook cost model behind the paper's complexity claim; the
    simulation uses :func:`fuzzy_gains`. ``mua, mub``: scratch buffers.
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
    """:func:`fuzzy_gains` over arrays ``e``, ``ed`` (any length), into ``kp``, ``kd``."""
    for k in range(e.size):
        kp[k], kd[k] = fuzzy_gains(c, e[k], ed[k])


@njit(**_JIT)
def fuzzy_gains_dense_many(c, e, ed, kp, kd):
    """:func:`fuzzy_gains_dense` over arrays ``e``, ``ed``, into ``kp``, ``kd``."""
    mua = np.empty(MAX_SETS)
    mub = np.empty(MAX_SETS)
    for k in range(e.size):
        kp[k], kd[k] = fuzzy_gains_dense(c, e[k], ed[k], mua, mub)



# -- linear algebra ------------------------------------------------------------------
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
    """Variable DLS damping ``lambda^2`` (as :meth:`DampedLeastSquares.damping_for`)."""
    lam2 = 0.0
    if sigma_min < eps:
        r = sigma_min / eps
        lam2 = (1.0 - r * r) * (lmax * lmax)
    return lam2




@njit(**_INLINE)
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


@njit(**_INLINE)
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
@njit(**_INLINE)
def new_work(n, m):
    """Zeroed :data:`~afstik.fast.records.Work` for ``n`` joints and ``m`` task axes."""
    return Work(
        np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m),
        np.zeros(m), np.zeros(m), np.zeros(m), np.zeros((m, n)), np.zeros((m, n)),
        np.zeros((m, m)), np.zeros((m, m)), np.zeros(m), np.zeros(m), np.zeros(n),
        np.zeros(m), np.zeros(n), np.zeros(m),
    )  # fmt: skip


@njit(**_INLINE)
def tracking_error(w, qd, m, n):
    """``e = x_d - x`` and ``e_dot = xd_d - J qd`` into ``w.e``, ``w.ed``."""
    x, xd, vd, e, ed, J = w.x, w.xd, w.vd, w.e, w.ed, w.J
    for i in range(m):
        e[i] = xd[i] - x[i]
        acc = 0.0
        for j in range(n):
            acc += J[i, j] * qd[j]
        ed[i] = vd[i] - acc


@njit(**_INLINE)
def feedback(law, w, dt, m):
    """Gains ``kp, kd`` and the task-space feedback ``v`` of every axis (``w``).

    CIK and the fuzzy methods: ``v = kd e_dot + kp e`` (``controllers/cik.py``,
    ``controllers/fuzzy.py``); CSOSM-AIK: the super-twisting reconstruction on
    ``sigma = kd e_dot + kp e`` (``controllers/csosm.py``), whose integrator
    ``w.w_int`` advances by ``dt``.
    """
    method = law.method
    gains = law.gains
    e, ed, kp, kd, v, w_int = w.e, w.ed, w.kp, w.kd, w.v, w.w_int
    for i in range(m):
        if method == FUZZY:
            kp[i], kd[i] = fuzzy_gains(law, e[i], ed[i])
        else:
            kp[i] = gains[0, i]
            kd[i] = gains[1, i]
        if method == CSOSM:
            sigma = kd[i] * ed[i] + kp[i] * e[i]
            sgn = np.sign(sigma)
            v[i] = (kp[i] * ed[i] + gains[3, i] * math.sqrt(abs(sigma)) * sgn + w_int[i]) / kd[i]
            w_int[i] = w_int[i] + gains[2, i] * sgn * dt
        else:
            v[i] = kd[i] * ed[i] + kp[i] * e[i]


@njit(**_INLINE)
def task_accel(w, qd, m, n):
    """The right-hand side ``b = xdd_d + v - Jdot qd`` of ``J qdd = b`` into ``w.b``."""
    ad, v, b, Jd = w.ad, w.v, w.b, w.Jd
    for i in range(m):
        acc = 0.0
        for j in range(n):
            acc += Jd[i, j] * qd[j]
        b[i] = ad[i] + v[i] - acc


@njit(**_INLINE)
def _normal_equations(kind, law, w, m, n):
    """``G`` (``J`` if square exact, else ``J J^T + lambda^2 I``), ``y = b``; returns lambda^2."""
    J, G, y, b = w.J, w.G, w.y, w.b
    square = kind == EXACT and m == n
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
    lam2 = 0.0
    if kind == DLS:
        lam2 = dls_damping(G, m, law.eps, law.lmax, w.W)
        for i in range(m):
            G[i, i] = G[i, i] + lam2
    return lam2


@njit(**_INLINE)
def _nullspace_task(ns, q, qd, w, m, n):
    """``a0 = qdd_0`` of the secondary task (controllers/nullspace.py), ``a1 = G^-1 J qdd_0``."""
    a0, a1, J, G, W = w.a0, w.a1, w.J, w.G, w.W
    if ns.kind == NS_CENTRING:
        for j in range(n):
            a0[j] = ns.kp * (ns.c[j] - q[j]) - ns.kd * qd[j]
    else:
        for j in range(n):
            mg = ns.margin[j]
            d_lo = max(q[j] - ns.lo[j], 1e-3 * mg)
            d_hi = max(ns.hi[j] - q[j], 1e-3 * mg)
            push = 0.0
            if d_lo < mg:
                push += mg * (mg / d_lo - 1.0)
            if d_hi < mg:
                push -= mg * (mg / d_hi - 1.0)
            a0[j] = ns.kp * push - ns.kd * qd[j]
    for i in range(m):
        acc = 0.0
        for j in range(n):
            acc += J[i, j] * a0[j]
        a1[i] = acc
    for i in range(m):
        for j in range(m):
            W[i, j] = G[i, j]
    _solve_inplace(W, a1, m)


@njit(**_INLINE)
def solve_inverse(kind, law, ns, q, qd, w, m, n):
    """``w.qdd`` from ``J qdd = w.b`` (m <= n), plus the null-space term; returns ``lambda^2``.

    ``EXACT``: ``J^-1 b`` (square) or ``J^T (J J^T)^-1 b`` (= ``J^+ b`` at full
    rank). ``DLS``: ``J^T (J J^T + lambda^2 I)^-1 b``. One LU solve either way.
    With a secondary task ``ns`` (:data:`~afstik.fast.records.NullSpace`, ``m < n``):
    ``+ (I - J^T G^-1 J) qdd_0``.
    """
    J, y, qdd = w.J, w.y, w.qdd
    lam2 = _normal_equations(kind, law, w, m, n)
    use_ns = ns.kind != NS_NONE and m < n
    if use_ns:
        _nullspace_task(ns, q, qd, w, m, n)
    _solve_inplace(w.G, y, m)
    square = kind == EXACT and m == n
    for j in range(n):
        if square:
            qdd[j] = y[j]
        else:
            acc = 0.0
            for i in range(m):
                acc += J[i, j] * y[i]
            qdd[j] = acc
    if use_ns:
        a0, a1 = w.a0, w.a1
        for j in range(n):
            acc = 0.0
            for i in range(m):
                acc += J[i, j] * a1[i]
            qdd[j] = qdd[j] + (a0[j] - acc)
    return lam2


@njit(**_INLINE)
def record_row(rec, k, q, qd, w, lam2, m, n):
    """Row ``k`` of a :data:`~afstik.fast.records.Recording`: state, x, e, gains, damping."""
    Q, QD, X, E, ED, KP, KD = rec.Q, rec.QD, rec.X, rec.E, rec.ED, rec.KP, rec.KD
    x, e, ed, kp, kd = w.x, w.e, w.ed, w.kp, w.kd
    for j in range(n):
        Q[k, j] = q[j]
        QD[k, j] = qd[j]
    for i in range(m):
        E[k, i] = e[i]
        ED[k, i] = ed[i]
        X[k, i] = x[i]
        KP[k, i] = kp[i]
        KD[k, i] = kd[i]
    rec.LAM[k] = lam2


@njit(**_INLINE)
def accumulate_metrics(summary, e, prev_ae, k, t, prev_t, m):
    """Add sample ``k`` (time ``t``, s) to the on-the-fly metrics of ``summary``.

    Trapezoidal IAE, ISE, ITAE over ``t_0 .. t_k``, the largest ``|e|``, the
    squares after the transient (late RMS) and the last sample outside the
    settling band (``afstik.sim.metrics.tracking_metrics``); ``prev_ae``:
    ``|e|`` of the previous sample, updated.
    """
    M = summary.metrics
    for i in range(m):
        ae = abs(e[i])
        if k > 0:
            h = t - prev_t
            M[M_IAE, i] += 0.5 * (ae + prev_ae[i]) * h
            M[M_ISE, i] += 0.5 * (ae * ae + prev_ae[i] * prev_ae[i]) * h
            M[M_ITAE, i] += 0.5 * (t * ae + prev_t * prev_ae[i]) * h
        if ae > M[M_MAX, i] or ae != ae:
            M[M_MAX, i] = ae
        if t >= summary.transient:
            M[M_LATE_SQ, i] += e[i] * e[i]
            M[M_LATE_N, i] += 1.0
        if ae > summary.settle_tol or ae != ae:
            M[M_LAST_ABOVE, i] = k
        prev_ae[i] = ae


@njit(**_INLINE)
def reset_metrics(M, m):
    """Zero the metrics buffer (no sample outside the settling band yet: -1)."""
    for i in range(m):
        for r in range(N_METRIC_ROWS):
            M[r, i] = 0.0
        M[M_LAST_ABOVE, i] = -1.0


@njit(**_INLINE)
def divergence(q, qd, qdd, e, bound, fail, n, m):
    """Divergence code (``OK``, ``BAD_*``, ``BIG_E``); on failure q, qd, qdd, e go to ``fail``.

    One cheap test per step (a sum is finite, the largest ``|e|`` within the
    bound), the details only on failure (as the readable path's ``_divergence``).
    """
    tot = 0.0
    big = 0.0
    for j in range(n):
        tot += q[j] + qd[j] + qdd[j]
    for i in range(m):
        tot += e[i]
        big = max(big, abs(e[i]))
    code = OK
    if tot - tot != 0.0 or big > bound:
        code = _check(q, qd, qdd, e, bound, n, m)
    if code != OK:
        for j in range(n):
            fail[0, j] = q[j]
            fail[1, j] = qd[j]
            fail[2, j] = qdd[j]
        for i in range(m):
            fail[3, i] = e[i]
    return code


@njit(**_JIT)
def _all_finite(v, n):
    for j in range(n):
        if not math.isfinite(v[j]):
            return False
    return True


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


@njit(**_JIT)  # only called on failure
def big_axis(e, bound, m):
    """The first axis with ``|e| > bound``, else -1."""
    for i in range(m):
        if abs(e[i]) > bound:
            return i
    return -1


# -- integration: zero-order hold, actuator limits, measurement delay ------------------
@njit(**_INLINE)
def hold(q, qd, qdd, dt, n):
    """One exact zero-order-hold step of ``q, qd`` under a constant ``qdd`` (in place)."""
    h2 = 0.5 * dt * dt
    for j in range(n):
        q[j] = q[j] + dt * qd[j] + h2 * qdd[j]
        qd[j] = qd[j] + dt * qdd[j]


@njit(**_INLINE)
def saturated_step(lim, q, qd, qdd, dt, n):
    """One zero-order-hold step of ``q, qd`` under the limits of ``lim`` (in place).

    As :meth:`afstik.sim.actuators.ActuatorLimits.step`: clip ``qdd`` to
    ``+-qdd_max``, then to ``[(-qd_max - qd) / dt, (qd_max - qd) / dt]``,
    integrate exactly with the applied value, clip ``qd`` to ``+-qd_max``.
    """
    h2 = 0.5 * dt * dt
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


@njit(**_INLINE)
def delay_ring(q0, qd0, delay, n):
    """Ring buffers ``(hq, hqd)`` of ``delay + 1`` rows, filled with the initial state."""
    hq = np.empty((delay + 1, n))
    hqd = np.empty((delay + 1, n))
    for r in range(delay + 1):
        for j in range(n):
            hq[r, j] = q0[j]
            hqd[r, j] = qd0[j]
    return hq, hqd


@njit(**_INLINE)
def delayed_state(ring, qt, qdt, q, qd, k, n):
    """Store the true state of sample ``k``; ``q, qd`` <- the one ``delay`` samples ago."""
    hq, hqd = ring
    rows = hq.shape[0]
    w_slot = k % rows
    r_slot = (k + 1) % rows
    for j in range(n):
        hq[w_slot, j] = qt[j]
        hqd[w_slot, j] = qdt[j]
    for j in range(n):
        q[j] = hq[r_slot, j]
        qd[j] = hqd[r_slot, j]
