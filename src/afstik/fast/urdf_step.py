"""The compiled URDF step: one Pinocchio call, then one numba call per sample.

``simulate(..., backend="auto" | "fast")`` runs a [`URDFRobot`][afstik.kinematics.urdf.URDFRobot]
(Panda, UR5, any URDF) through this module when
[`unsupported_reason`][afstik.fast.urdf_loop.unsupported_reason] is empty
(the loop over samples is [`afstik.fast.urdf_loop`][afstik.fast.urdf_loop]). Each sample ``k`` costs

1. one Pinocchio call, ``computeJointJacobiansTimeVariation(model, data, q, qd)``
   (at the model's angles ``q - delta`` when it has joint offsets),
   which fills the joint placements ``oMi``, the world-frame joint Jacobian
   ``data.J`` and its time variation ``data.dJ`` in preallocated memory (plus
   ``forwardKinematics`` on the plant when the plant is another robot);
2. one call of the compiled `urdf_step`, which reads that memory in
   place (numpy views of Pinocchio's ``data``, taken once per run) and does
   the rest of the readable path's step: the frame Jacobian and its rate in
   ``LOCAL_WORLD_ALIGNED``, the task coordinates and error (rotation vector
   ``log(R R_ref^T)``, orientation error ``log(R_d R^T)``), the controller
   (CIK, CSOSM-AIK, the fuzzy gains), the inverse (DLS with variable damping,
   or exact), the null-space task, divergence detection and the
   zero-order-hold integration: the step helpers of `afstik.fast.step`,
   which the planar kernels call too.

The frame Jacobian from the world-frame joint Jacobian, column ``j`` (joints
that do not move the frame masked out), with ``p`` the frame origin (m):

    J_v = v_j + w_j x p,      J_w = w_j
    Jd_v = dv_j + dw_j x p + w_j x (J_v qd),      Jd_w = dw_j

(the exact time derivative of ``J_v``; equal to Pinocchio's
``getFrameJacobianTimeVariation`` in ``LOCAL_WORLD_ALIGNED``, tested).

Joint limits: ``"enforce"`` is checked in the compiled step; when a joint
leaves its limits the Python loop calls the very same
[`clamp`][afstik.sim.limits.JointLimits.clamp] as the readable path, so every clamp
is recorded identically. ``"avoid"`` and ``"off"`` need nothing in the loop.
The readable path stays the oracle: the tests run both to 1e-9.

Units: rad, m, s throughout.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from numba import types
from numba.experimental import structref

from afstik.fast.jit import INLINE, JIT, compiled
from afstik.fast.pack import (
    FastRun,
    divergence_reason,
    end_state,
    inverse_kind,
    model_of,
    new_recording,
    pack_controller,
    pack_plant_limits,
    recorded_arrays,
)
from afstik.fast.records import (
    BAD_E,
    BAD_Q,
    BAD_QD,
    BAD_QDD,
    BIG_E,
    NS_CENTRING,
    NS_LIMITS,
    NS_NONE,
    OK,
    SAT_QD,
    SAT_QDD,
    T_E,
    T_ED,
    T_ROWS,
    T_V,
    Dims,
    NullSpace,
    Recording,
)
from afstik.fast.step import (
    back_substitute,
    delay_ring,
    delayed_state,
    divergence,
    feedback,
    first_failure,
    hold,
    limits_active,
    normal_equations,
    nullspace_add,
    nullspace_solve,
    nullspace_task,
    record_row,
    saturated_accel,
    saturated_step,
    task_accel,
    tracking_error,
)

__all__ = [
    "urdf_step",
    "urdf_command",
    "control_law",
    "prepare_run",
    "finish_run",
    "CompiledRun",
    "model_angles",
    "joint_offsets_of",
    "NEED_CLAMP",
    "TrueState",
    "observe",
    "actuate",
    "advance",
    "plant_state",
    "NS_NONE",
    "NS_CENTRING",
    "NS_LIMITS",
]

#: Return code of `urdf_step`: the integrated state left the joint limits.
NEED_CLAMP = 100


# -- records ---------------------------------------------------------------------------
class _Record(types.StructRef):
    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


@structref.register
class RobotRecordType(_Record):
    """Numba type of `RobotRecord`."""


@structref.register
class ControlRecordType(_Record):
    """Numba type of `ControlRecord`."""


@structref.register
class RunRecordType(_Record):
    """Numba type of `RunRecord`."""


class RobotRecord(structref.StructRefProxy):
    """The model (and plant) kinematics the step reads.

    ``Jw, dJw`` (6 x n), ``Rj`` (3 x 3), ``pj`` (3,): views of Pinocchio's
    ``data.J``, ``data.dJ`` and ``data.oMi[parent]``; ``Rf, pf``: the task
    frame's placement on its parent joint; ``mask`` (n,): 1 for the joints
    that move the frame; ``rows`` (m,): task axes among x, y, z, rx, ry, rz;
    ``R_ref``; ``rot_any`` / ``rot_full`` / ``rot0``: some / all three
    rotation axes, and the task index of the first; ``S`` (m x n): Jacobian
    scale (a [`PerturbedJacobian`][afstik.sim.uncertainty.PerturbedJacobian], else ones).
    Plant: ``plant_fk`` (take x from another robot), its views ``Rj_p, pj_p``,
    frame ``Rf_p, pf_p`` and ``R_ref_p``; ``measure``: x from the plant
    and/or noise instead of the model; ``exact``: the exact SO(3) error terms.
    """


class ControlRecord(structref.StructRefProxy):
    """Gain law, inverse, null-space task and joint-limit check of one run.

    The fields of the `GainLaw` of
    [`afstik.fast.pack.pack_controller`][afstik.fast.pack.pack_controller] (``method, gains, eps,
    lmax, fz_meta, fz_tab``: any fuzzy spec with 1-2 inputs and up to 9 sets,
    absolute or increment output); ``inv_kind`` (``EXACT``/``DLS``); the
    `NullSpace` task as ``ns_kind``, ``ns_gain``
    (kp, kd) and ``ns_vecs`` (4, n: centre, lower, upper, margin);
    ``lim_check`` with ``lim_lo, lim_hi, lim_vel`` (rad, rad/s).
    """


class RunRecord(structref.StructRefProxy):
    """Sampled path, noise, state, the step helpers' scratch and the recording of one run."""


_ROBOT_FIELDS = (
    "Jw dJw Rj pj Rf pf mask rows R_ref rot_any rot_full rot0 S "
    "plant_fk Rj_p pj_p Rf_p pf_p R_ref_p measure exact"
).split()
_CONTROL_FIELDS = (
    "method gains eps lmax fz_meta fz_tab inv_kind ns_kind ns_gain ns_vecs "
    "lim_check lim_lo lim_hi lim_vel"
).split()
_RUN_FIELDS = (
    "XD VD AD noise dt bound q qd w_int QQ XE LAM fail "
    "qdd tk x xm d3 b y J Jd G W a0 a1 R p J6 dJ6 T1 T2 c3 v6 e3 wv so3v"
).split()

structref.define_proxy(RobotRecord, RobotRecordType, _ROBOT_FIELDS)
structref.define_proxy(ControlRecord, ControlRecordType, _CONTROL_FIELDS)
structref.define_proxy(RunRecord, RunRecordType, _RUN_FIELDS)


# The proxies' own constructors are compiled anew in every process (seconds);
# these cached factories build the same records from the numba cache.
@compiled({"cache": True})
def _new_robot_record(*fields):
    return RobotRecord(*fields)


@compiled({"cache": True})
def _new_control_record(*fields):
    return ControlRecord(*fields)


@compiled({"cache": True})
def _new_run_record(*fields):
    return RunRecord(*fields)


# -- SO(3) ------------------------------------------------------------------------------
@compiled(INLINE)
def exp3(r, R):
    """Rotation matrix ``R = exp([r]x)`` of a rotation vector ``r`` (rad), Rodrigues."""
    t2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
    if t2 > 1e-16:
        t = math.sqrt(t2)
        ct = math.cos(t)
        a = math.sin(t) / t
        b = (1.0 - ct) / t2
    else:
        ct = 1.0 - 0.5 * t2
        a = 1.0 - t2 / 6.0
        b = 0.5 - t2 / 24.0
    x, y, z = r[0], r[1], r[2]
    R[0, 0] = ct + b * x * x
    R[1, 1] = ct + b * y * y
    R[2, 2] = ct + b * z * z
    R[0, 1] = b * x * y - a * z
    R[1, 0] = b * x * y + a * z
    R[0, 2] = b * x * z + a * y
    R[2, 0] = b * x * z - a * y
    R[1, 2] = b * y * z - a * x
    R[2, 1] = b * y * z + a * x


@compiled(INLINE)
def log3(R, out, o):
    """Rotation vector ``out[o:o+3] = log(R)`` (rad), angle in [0, pi].

    ``theta = atan2(|vee(R - R^T)| / 2, (tr R - 1) / 2)``; away from pi
    ``r = theta / (2 sin theta) vee(R - R^T)``; near pi the axis comes from
    the symmetric part ``(R + R^T) / 2 - cos(theta) I = (1 - cos theta) n n^T``.
    """
    vx = R[2, 1] - R[1, 2]
    vy = R[0, 2] - R[2, 0]
    vz = R[1, 0] - R[0, 1]
    s = 0.5 * math.sqrt(vx * vx + vy * vy + vz * vz)
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    th = math.atan2(s, c)
    if c > -0.99:
        if s > 1e-8:
            f = 0.5 * th / s
        else:
            f = 0.5 + th * th / 12.0
        out[o] = f * vx
        out[o + 1] = f * vy
        out[o + 2] = f * vz
    else:
        # near pi: n n^T (1 - c) = sym(R) - c I; take the largest diagonal entry
        oc = 1.0 - c
        d0 = (R[0, 0] - c) / oc
        d1 = (R[1, 1] - c) / oc
        d2 = (R[2, 2] - c) / oc
        if d0 >= d1 and d0 >= d2:
            n0 = math.sqrt(max(d0, 0.0))
            n1 = 0.5 * (R[0, 1] + R[1, 0]) / (oc * n0)
            n2 = 0.5 * (R[0, 2] + R[2, 0]) / (oc * n0)
            sg = 1.0 if vx >= 0.0 else -1.0
        elif d1 >= d2:
            n1 = math.sqrt(max(d1, 0.0))
            n0 = 0.5 * (R[0, 1] + R[1, 0]) / (oc * n1)
            n2 = 0.5 * (R[1, 2] + R[2, 1]) / (oc * n1)
            sg = 1.0 if vy >= 0.0 else -1.0
        else:
            n2 = math.sqrt(max(d2, 0.0))
            n0 = 0.5 * (R[0, 2] + R[2, 0]) / (oc * n2)
            n1 = 0.5 * (R[1, 2] + R[2, 1]) / (oc * n2)
            sg = 1.0 if vz >= 0.0 else -1.0
        out[o] = sg * th * n0
        out[o + 1] = sg * th * n1
        out[o + 2] = sg * th * n2


@compiled(INLINE)
def _cross_into(a, b, out):
    """``out = a x b`` (3-vectors)."""
    x = a[1] * b[2] - a[2] * b[1]
    y = a[2] * b[0] - a[0] * b[2]
    z = a[0] * b[1] - a[1] * b[0]
    out[0] = x
    out[1] = y
    out[2] = z


@compiled(INLINE)
def so3_exact(E, e, w_d, dw_d, w, G, c, V):
    """Exact SO(3) error terms ([`afstik.kinematics.so3`][afstik.kinematics.so3], eqs. 2-5) for
    ``e = log(E)``.

    ``E = R_d R^T``; ``w_d, w`` (rad/s), ``dw_d`` (rad/s^2), world axes. Writes
    the rate ``e_dot = A u`` into ``V[2]`` (``A = Jlog3``, ``u = E^T w_d - w``), ``G = Jexp3(e)``
    and ``c = E^T dw_d - u x (E^T w_d) + G A' u`` (the frame's angular
    acceleration is ``G v + c``). ``A = I + [e]x / 2 + b [e]x^2`` with
    ``b = 1 / th^2 - (1 + cos th) / (2 th sin th)``; ``A' u`` is its
    derivative along the motion, with ``db/dt = b'(th) (e . e') / th``,
    ``b'(th) = -2 / th^3 + (th + sin th) / (2 th^2 (1 - cos th))``; below
    ``th = 1e-2`` rad the series of so3.py (``b = 1/12 + th^2/720 + th^4/30240``).
    ``V``: (6, 3) scratch, whose row 2 holds ``e_dot`` on return.
    """
    ew, u, edv, t1, t2, t3 = V[0], V[1], V[2], V[3], V[4], V[5]
    th2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2]
    th = math.sqrt(th2)
    if th < 1e-2:
        bb = 1.0 / 12.0 + th2 / 720.0 + th2 * th2 / 30240.0
        a1 = 0.5 - th2 / 24.0 + th2 * th2 / 720.0  # (1 - cos th) / th^2
        a2 = 1.0 / 6.0 - th2 / 120.0 + th2 * th2 / 5040.0  # (th - sin th) / th^3
    else:
        sn = math.sin(th)
        cs = math.cos(th)
        bb = 1.0 / th2 - (1.0 + cs) / (2.0 * th * sn)
        a1 = (1.0 - cs) / th2
        a2 = (th - sn) / (th2 * th)
    for i in range(3):
        ew[i] = E[0, i] * w_d[0] + E[1, i] * w_d[1] + E[2, i] * w_d[2]  # E^T w_d
        u[i] = ew[i] - w[i]
    # ed = A u = u + e x u / 2 + bb e x (e x u)
    _cross_into(e, u, t1)
    _cross_into(e, t1, t2)
    for i in range(3):
        edv[i] = u[i] + 0.5 * t1[i] + bb * t2[i]
    ee = e[0] * edv[0] + e[1] * edv[1] + e[2] * edv[2]
    if th < 1e-2:
        db = ee * (1.0 / 360.0 + th2 / 7560.0)
    else:
        sn = math.sin(th)
        cs = math.cos(th)
        db = (-2.0 / (th2 * th) + (th + sn) / (2.0 * th2 * (1.0 - cs))) * ee / th
    # A' u = (e' x u) / 2 + bb (e' x (e x u) + e x (e' x u)) + db e x (e x u)
    _cross_into(edv, u, t3)  # e' x u
    _cross_into(edv, t1, c)  # e' x (e x u), c as scratch
    _cross_into(e, t3, u)  # e x (e' x u); u is not needed after this
    for i in range(3):
        t3[i] = 0.5 * t3[i] + bb * (c[i] + u[i]) + db * t2[i]  # A' u
    # G = Jexp3(e) = I - a1 [e]x + a2 [e]x^2
    x, y, z = e[0], e[1], e[2]
    G[0, 0] = 1.0 + a2 * (-(y * y) - z * z)
    G[1, 1] = 1.0 + a2 * (-(x * x) - z * z)
    G[2, 2] = 1.0 + a2 * (-(x * x) - y * y)
    G[0, 1] = a1 * z + a2 * x * y
    G[1, 0] = -a1 * z + a2 * x * y
    G[0, 2] = -a1 * y + a2 * x * z
    G[2, 0] = a1 * y + a2 * x * z
    G[1, 2] = a1 * x + a2 * y * z
    G[2, 1] = -a1 * x + a2 * y * z
    # c = E^T dw_d - u0 x (E^T w_d) + G A'u, with u0 = E^T w_d - w (recomputed into t1)
    for i in range(3):
        t1[i] = ew[i] - w[i]
    _cross_into(t1, ew, t2)
    for i in range(3):
        acc = E[0, i] * dw_d[0] + E[1, i] * dw_d[1] + E[2, i] * dw_d[2] - t2[i]
        c[i] = acc + G[i, 0] * t3[0] + G[i, 1] * t3[1] + G[i, 2] * t3[2]


@compiled(INLINE)
def _mul_abt(A, B, C):
    """``C = A B^T`` (3 x 3)."""
    for i in range(3):
        for j in range(3):
            C[i, j] = A[i, 0] * B[j, 0] + A[i, 1] * B[j, 1] + A[i, 2] * B[j, 2]


@compiled(INLINE)
def _frame_pose(Rj, pj, Rf, pf, R, p):
    """World placement of the frame: ``R = Rj Rf``, ``p = Rj pf + pj``."""
    for i in range(3):
        p[i] = Rj[i, 0] * pf[0] + Rj[i, 1] * pf[1] + Rj[i, 2] * pf[2] + pj[i]
        for j in range(3):
            R[i, j] = Rj[i, 0] * Rf[0, j] + Rj[i, 1] * Rf[1, j] + Rj[i, 2] * Rf[2, j]


@compiled(INLINE)
def _coords(R, p, R_ref, rows, rot_any, x, T1, v6):
    """Task coordinates: ``(p, log(R R_ref^T))`` at ``rows`` into ``x``."""
    for i in range(3):
        v6[i] = p[i]
    if rot_any:
        _mul_abt(R, R_ref, T1)
        log3(T1, v6, 3)
    for i in range(rows.size):
        x[i] = v6[rows[i]]


@compiled(INLINE)
def _frame_jacobians(Jw, dJw, p, mask, qd, J6, dJ6, n):
    """LOCAL_WORLD_ALIGNED frame Jacobian and its time variation (module docstring)."""
    for j in range(n):
        mk = mask[j]
        vx, vy, vz = Jw[0, j], Jw[1, j], Jw[2, j]
        wx, wy, wz = Jw[3, j], Jw[4, j], Jw[5, j]
        J6[0, j] = (vx + (wy * p[2] - wz * p[1])) * mk
        J6[1, j] = (vy + (wz * p[0] - wx * p[2])) * mk
        J6[2, j] = (vz + (wx * p[1] - wy * p[0])) * mk
        J6[3, j] = wx * mk
        J6[4, j] = wy * mk
        J6[5, j] = wz * mk
    pd0 = 0.0
    pd1 = 0.0
    pd2 = 0.0
    for j in range(n):
        pd0 += J6[0, j] * qd[j]
        pd1 += J6[1, j] * qd[j]
        pd2 += J6[2, j] * qd[j]
    for j in range(n):
        mk = mask[j]
        wx, wy, wz = Jw[3, j], Jw[4, j], Jw[5, j]
        ax, ay, az = dJw[3, j], dJw[4, j], dJw[5, j]
        dJ6[0, j] = (dJw[0, j] + (ay * p[2] - az * p[1]) + (wy * pd2 - wz * pd1)) * mk
        dJ6[1, j] = (dJw[1, j] + (az * p[0] - ax * p[2]) + (wz * pd0 - wx * pd2)) * mk
        dJ6[2, j] = (dJw[2, j] + (ax * p[1] - ay * p[0]) + (wx * pd1 - wy * pd0)) * mk
        dJ6[3, j] = ax * mk
        dJ6[4, j] = ay * mk
        dJ6[5, j] = az * mk


# -- the step ---------------------------------------------------------------------------
@compiled(INLINE)
def _model_kinematics(rob, run, n, m):
    """Frame pose, LOCAL_WORLD_ALIGNED ``J, Jd`` (scaled by ``S``) and task coordinates ``xm``."""
    R, p, J6, dJ6, J, Jd, S, rows = run.R, run.p, run.J6, run.dJ6, run.J, run.Jd, rob.S, rob.rows
    _frame_pose(rob.Rj, rob.pj, rob.Rf, rob.pf, R, p)
    _frame_jacobians(rob.Jw, rob.dJw, p, rob.mask, run.qd, J6, dJ6, n)
    _coords(R, p, rob.R_ref, rows, rob.rot_any, run.xm, run.T1, run.v6)
    for i in range(m):
        r = rows[i]
        for j in range(n):
            J[i, j] = J6[r, j] * S[i, j]
            Jd[i, j] = dJ6[r, j] * S[i, j]


@compiled(INLINE)
def _measured_x(rob, run, k, m):
    """``run.x``, what the controller sees: the model's, or the plant's, plus ``noise[k]``."""
    x, xm, noise = run.x, run.xm, run.noise
    if rob.measure and rob.plant_fk:
        _frame_pose(rob.Rj_p, rob.pj_p, rob.Rf_p, rob.pf_p, run.R, run.p)
        _coords(run.R, run.p, rob.R_ref_p, rob.rows, rob.rot_any, x, run.T1, run.v6)
    else:
        for i in range(m):
            x[i] = xm[i]
    if rob.measure and noise.shape[0] > 0:
        for i in range(m):
            x[i] = x[i] + noise[k, i]


@compiled(INLINE)
def _orientation_error(rob, run, k, n):
    """Full pose task: ``e`` rows ``log(R_d R^T)``; exact SO(3) rates and ``G, c`` (so3.py).

    Exact: ``e_dot`` rows <- ``A u``, ``run.T2`` <- ``G``, ``run.c3`` <- ``c``
    (the frame's angular acceleration is ``G v + c``).
    """
    o = rob.rot0
    XD, x, tk, T1, T2, R, r3, e3 = run.XD, run.x, run.tk, run.T1, run.T2, run.R, run.v6, run.e3
    for i in range(3):
        r3[i] = XD[k, o + i]
    exp3(r3, T1)
    for i in range(3):
        r3[i] = x[o + i]
    exp3(r3, T2)
    _mul_abt(T1, T2, R)
    log3(R, e3, 0)
    for i in range(3):
        tk[T_E, o + i] = e3[i]
    if rob.exact:
        J, qd, wv, so3v = run.J, run.qd, run.wv, run.so3v  # w = J_ang qd
        for i in range(3):
            acc = 0.0
            for j in range(n):
                acc += J[o + i, j] * qd[j]
            wv[i] = acc
        so3_exact(R, e3, run.VD[k, o : o + 3], run.AD[k, o : o + 3], wv, T2, run.c3, so3v)
        for i in range(3):
            tk[T_ED, o + i] = so3v[2, i]


@compiled(INLINE)
def _so3_accel(rob, run, n):
    """Exact SO(3) rows of ``b``: the angular acceleration ``G v + c`` minus ``Jdot qd``."""
    o = rob.rot0
    T2, c3, tk, b, Jd, qd = run.T2, run.c3, run.tk, run.b, run.Jd, run.qd
    for r in range(3):
        acc = 0.0
        for j in range(n):
            acc += Jd[o + r, j] * qd[j]
        v = T2[r, 0] * tk[T_V, o] + T2[r, 1] * tk[T_V, o + 1] + T2[r, 2] * tk[T_V, o + 2]
        b[o + r] = (c3[r] + v) - acc


@compiled(INLINE)
def _left_limits(ctl, q, qd, n):
    """Whether ``q, qd`` left the enforced joint limits of ``ctl``."""
    out = False
    lo, hi, vmax = ctl.lim_lo, ctl.lim_hi, ctl.lim_vel
    for j in range(n):
        if q[j] < lo[j] or q[j] > hi[j] or abs(qd[j]) > vmax[j]:
            out = True
    return out


@compiled(INLINE)
def control_law(k, rob, ctl, run):
    """The step after the kinematics: ``run.x`` and the model's ``J, Jd`` are set.

    Tracking error, feedback, task acceleration, inverse, null-space task,
    recording of row ``k`` and divergence detection; ``run.qdd`` holds the
    command. Returns ``OK`` or a divergence code (``BAD_*``, ``BIG_E``).
    """
    q, qd, qdd, tk, d3, dt = run.q, run.qd, run.qdd, run.tk, run.d3, run.dt
    J, Jd, G, W, b, y = run.J, run.Jd, run.G, run.W, run.b, run.y
    XD, VD, AD = run.XD, run.VD, run.AD
    n = q.size
    m = rob.rows.size
    # the step helpers' sizes: arrays, whose lengths are run-time values
    dims = Dims(q, rob.rows, ())
    for i in range(m):
        d3[0, i] = XD[k, i]
        d3[1, i] = VD[k, i]
        d3[2, i] = AD[k, i]
    tracking_error(run.x, d3[0], d3[1], J, qd, tk, dims)
    if rob.rot_full:
        _orientation_error(rob, run, k, n)
    feedback(ctl.method, ctl.gains, ctl.fz_meta, ctl.fz_tab, tk, run.w_int, dt, dims)
    task_accel(d3[2], Jd, qd, tk, b, dims)
    if rob.exact:
        _so3_accel(rob, run, n)
    inv = ctl.inv_kind
    lam2 = normal_equations(inv, ctl.eps, ctl.lmax, J, G, W, dims)
    ns = ctl.ns_kind != NS_NONE and m < n
    if ns:
        nullspace_task(ctl.ns_kind, ctl.ns_gain, ctl.ns_vecs, q, qd, J, run.a0, run.a1)
        nullspace_solve(G, W, run.a1, m)
    back_substitute(inv, J, G, b, y, qdd, dims)
    if ns:
        nullspace_add(J, run.a0, run.a1, qdd, m, n)
    record_row(Recording(True, run.QQ, run.XE, run.LAM), k, q, qd, tk, lam2, dims)
    code = OK
    if divergence(q, qd, qdd, tk, run.bound, run.fail, dims):
        code = first_failure(run.fail, run.bound, n, m)
    return code


@compiled(INLINE)
def left_limits(ctl, q, qd, n):
    """Whether ``q, qd`` left the joint limits ``ctl`` enforces (False when none are)."""
    return ctl.lim_check and _left_limits(ctl, q, qd, n)


@compiled(JIT)
def urdf_command(k, rob, ctl, run):
    """Sample ``k`` up to the command: `urdf_step` without the integration.

    ``run.qdd`` holds the commanded acceleration (rad/s^2); a loop whose plant
    integrates (the MuJoCo loop of `afstik.fast.mujoco_loop`) advances
    ``run.q, run.qd`` itself. Returns ``OK`` or a divergence code.
    """
    _model_kinematics(rob, run, run.q.size, rob.rows.size)
    _measured_x(rob, run, k, rob.rows.size)
    return control_law(k, rob, ctl, run)


@compiled(JIT)
def urdf_step(k, rob, ctl, run):
    """Sample ``k`` of the closed loop, after Pinocchio has filled ``rob``'s views.

    Returns ``OK``, a divergence code (``BAD_*``, ``BIG_E``; the row is
    recorded, the state not advanced) or `NEED_CLAMP` (the integrated
    state left the joint limits: the caller clamps it).
    """
    q, qd = run.q, run.qd
    n = q.size
    _model_kinematics(rob, run, n, rob.rows.size)
    _measured_x(rob, run, k, rob.rows.size)
    code = control_law(k, rob, ctl, run)
    if code == OK:
        hold(q, qd, run.qdd, run.dt, Dims(q, rob.rows, ()))
        if left_limits(ctl, q, qd, n):
            code = NEED_CLAMP
    return code


# -- actuator limits and measurement delay --------------------------------------------
class TrueState(NamedTuple):
    """The true state of one compiled URDF run with actuator limits or a measurement delay.

    ``q, qd`` (n,): the plant's state (rad, rad/s), which the plant (the zero-order
    hold, or RNEA and MuJoCo) acts on and the run records; without delay the very
    arrays the controller reads. ``hq, hqd`` (delay + 1, n): the ring buffers of
    `afstik.fast.step.delay_ring`. ``a`` (n,): the applied acceleration the MuJoCo
    loop hands to its torque layer (rad/s^2), the command saturated.
    """

    q: np.ndarray
    qd: np.ndarray
    hq: np.ndarray
    hqd: np.ndarray
    a: np.ndarray


@compiled(JIT)
def observe(k, lim, st, q, qd):
    """What the controller sees at sample ``k`` into ``q, qd``: the true state of
    ``lim.delay`` samples ago (the initial one before that), as
    [`MeasurementDelay`][afstik.sim.actuators.MeasurementDelay] gives it.

    ``lim``: the run's `PlantLimits`; ``st``: its `TrueState`.
    """
    delayed_state(st.hq, st.hqd, st.q, st.qd, q, qd, k, Dims(q, q, ()))


@compiled(INLINE)
def _true_row(k, code, lim, st, run):
    """Under a delay, row ``k`` records the true ``q, qd`` (the command recorded the seen
    ones) and divergence is judged on them, as the readable loop does; returns the code."""
    if lim.delay == 0:
        return code
    q, qd, QQ = st.q, st.qd, run.QQ
    n = q.size
    for j in range(n):
        QQ[0, k, j] = q[j]
        QQ[1, k, j] = qd[j]
    out = OK
    if divergence(q, qd, run.qdd, run.tk, run.bound, run.fail, Dims(q, run.x, ())):
        out = first_failure(run.fail, run.bound, n, run.x.size)
    return out


@compiled(JIT)
def actuate(k, code, lim, st, run):
    """After the command of sample ``k`` (``code`` from it) on a plant that realises the
    acceleration (MuJoCo): the true row (`_true_row`), then, when ``OK``, ``st.a`` gets
    ``run.qdd`` saturated on the true ``qd`` as
    [`ActuatorLimits.saturate`][afstik.sim.actuators.ActuatorLimits.saturate] does
    (`afstik.fast.step.saturated_accel`, counted into ``lim.counts``). Returns the code.
    """
    code = _true_row(k, code, lim, st, run)
    if code == OK:
        qd, a, qdd = st.qd, st.a, run.qdd
        n = qd.size
        sat = limits_active(lim.qd_max, lim.qdd_max, n)
        for j in range(n):
            v = qdd[j]
            if sat:
                v = saturated_accel(lim.qd_max, lim.qdd_max, lim.counts, qd, v, run.dt, j)
            a[j] = v
    return code


@compiled(JIT)
def advance(k, code, lim, st, run, ctl):
    """After the command of sample ``k`` on the kinematic plant: the true row
    (`_true_row`), then, when ``OK``, the zero-order hold of the true state, under the
    actuator limits as [`ActuatorLimits.step`][afstik.sim.actuators.ActuatorLimits.step]
    (`afstik.fast.step.saturated_step`). Returns the code, or `NEED_CLAMP` when the
    state left the joint limits ``ctl`` enforces.
    """
    code = _true_row(k, code, lim, st, run)
    if code == OK:
        q, qd = st.q, st.qd
        dims = Dims(q, q, ())
        if limits_active(lim.qd_max, lim.qdd_max, q.size):
            saturated_step(lim.qd_max, lim.qdd_max, lim.counts, q, qd, run.qdd, run.dt, dims)
        else:
            hold(q, qd, run.qdd, run.dt, dims)
        if left_limits(ctl, q, qd, q.size):
            code = NEED_CLAMP
    return code


def plant_state(state: dict, actuators, delay_steps: int) -> tuple:
    """``(lim, st, limited)`` of a run whose controller reads ``state["q"], state["qd"]``:
    its `PlantLimits`, its `TrueState` (the true state a copy of the initial one under a
    delay, else those arrays) and whether it has actuator limits or a delay."""
    qv, qdv = state["q"], state["qd"]
    n = qv.size
    lim = pack_plant_limits(actuators, delay_steps, n)
    delay = lim.delay
    qt, qdt = (qv.copy(), qdv.copy()) if delay else (qv, qdv)
    hq, hqd = delay_ring(qt, qdt, delay, n)
    return lim, TrueState(qt, qdt, hq, hqd, np.zeros(n)), actuators is not None or delay > 0


def saturation_counts(actuators, lim) -> None:
    """Write a compiled run's saturation counts (``lim.counts``) into ``actuators`` (if any)."""
    if actuators is not None:
        actuators.qd_saturations[:] = lim.counts[SAT_QD]
        actuators.qdd_saturations[:] = lim.counts[SAT_QDD]


_DIVERGED = (BAD_Q, BAD_QD, BAD_QDD, BAD_E, BIG_E)


# -- dispatch and packing -----------------------------------------------------------------
def _urdf_of(kin):
    """``(robot, S)`` for a URDFRobot, or a PerturbedJacobian and/or JointOffsetModel of one,
    else ``(None, None)``."""
    from afstik.kinematics.urdf import URDFRobot

    offset = _offset_model(kin)
    if offset is None:
        return model_of(kin, URDFRobot)
    robot, S = model_of(offset.base, URDFRobot)
    if robot is not None and offset is not kin:
        S = np.asarray(kin.scale, dtype=float) * S
    return robot, S


def _offset_model(kin):
    """The JointOffsetModel of ``kin`` (itself, or under a PerturbedJacobian), or None."""
    from afstik.sim.uncertainty import JointOffsetModel, PerturbedJacobian

    inner = kin.base if type(kin) is PerturbedJacobian else kin
    return inner if type(inner) is JointOffsetModel else None


def joint_offsets_of(kin) -> np.ndarray | None:
    """The joint offsets ``delta`` (rad) of a model that Pinocchio evaluates at ``q - delta``
    ([`JointOffsetModel`][afstik.sim.uncertainty.JointOffsetModel]), or None."""
    offset = _offset_model(kin)
    return None if offset is None else np.ascontiguousarray(offset.offsets, dtype=float)


def constrained(controller) -> bool:
    """Whether the controller's inverse is the constrained (QP) step."""
    from afstik.constraints.step import ConstrainedStep

    return type(controller.inverse) is ConstrainedStep


def is_urdf_model(kin) -> bool:
    """Whether ``kin`` is a URDF robot (or a perturbed-Jacobian / joint-offset model of one)."""
    return _urdf_of(kin)[0] is not None


@functools.lru_cache(maxsize=1)
def _pinocchio_views_work() -> bool:
    """Whether this Pinocchio build exposes ``data.J`` and ``oMi`` as live numpy views."""
    from afstik.kinematics.urdf import require_pinocchio

    pin = require_pinocchio()
    model = pin.Model()
    j1 = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "j1")
    model.addJoint(j1, pin.JointModelRZ(), pin.SE3.Identity(), "j2")
    data = model.createData()
    J, R = data.J, data.oMi[2].rotation
    pin.computeJointJacobians(model, data, np.array([0.1, 0.2]))
    return bool(
        J.shape == (6, 2)
        and np.shares_memory(J, data.J)
        and abs(R[0, 1] + math.sin(0.3)) < 1e-15
        and J[5, 1] == 1.0
    )


def _views(robot, data):
    """Live views of ``data`` for ``robot``'s frame, and the frame constants."""
    frame = robot.model.frames[robot.frame_id]
    parent = frame.parentJoint
    Mi = data.oMi[parent]
    Rf = np.ascontiguousarray(frame.placement.rotation, dtype=float)
    pf = np.ascontiguousarray(frame.placement.translation, dtype=float)
    return Mi.rotation, Mi.translation, Rf, pf


def _support_mask(robot) -> np.ndarray:
    model = robot.model
    parent = model.frames[robot.frame_id].parentJoint
    mask = np.zeros(robot.n_joints)
    for j in model.supports[parent]:
        if j > 0:
            mask[model.joints[j].idx_v] = 1.0
    return mask


def _robot_record(controller, plant, data, pdata, measure):
    """The `RobotRecord` of one run: live views of ``data`` (and the plant's ``pdata``)."""
    from afstik.kinematics.urdf import TASK_AXES

    robot, S = _urdf_of(controller.model)
    n = robot.n_joints
    Rj, pj, Rf, pf = _views(robot, data)
    axes = tuple(robot.axes)
    rot = [i for i, a in enumerate(axes) if a.startswith("r")]
    if pdata is not None:
        Rj_p, pj_p, Rf_p, pf_p = _views(plant, pdata)
        R_ref_p = np.ascontiguousarray(plant.R_ref, dtype=float)
    else:
        Rj_p, pj_p, Rf_p, pf_p, R_ref_p = Rj, pj, Rf, pf, np.ascontiguousarray(robot.R_ref)
    # with one joint eigenpy hands the 6 x 1 matrices over as shape (6,): the
    # reshape is a view of the same memory, so the step still sees them live
    return _new_robot_record(
        data.J.reshape(6, n),
        data.dJ.reshape(6, n),
        Rj,
        pj,
        Rf,
        pf,
        _support_mask(robot),
        np.array([TASK_AXES.index(a) for a in axes], dtype=np.int64),
        np.ascontiguousarray(robot.R_ref, dtype=float),
        bool(rot),
        len(rot) == 3,
        int(rot[0]) if rot else 0,
        np.ascontiguousarray(S, dtype=float),
        pdata is not None,
        Rj_p,
        pj_p,
        Rf_p,
        pf_p,
        R_ref_p,
        bool(measure),
        bool(getattr(robot, "exact_orientation", False)),
    )


def null_space(sec, n: int) -> NullSpace:
    """The `NullSpace` record of a secondary task (or None)."""
    from afstik.controllers.nullspace import JointCentring

    z = np.zeros(n)
    c = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    if sec is None:
        return NullSpace(NS_NONE, 1.0, 1.0, z, z, z, z)
    if type(sec) is JointCentring:
        return NullSpace(NS_CENTRING, float(sec.kp), float(sec.kd), c(sec.centre), z, z, z)
    return NullSpace(NS_LIMITS, float(sec.kp), float(sec.kd), z, c(sec.lower), c(sec.upper),
                     c(sec.m))  # fmt: skip


def _control_record(controller, limits, n: int, dt: float):
    """The `ControlRecord` of one run at period ``dt`` (s)."""
    law = pack_controller(controller, dt)
    ns = null_space(controller.secondary, n)
    z = np.zeros(n)
    lim = (limits.lower, limits.upper, limits.velocity) if limits is not None else (z, z, z)
    return _new_control_record(
        int(law.method),
        law.gains,
        float(law.eps),
        float(law.lmax),
        law.fz_meta,
        law.fz_tab,
        int(inverse_kind(controller)),
        int(ns.kind),
        np.array([ns.kp, ns.kd], dtype=float),
        np.ascontiguousarray(np.stack([ns.c, ns.lo, ns.hi, ns.margin]), dtype=float),
        bool(limits is not None and limits.enforce),
        *(np.ascontiguousarray(a, dtype=float) for a in lim),
    )


def _run_record(q, qd, path, noise, dt, error_bound, n, m):
    """The `RunRecord` of one run (``path``: x_d, xd_d, xdd_d); the arrays it shares."""
    f = np.zeros
    c = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    rec = new_recording(path[0].shape[0], n, m)
    state = {"q": np.array(q, dtype=float), "qd": np.array(qd, dtype=float), "w_int": f(m),
             "QQ": rec.QQ, "XE": rec.XE, "LAM": rec.LAM, "fail": f((4, max(n, m)))}  # fmt: skip
    # qdd tk x xm d3 b y J Jd G W a0 a1 R p J6 dJ6 T1 T2 c3 v6 e3 wv so3v
    scratch = (f(n), f((T_ROWS, m)), f(m), f(m), f((3, m)), f(m), f(m), f((m, n)), f((m, n)),
               f((m, m)), f((m, m)), f(n), f(m), f((3, 3)), f(3), f((6, n)), f((6, n)),
               f((3, 3)), f((3, 3)), f(3), f(6), f(3), f(3), f((6, 3)))  # fmt: skip
    run = _new_run_record(
        *(c(a) for a in path),
        np.zeros((0, m)) if noise is None else c(noise),
        float(dt),
        float(error_bound),
        *state.values(),
        *scratch,
    )
    state["qdd"] = scratch[0]  # the command, for loops whose plant integrates
    state["x"] = scratch[2]  # the task coordinates a step uses (a user's loop may set them)
    return run, state, rec


def _entry_point(dispatcher, args) -> Callable[..., int]:
    """The compiled overload of ``dispatcher`` for ``args``, called without type dispatch.

    Numba's dispatcher types every argument on every call; for the three records
    that costs more than the step itself (measured 4.4 us against 0.3 us). This
    compiles (or loads from the cache) the overload for these argument types once
    and returns its entry point; if numba does not expose one, the dispatcher.
    """
    from numba import typeof

    dispatcher.compile(tuple(typeof(a) for a in args))
    cres = dispatcher.overloads.get(tuple(typeof(a) for a in args))
    return getattr(cres, "entry_point", None) or dispatcher


class CompiledRun(NamedTuple):
    """The Pinocchio side and the records of one compiled URDF run (see `prepare_run`).

    ``data`` (and the plant's ``pdata``, or None) are the run's own Pinocchio
    data, whose memory ``rob`` views; ``state`` maps ``q, qd, w_int, QQ, XE,
    LAM, fail, qdd, x`` to the arrays the compiled step updates in place;
    ``offsets`` (rad, or None): the model's joint offsets, so that a loop hands
    Pinocchio the model's angles ``q - offsets``
    ([`model_angles`][afstik.fast.urdf_step.model_angles]).
    """

    pin: Any
    robot: Any
    data: Any
    pmodel: Any
    pdata: Any
    rob: Any
    ctl: Any
    run: Any
    state: dict
    rec: Any
    offsets: np.ndarray | None = None


def model_angles(offsets, q, out):
    """The angles the controller's model is evaluated at: ``q - offsets`` into ``out`` (rad),
    or ``q`` itself when ``offsets`` is None."""
    return q if offsets is None else np.subtract(q, offsets, out=out)


def prepare_run(controller, plant, q, qd, path, noise, dt, error_bound, limits) -> CompiledRun:
    """Pinocchio data, the three records and the shared arrays of one compiled URDF run.

    ``path``: ``(x_d, xd_d, xdd_d)``, each (N, m); the other arguments as in
    `run_arrays`. Pinocchio's kinematics are filled at ``(q, qd)``.
    """
    from afstik.kinematics.urdf import require_pinocchio

    pin = require_pinocchio()
    robot, _ = _urdf_of(controller.model)
    n, m = robot.n_joints, robot.n_axes
    data = robot.model.createData()  # the fast path's own, so the readable one stays untouched
    offsets = joint_offsets_of(controller.model)
    qm = model_angles(offsets, np.asarray(q, dtype=float), np.empty(n))
    pin.computeJointJacobiansTimeVariation(robot.model, data, robot.configuration(qm), qd)
    pdata = None
    if plant is not None and plant is not controller.model:
        pdata = plant.model.createData()
        pin.forwardKinematics(plant.model, pdata, plant.configuration(q))
    rob = _robot_record(controller, plant, data, pdata, pdata is not None or noise is not None)
    ctl = _control_record(controller, limits, n, dt)
    run, A, rec = _run_record(q, qd, path, noise, dt, error_bound, n, m)
    pmodel = plant.model if pdata is not None else None
    return CompiledRun(pin, robot, data, pmodel, pdata, rob, ctl, run, A, rec, offsets)


def finish_run(controller, cr: CompiledRun, code: int, last: int, status: str, reason: str,
               dt: float, error_bound: float, qrun=None) -> FastRun:  # fmt: skip
    """The [`FastRun`][afstik.fast.pack.FastRun] of a compiled run that ended with ``code``
    after ``last`` samples; leaves ``controller`` in its end state (and, with ``qrun``,
    the constrained step's records in its
    [`ConstrainedStep`][afstik.constraints.step.ConstrainedStep])."""
    if qrun is not None:
        qrun.finish()
    robot, A = cr.robot, cr.state
    n, m = robot.n_joints, robot.n_axes
    out = recorded_arrays(cr.rec)
    end_state(controller, out, last, A["w_int"])
    if code in _DIVERGED:
        fail = A["fail"]
        axis = int(np.argmax(np.abs(fail[3, :m]) > error_bound)) if code == BIG_E else -1
        why = divergence_reason(code, axis, fail, n, m, robot.axes, error_bound)
        return FastRun(out, "diverged", f"t = {(last - 1) * dt:.6g} s: {why}", last)
    return FastRun(out, status, reason, last)


def clamp_in_place(limits, q, qd, k: int) -> None:
    """``q, qd`` (rad, rad/s) clamped into the joint limits in place; ``limits`` records
    the clamp at sample ``k``."""
    q2, qd2 = limits.clamp(q, qd, k)
    q[:] = q2
    qd[:] = qd2


def interrupted(k: int, dt: float) -> tuple:
    """``(status, last, code, reason)`` of a run stopped by Ctrl-C at sample ``k`` (dt in s)."""
    return "interrupted", k, OK, f"interrupted at t = {k * dt:.6g} s"
