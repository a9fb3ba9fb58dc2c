"""The compiled constrained (QP) step for URDF robots: the readable step's QP, at compiled speed.

``simulate(..., backend="auto" | "fast")`` runs a URDF robot whose controller
has ``inverse="qp"`` (a [`ConstrainedStep`][afstik.constraints.step.ConstrainedStep]) through
this module when [`unsupported_reason`][afstik.fast.qp_step.unsupported_reason] is empty, on the
kinematic plant ([`afstik.fast.urdf_loop.run_arrays`][afstik.fast.urdf_loop.run_arrays]) and on the
MuJoCo plant ([`afstik.fast.mujoco_loop.run_arrays`][afstik.fast.mujoco_loop.run_arrays]). Each
sample ``k`` costs

1. Pinocchio's kinematics, as in the unconstrained loops; with a torque limit also
   ``crba`` and ``nonLinearEffects`` on the nominal model (``M``, ``h``, read in place);
2. the compiled `qp_rows`: [`urdf_command`][afstik.fast.urdf_step.urdf_command] (the
   same feedback, ``b = xdd_d + v - Jdot qd``, the unconstrained ``qdd_u`` with its
   null-space task, recording and divergence detection), then the QP data of the
   readable step: ``H = J^T J + max(lambda^2, rho_min) I``, the tightest box bound
   per joint from the acceleration, velocity and position (braking-distance) limits,
   the torque rows ``M``, ``-tau_max - h <= M qdd <= tau_max - h``, all shifted by
   ``qdd_u`` and tightened by the step's ``tolerance``, and the warm start (the
   previous optimum's multipliers, as DAQP's ``daqp_dual_init_active`` sets it),
   and a scene's distance rows ([`afstik.fast.distance_rows`][afstik.fast.distance_rows]:
   one row per sphere and obstacle closer than ``d_i``, so the number of rows DAQP
   sees changes from sample to sample);
3. DAQP's own C function ``daqp_quadprog`` from the library of the ``daqp`` wheel,
   called through ctypes on memory allocated once per run (the Python ``daqp.solve``
   costs 8-13 us per call here, the C call about 1 us plus the solve);
4. the compiled `qp_finish`: ``qdd = qdd_u + delta``, or ``qdd_u`` when DAQP reports
   no optimum (``FALLBACK`` of `afstik.constraints.step`), the
   active rows' limits recorded; on the kinematic plant the zero-order hold.

At the end the step holds the same records as after a readable run, so its
[`report`][afstik.constraints.step.ConstrainedStep.report] (``metrics.json``'s ``constraints``)
and ``held_samples`` read the same; ``solve_time_s`` is the wall time of items 1 (the
dynamics calls) to 4 of each sample.
The readable step stays the oracle: the tests run both to 1e-9.

Units: rad, m, s, N m.
"""

from __future__ import annotations

import ctypes
import functools
import math
import time
from typing import Any, NamedTuple

import numpy as np
from numba.experimental import structref

from afstik.fast.distance_rows import (
    distance_rows,
    no_scene,
    placements_view,
    records_of,
    records_to,
    scene_data,
)
from afstik.fast.jit import INLINE, JIT, compiled
from afstik.fast.records import OK, Dims
from afstik.fast.step import hold
from afstik.fast.urdf_step import (
    NEED_CLAMP,
    _entry_point,
    _Record,
    joint_offsets_of,
    left_limits,
    urdf_command,
)

__all__ = ["unsupported_reason", "QPData", "qp_data", "qp_rows", "qp_finish", "QPRun", "daqp_c"]

#: Limit codes of `QPData` ``kind``.
ACC, VEL, POS, TORQUE, DISTANCE = 0, 1, 2, 3, 4
_CODES = {"acceleration": ACC, "velocity": VEL, "position": POS, "torque": TORQUE,
          "distance": DISTANCE}  # fmt: skip
#: DAQP's stand-in for an infinite bound (as the readable step).
_INF = 1e30
#: A state that is no longer viable asks for this fraction of the braking (position.py).
_FULL = 1.0 - 1e-6
#: Bytes reserved for DAQP's problem, settings and result structs (each smaller).
_STRUCT_BYTES = 512
#: Entry of the result struct (as int32) that holds the exit flag.
_EXITFLAG = 8


@structref.register
class QPRecordType(_Record):
    """Numba type of `QPData`."""


class QPData(structref.StructRefProxy):
    """The constrained step's data of one run (numba reads it field by field).

    ``kind`` (L,): code of each limit (`ACC`, `VEL`, `POS`, `TORQUE`, `DISTANCE`), in the
    step's order; ``par`` (L, 5, n): its vectors (acceleration / velocity: the
    bound; position: upper and lower limit less the margin, braking, free upper,
    free lower; torque: ``tau_max``); ``sc`` (L, 2): the position limit's ``c,
    beta``; ``scal``: ``tolerance, rho_min``; ``Mv, hv``: views of the nominal
    model's ``M`` (upper triangle) and ``h``; ``H, A, bu, bl, sense, lam, x``:
    the memory DAQP reads and writes; ``lo, up, gx`` (n + r) scratch; ``klo,
    khi``: the limit each bound came from; ``xu``: ``qdd_u``; ``lam0``, ``warm``:
    the warm start; ``res_i``: the result struct as int32; ``ACT`` (N, n + r),
    ``NACT``, ``FLAG`` (N,): active limits, their number (-1: the solver failed)
    and DAQP's exit flag per sample; ``count``: samples solved; ``scene``: the
    `SceneData` of a distance limit (empty without one); ``used``: the bounds and
    rows of this sample's QP and of the warm start's; ``prob_i``: DAQP's problem
    struct as int32 (its ``m`` is set to ``used[0]`` each sample).
    """


_QP_FIELDS = (
    "kind par sc scal Mv hv H A bu bl sense lam x lo up gx klo khi xu lam0 warm res_i "
    "ACT NACT FLAG count scene used prob_i"
).split()
structref.define_proxy(QPData, QPRecordType, _QP_FIELDS)


@compiled({"cache": True})
def _new_qp_record(*fields):
    return QPData(*fields)


# -- the rows ----------------------------------------------------------------------------
@compiled(INLINE)
def _towards(q, qd, limit, dt, a, c, beta):
    """Upper bound on ``qdd`` towards ``limit`` (> q): `PositionLimit`'s braking-distance rows."""
    k = c + beta
    room = limit - q
    step = (room - dt * qd) / (c * dt * dt)
    D = max(room - (1.0 - c) * dt * qd - a * dt * dt / 8.0, 0.0)
    v1 = math.sqrt((a * k * dt) ** 2 + 2.0 * a * D) - a * k * dt
    return max(min(step, (v1 - qd) / dt), -_FULL * a)


@compiled(INLINE)
def _box(kd, p, sc, q, qd, dt, j):
    """``(lower, upper)`` of one box limit (code ``kd``, vectors ``p``) on joint ``j``."""
    if kd == ACC:
        return -p[0, j], p[0, j]
    if kd == VEL:
        return (-p[0, j] - qd[j]) / dt, (p[0, j] - qd[j]) / dt
    hi = np.inf
    if p[3, j] == 0.0:
        hi = _towards(q[j], qd[j], p[0, j], dt, p[2, j], sc[0], sc[1])
    lo = -np.inf
    if p[4, j] == 0.0:
        lo = -_towards(-q[j], -qd[j], -p[1, j], dt, p[2, j], sc[0], sc[1])
    return lo, hi


@compiled(INLINE)
def _stack(qp, q, qd, dt, n):
    """``lo, up`` (n simple bounds, then the torque and distance rows into ``A``) and their
    limits; returns the number of bounds and rows."""
    # the record's fields as locals: each field read in a loop costs a reference count
    lo, up, klo, khi, A, Mv, hv = qp.lo, qp.up, qp.klo, qp.khi, qp.A, qp.Mv, qp.hv
    kind, par, sc = qp.kind, qp.par, qp.sc
    for j in range(n):
        lo[j] = -np.inf
        up[j] = np.inf
        klo[j] = -1
        khi[j] = -1
    row = n
    for i in range(kind.size):
        kd = kind[i]
        p = par[i]
        if kd == TORQUE:
            for j in range(n):
                for c in range(n):
                    A[row - n + j, c] = Mv[j, c] if c >= j else Mv[c, j]  # CRBA: upper triangle
                lo[row + j] = -p[0, j] - hv[j]
                up[row + j] = p[0, j] - hv[j]
                klo[row + j] = i
                khi[row + j] = i
            row += n
            continue
        if kd == DISTANCE:
            row = distance_rows(qp.scene, (A, lo, up, klo, khi), qd, dt, row, i)
            continue
        s = sc[i]
        for j in range(n):
            lj, uj = _box(kd, p, s, q, qd, dt, j)
            if klo[j] < 0 or lj > lo[j]:  # the first tightest, as argmax over the limits
                lo[j] = lj
                klo[j] = i
            if khi[j] < 0 or uj < up[j]:
                up[j] = uj
                khi[j] = i
    return row


@compiled(INLINE)
def _shift(qp, J, qdd, lam2, n, m, mt):
    """Bounds on ``delta = qdd - qdd_u`` (tightened), ``H``, and the warm start's senses."""
    lo, up, gx, A, xu, H = qp.lo, qp.up, qp.gx, qp.A, qp.xu, qp.H
    bu, bl, sense, lam0 = qp.bu, qp.bl, qp.sense, qp.lam0
    # the warm start only for a QP of as many bounds and rows (as the readable step)
    tol, rho, warm = qp.scal[0], max(lam2, qp.scal[1]), qp.warm[0] != 0 and qp.used[1] == mt
    for j in range(n):
        xu[j] = qdd[j]
        gx[j] = qdd[j]
    for i in range(mt - n):
        acc = 0.0
        for j in range(n):
            acc += A[i, j] * qdd[j]
        gx[n + i] = acc
    for i in range(mt):
        side = up[i] if np.isfinite(up[i]) else (lo[i] if np.isfinite(lo[i]) else 0.0)
        slack = tol * max(1.0, abs(side))
        bu[i] = min(up[i] - slack - gx[i], _INF)
        bl[i] = max(lo[i] + slack - gx[i], -_INF)
        s = 0
        if warm:  # daqp_dual_init_active on a fresh sense array
            if lam0[i] > 1e-12:
                s = 1
            elif lam0[i] < -1e-12:
                s = 3
        sense[i] = s
    for a in range(n):
        for b in range(n):
            acc = 0.0
            for i in range(m):
                acc += J[i, a] * J[i, b]
            H[a, b] = acc + (rho if a == b else 0.0)


@compiled(INLINE)
def qp_data(k, rob, run, qp):
    """The QP data of sample ``k`` in ``qp``, once ``run.qdd`` holds ``qdd_u`` and ``run.J`` the
    model's Jacobian (whatever kinematics filled them: Pinocchio's or a planar arm's)."""
    n = run.q.size
    mt = _stack(qp, run.q, run.qd, run.dt, n)
    qp.used[0] = mt
    qp.prob_i[1] = mt  # DAQP's m: bounds and rows of this sample
    _shift(qp, run.J, run.qdd, run.LAM[k], n, rob.rows.size, mt)


@compiled(JIT)
def qp_rows(k, rob, ctl, run, qp):
    """Sample ``k`` up to the QP: [`urdf_command`][afstik.fast.urdf_step.urdf_command], then the
    QP data in ``qp`` (``run.qdd`` holds ``qdd_u``). Returns urdf_command's code."""
    code = urdf_command(k, rob, ctl, run)
    qp_data(k, rob, run, qp)
    return code


@compiled(JIT)
def qp_finish(k, code, ctl, run, qp, integrate):
    """After DAQP: ``run.qdd = qdd_u + delta`` (or ``qdd_u`` on failure), the records of
    sample ``k``; with ``integrate`` the zero-order hold when ``code`` is ``OK``.

    Returns ``code``, or `NEED_CLAMP` when the held state left the joint limits.
    """
    n = run.q.size
    x, lam, qdd, xu, lam0, act = qp.x, qp.lam, run.qdd, qp.xu, qp.lam0, qp.ACT
    klo, khi = qp.klo, qp.khi
    flag = qp.res_i[_EXITFLAG]
    ok = flag >= 1
    for j in range(n):
        if not np.isfinite(x[j]):
            ok = False
    qp.FLAG[k] = flag
    c = 0
    mt = qp.used[0]
    if ok:
        qp.used[1] = mt
        for i in range(mt):
            lam0[i] = lam[i]
            if lam[i] != 0.0:
                act[k, c] = khi[i] if lam[i] > 0.0 else klo[i]
                c += 1
        for j in range(n):
            qdd[j] = xu[j] + x[j]
    qp.warm[0] = 1 if ok else 0
    qp.NACT[k] = c if ok else -1  # -1: the solver failed, qdd_u stands
    qp.count[0] = k + 1
    if integrate and code == OK:
        hold(run.q, run.qd, qdd, run.dt, Dims(run.q, run.q, ()))  # hold reads the joint count only
        if left_limits(ctl, run.q, run.qd, n):
            code = NEED_CLAMP
    return code


# -- DAQP's C interface ----------------------------------------------------------------
class DaqpC(NamedTuple):
    """``daqp_quadprog`` and the default settings (primal_tol 1e-10) of the daqp wheel."""

    quadprog: Any
    settings: np.ndarray


@functools.lru_cache(maxsize=1)
def daqp_c() -> DaqpC | None:
    """DAQP's C functions through ctypes, or None when they do not give ``daqp.solve``'s result.

    The structs are laid out as DAQP's ``types.h`` and ``api.h`` (``DAQPProblem``,
    ``DAQPResult``); the settings are DAQP's defaults (``daqp_default_settings``) with
    the readable step's ``primal_tol``. A QP solved both ways checks it.
    """
    try:
        import daqp
    except ImportError:
        return None
    try:
        lib = ctypes.CDLL(daqp.__file__)
        quadprog, defaults = lib.daqp_quadprog, lib.daqp_default_settings
    except (OSError, AttributeError):  # pragma: no cover - another build of daqp
        return None
    quadprog.argtypes = [ctypes.c_void_p] * 3  # (result, problem, settings)
    defaults.argtypes = [ctypes.c_void_p]
    quadprog.restype = defaults.restype = None
    settings = np.zeros(_STRUCT_BYTES, dtype=np.uint8)
    defaults(settings.ctypes.data)
    settings.view(np.float64)[0] = 1e-10  # primal_tol, the struct's first field
    c = DaqpC(quadprog, settings)
    return c if _agrees(c, daqp) else None


def _agrees(c: DaqpC, daqp) -> bool:
    """Whether the C call solves a QP with bounds, rows and a warm start as ``daqp.solve``."""
    rng = np.random.default_rng(1)
    n = 4
    Jt = rng.standard_normal((3, n))
    H = Jt.T @ Jt + 0.1 * np.eye(n)
    A = rng.standard_normal((n, n))
    bu = np.concatenate([np.full(n, 0.05), np.full(n, 0.2)])
    bl = -bu
    f = rng.standard_normal(n)
    x0, _, f0, i0 = daqp.solve(H, f, A, bu, bl, None, primal_tol=1e-10)
    mem = _Memory(n, n)
    mem.H[:], mem.f[:], mem.A[:], mem.bu[:], mem.bl[:] = H, f, A, bu, bl
    c.quadprog(mem.res_p, mem.prob_p, c.settings.ctypes.data)
    flag = int(mem.res_i[_EXITFLAG])
    return bool(
        flag == f0 == 1
        and np.allclose(mem.x, x0, atol=1e-12)
        and np.allclose(mem.lam, i0["lam"], atol=1e-12)
        and np.count_nonzero(mem.lam) > 0
    )


class _Memory:
    """The arrays and DAQP structs of one QP with ``n`` unknowns, ``n`` bounds and ``r`` rows."""

    def __init__(self, n: int, r: int):
        mt = n + r
        self.H, self.f, self.A = np.zeros((n, n)), np.zeros(n), np.zeros((r, n))
        self.bu, self.bl, self.sense = np.zeros(mt), np.zeros(mt), np.zeros(mt, dtype=np.intc)
        self.x, self.lam = np.zeros(n), np.zeros(mt)
        self.prob = np.zeros(_STRUCT_BYTES, dtype=np.uint8)
        self.res = np.zeros(_STRUCT_BYTES, dtype=np.uint8)
        ints, ptrs = self.prob[:16].view(np.int32), self.prob[16:72].view(np.uint64)
        ints[:3] = n, mt, n  # n, m, ms
        a = self.A.ctypes.data if r else 0
        ptrs[:] = [self.H.ctypes.data, self.f.ctypes.data, a, self.bu.ctypes.data,
                   self.bl.ctypes.data, self.sense.ctypes.data, 0]  # fmt: skip
        self.res[:16].view(np.uint64)[:] = self.x.ctypes.data, self.lam.ctypes.data
        self.res_i = self.res.view(np.int32)
        self.prob_i = self.prob.view(np.int32)
        self.prob_p, self.res_p = self.prob.ctypes.data, self.res.ctypes.data


# -- a run -------------------------------------------------------------------------------
def unsupported_reason(controller) -> str:
    """Why this constrained step has no compiled form, or ``""`` if it has one.

    Compiled: the DLS or exact unconstrained inverse without task weights, and the
    acceleration, velocity, position and (one) torque limit on a Pinocchio model
    ([`NominalDynamics`][afstik.constraints.torque.NominalDynamics] of a
    [`PinocchioRNEA`][afstik.plants.inverse_dynamics.PinocchioRNEA]).
    """
    from afstik.constraints import (
        AccelerationLimit,
        DistanceLimit,
        PositionLimit,
        TorqueLimit,
        VelocityLimit,
    )
    from afstik.controllers.inverse import DampedLeastSquares, ExactInverse

    step = controller.inverse
    if type(step.unconstrained) not in (ExactInverse, DampedLeastSquares):
        return f"unconstrained inverse {type(step.unconstrained).__name__} has no compiled form"
    if step.weights is not None:
        return "task weights of the constrained step have no compiled form"
    kinds = (AccelerationLimit, VelocityLimit, PositionLimit, TorqueLimit, DistanceLimit)
    for lim in step.limits:
        if type(lim) not in kinds:
            return f"limit {type(lim).__name__} has no compiled form"
        if type(lim) is TorqueLimit and lim.dynamics._pin is None:
            return "a torque limit on a model other than Pinocchio's has no compiled form"
        if type(lim) is DistanceLimit:
            why = _distance_reason(controller, lim)
            if why:
                return why
    for kind in (TorqueLimit, DistanceLimit):
        if sum(type(lim) is kind for lim in step.limits) > 1:
            return f"more than one {kind.kind} limit has no compiled form"
    if daqp_c() is None:
        return "the daqp wheel's C interface is not the one this step was written for"
    return ""


def _distance_reason(controller, lim) -> str:
    """Why a [`DistanceLimit`][afstik.constraints.distance.DistanceLimit] has no compiled form in
    this controller's run, or ``""``: its rows read the compiled run's own Pinocchio data,
    so its robot must be the controller's model, evaluated at the controller's angles."""
    from afstik.fast.urdf_step import _urdf_of

    robot, _ = _urdf_of(controller.model)
    if robot is None or list(lim.robot.model.names) != list(robot.model.names):
        return "a distance limit on a robot other than the controller's has no compiled form"
    if joint_offsets_of(controller.model) is not None:
        return "a distance limit on a model with joint offsets has no compiled form"
    if any(robot.model.joints[j].nv != 1 for j in range(1, robot.model.njoints)):
        return "a distance limit on a robot with multi-DoF joints has no compiled form"
    if placements_view(robot.model, robot.model.createData()) is None:
        return "this Pinocchio build does not lay out oMi as one array"
    return ""


def _limit_arrays(limits, n: int):
    """``kind, par, sc`` of `QPData` for the step's limits (in their order)."""
    from afstik.constraints.position import INTEGRATORS

    L = len(limits)
    kind, par, sc = np.zeros(L, dtype=np.int64), np.zeros((L, 5, n)), np.ones((L, 2))
    for i, lim in enumerate(limits):
        kind[i] = _CODES[lim.kind]
        if lim.kind == "acceleration":
            par[i, 0] = lim.qdd_max
        elif lim.kind == "velocity":
            par[i, 0] = lim.qd_max
        elif lim.kind == "torque":
            par[i, 0] = lim.tau_max
        elif lim.kind == "position":
            par[i] = lim._hi, lim._lo, lim.braking, lim._free_hi, lim._free_lo
            sc[i] = INTEGRATORS[lim.integrator]
    return kind, par, sc


class QPRun:
    """The constrained step of one compiled run: the `QPData`, the per-sample call and the records.

    ``step`` is the controller's [`ConstrainedStep`][afstik.constraints.step.ConstrainedStep]
    (its limits bound for this run); ``cr`` the run's
    [`CompiledRun`][afstik.fast.urdf_step.CompiledRun]; ``integrate``: whether the
    call also holds the state (the kinematic plant) or the plant integrates (MuJoCo).
    """

    def __init__(self, step, cr, N: int, integrate: bool):
        from afstik.constraints import DistanceLimit, TorqueLimit

        n = cr.robot.n_joints
        self.step, self.integrate = step, bool(integrate)
        torque = [lim for lim in step.limits if type(lim) is TorqueLimit]
        distance = [lim for lim in step.limits if type(lim) is DistanceLimit]
        self.distance = distance[0] if distance else None
        scene = no_scene(n)
        r = n * len(torque)
        if self.distance is not None:  # at most one row per sphere and obstacle
            lim = self.distance
            self.records = records_of(lim)
            scene = scene_data(lim, cr.robot.model, cr.data, self.records)
            r += len(lim.spheres) * len(lim.scene.obstacles)
            r += 0 if lim.self_pairs is None else len(lim.self_pairs)
        self.mem = mem = _Memory(n, r)
        self.dyn: tuple | None = None
        Mv, hv = np.zeros((n, n), order="F"), np.zeros(n)  # Pinocchio's layout: one compilation
        if torque:
            nd: Any = torque[0].dynamics
            data = nd._model.createData()  # this run's own
            self.dyn = (nd._pin.crba, nd._pin.nonLinearEffects, nd._model, data)
            Mv, hv = data.M, data.nle  # live views: crba and nonLinearEffects write them
        mt = n + r
        f = np.zeros
        fields = (
            *_limit_arrays(step.limits, n), np.array([step.tolerance, step.rho_min]), Mv, hv,
            mem.H, mem.A, mem.bu, mem.bl, mem.sense, mem.lam, mem.x, f(mt), f(mt), f(mt),
            f(mt, dtype=np.int64), f(mt, dtype=np.int64), f(n), f(mt),
            f(1, dtype=np.int64), mem.res_i, np.full((N, mt), -1, dtype=np.int64),
            f(N, dtype=np.int64), f(N, dtype=np.int64), f(1, dtype=np.int64),
            scene, np.array([mt, -1], dtype=np.int64), mem.prob_i,
        )  # fmt: skip
        self.qp = _new_qp_record(*fields)
        self.arrays: dict[str, np.ndarray] = {  # the same memory, from Python
            k: v for k, v in zip(_QP_FIELDS, fields, strict=True) if isinstance(v, np.ndarray)
        }
        self.times = np.zeros(N)
        self.solve = bool(step.limits)

    def command(self, cr, rows_of=None):
        """The per-sample callable ``(k, rob, ctl, run) -> code`` of this run.

        ``rows_of``: the compiled ``(k, rob, ctl, run, qp) -> code`` that fills the QP data
        (default `qp_rows`, the URDF robots' kinematics; planar arms pass their own,
        [`planar_qp_rows`][afstik.fast.planar_qp.planar_qp_rows]).
        """
        rows = _entry_point(rows_of or qp_rows, (0, cr.rob, cr.ctl, cr.run, self.qp))
        finish = _entry_point(qp_finish, (0, 0, cr.ctl, cr.run, self.qp, True))
        c = daqp_c()
        if c is None:  # pragma: no cover - unsupported_reason sends such runs to the readable loop
            raise RuntimeError("the daqp wheel's C interface is not available")
        quadprog, settings = c
        res_p, prob_p, set_p = self.mem.res_p, self.mem.prob_p, settings.ctypes.data
        qp, times, integrate, clock = self.qp, self.times, self.integrate, time.perf_counter
        q, qd = cr.state["q"], cr.state["qd"]
        solve = self.solve
        res_i = self.mem.res_i
        if self.dyn is not None:
            crba, nle, model, data = self.dyn
        else:
            crba = nle = model = data = None

        def constrained(k, rob, ctl, run):
            t0 = clock()
            if crba is not None:
                crba(model, data, q)
                nle(model, data, q, qd)
            code = rows(k, rob, ctl, run, qp)
            if solve:
                quadprog(res_p, prob_p, set_p)
            else:
                res_i[_EXITFLAG] = 1  # no rows: delta = 0
            code = finish(k, code, ctl, run, qp, integrate)
            times[k] = clock() - t0
            return code

        return constrained

    def finish(self) -> None:
        """Hand the records to the step, as a readable run leaves them."""
        a, step = self.arrays, self.step
        N = int(a["count"][0])
        if self.solve:
            act, flag, nact = a["ACT"], a["FLAG"], a["NACT"].tolist()
            step._active = [tuple(act[k, : max(c, 0)].tolist()) for k, c in enumerate(nact[:N])]
            step.failures = [(k, int(flag[k])) for k in range(N) if nact[k] < 0]
        else:
            step._active = [() for _ in range(N)]
        step._times = [float(t) for t in self.times[:N]]
        step._lam = a["lam0"][: a["used"][1]].copy() if a["warm"][0] and self.solve else None
        if self.distance is not None:  # the smallest distances, as the readable limit keeps them
            records_to(self.distance, self.records)
        step.unconstrained.damping = step.damping
