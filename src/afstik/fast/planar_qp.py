"""The compiled constrained (QP) step for planar arms: the URDF robots' QP, planar kinematics.

``simulate(..., backend="auto" | "fast")`` runs a planar arm whose controller has
``inverse="qp"`` (a [`ConstrainedStep`][afstik.constraints.step.ConstrainedStep]) through this
module when [`unsupported_reason`][afstik.fast.planar_qp.unsupported_reason] is empty. It is
the constrained step of [`afstik.fast.qp_step`][afstik.fast.qp_step] with the planar
kinematics in place of Pinocchio's: each sample ``k`` costs

1. the compiled `planar_qp_rows`: the arm's ``x``, ``J S`` and ``Jdot S``
   (`afstik.fast.kernels.planar_evaluate`, the planar kernels' own), the
   measured ``x`` (the plant's fk plus the noise), the control law of the URDF step
   ([`control_law`][afstik.fast.urdf_step.control_law]: feedback, ``qdd_u`` with its null-space
   task, recording, divergence detection) and the QP data
   ([`qp_data`][afstik.fast.qp_step.qp_data]);
2. DAQP's C ``daqp_quadprog`` when the step has limits, then
   [`qp_finish`][afstik.fast.qp_step.qp_finish] (``qdd = qdd_u + delta``, the records, the
   zero-order hold);

driven by the loop of the URDF runs ([`drive`][afstik.fast.urdf_loop.drive]), which clamps
the state through the same ``JointLimits.clamp`` when a run enforces joint limits. The
records are the URDF step's (`ControlRecord`, `RunRecord`, `QPData`) and a
`PlanarArmRecord` in place of its `RobotRecord`. The readable step stays the oracle: the
tests run both to 1e-9.

Units: rad, m, s.
"""

from __future__ import annotations

import numpy as np
from numba.experimental import structref

from afstik.fast.jit import INLINE, JIT, compiled
from afstik.fast.kernels import planar_evaluate, planar_fk
from afstik.fast.pack import FastRun, arm_reason, model_of
from afstik.fast.qp_step import QPRun, qp_data
from afstik.fast.records import Dims
from afstik.fast.urdf_loop import controller_reason, drive
from afstik.fast.urdf_step import (
    CompiledRun,
    _control_record,
    _Record,
    _run_record,
    control_law,
    finish_run,
)

__all__ = ["unsupported_reason", "run_arrays", "planar_qp_rows", "PlanarArmRecord"]


@structref.register
class PlanarArmRecordType(_Record):
    """Numba type of `PlanarArmRecord`."""


class PlanarArmRecord(structref.StructRefProxy):
    """A planar arm as the URDF step's control law reads a robot.

    ``geo`` (2 + m, n): the model's link lengths (m), joint offsets (rad) and the rows of
    its Jacobian scale ``S`` (`afstik.fast.kernels.planar_evaluate`);
    ``a_p, off_p`` (n,): the plant's; ``measure``: take ``x`` from the plant's fk plus the
    noise; ``cs`` (3, n): scratch; ``rows`` (m,): the task axes' indices (their number is
    what the control law reads); ``rot_full``, ``rot0``, ``exact``: no SO(3) rows (a planar
    pose angle is a plain coordinate).
    """


_PLANAR_FIELDS = "geo a_p off_p measure cs rows rot_full rot0 exact".split()
structref.define_proxy(PlanarArmRecord, PlanarArmRecordType, _PLANAR_FIELDS)


@compiled({"cache": True})
def _new_planar_record(*fields):
    return PlanarArmRecord(*fields)


@compiled(INLINE)
def _planar_command(k, rob, ctl, run):
    """Sample ``k`` up to the command (``run.qdd``): the planar kinematics, then the control law."""
    q, x, noise = run.q, run.x, run.noise
    dims = Dims(q, rob.rows, ())
    m = rob.rows.size
    planar_evaluate(rob.geo, q, run.qd, run.xm, run.J, run.Jd, rob.cs, dims)
    if rob.measure:
        planar_fk(rob.a_p, rob.off_p, q, x, dims)
        if noise.shape[0] > 0:
            for i in range(m):
                x[i] = x[i] + noise[k, i]
    else:
        for i in range(m):
            x[i] = run.xm[i]
    return control_law(k, rob, ctl, run)


@compiled(JIT)
def planar_qp_rows(k, rob, ctl, run, qp):
    """Sample ``k`` of a planar arm up to the QP: the command ``qdd_u`` in ``run.qdd`` and the
    QP data in ``qp`` (as [`qp_rows`][afstik.fast.qp_step.qp_rows] for URDF robots)."""
    code = _planar_command(k, rob, ctl, run)
    qp_data(k, rob, run, qp)
    return code


def unsupported_reason(controller, plant=None, limits=None, plant_limits: bool = False) -> str:
    """Why this planar run with the constrained step cannot run compiled, or ``""``.

    Compiled: the five methods, the constrained step of
    [`afstik.fast.qp_step.unsupported_reason`][afstik.fast.qp_step.unsupported_reason] with
    acceleration, velocity and position limits (a planar arm has no dynamics model, so no
    torque limit), null-space centring and joint-limit avoidance, joint limits enforced /
    avoided / off, measurement noise, a plant that is another planar arm with the same
    joints and task, a model with a Jacobian error (``PerturbedJacobian``).
    ``plant_limits``: the run has actuator limits or a measurement delay (not compiled here).
    """
    from afstik.constraints import TorqueLimit

    why = controller_reason(controller)
    if why:
        return why
    if any(type(lim) is TorqueLimit for lim in controller.inverse.limits):
        return "a torque limit on a planar arm (which has no dynamics model) has no compiled form"
    why = arm_reason(controller.model, plant)
    if why:
        return why
    if plant_limits:
        return "actuator limits and measurement delay with qp on a planar arm have no compiled form"
    if limits is not None and type(limits).__name__ != "JointLimits":
        return f"joint limits {type(limits).__name__} have no compiled form"
    return ""


def _planar_record(controller, plant, measure: bool):
    """The `PlanarArmRecord` of a run of ``controller``'s planar model measured on ``plant``."""
    from afstik.kinematics.planar import PlanarArm

    arm, S = model_of(controller.model, PlanarArm)
    p_arm = arm if plant is None or plant is controller.model else model_of(plant, PlanarArm)[0]
    c = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    geo = c(np.vstack([arm.a, arm.joint_offsets, S]))
    rows = np.arange(arm.n_axes, dtype=np.int64)
    cs = np.zeros((3, arm.n_joints))
    return arm, _new_planar_record(geo, c(p_arm.a), c(p_arm.joint_offsets), bool(measure), cs,
                                   rows, False, 0, False)  # fmt: skip


def run_arrays(controller, plant, q, qd, path, noise, dt, error_bound, limits=None) -> FastRun:
    """Simulate a planar run with the compiled constrained step; a
    [`FastRun`][afstik.fast.pack.FastRun].

    ``path``: ``(x_d, xd_d, xdd_d)``, each (N, m); the rest as in
    [`afstik.fast.urdf_loop.run_arrays`][afstik.fast.urdf_loop.run_arrays]: with
    ``"enforce"`` joint limits the state is clamped through ``limits.clamp``.
    """
    measure = (plant is not None and plant is not controller.model) or noise is not None
    arm, rob = _planar_record(controller, plant, measure)
    n, m, N = arm.n_joints, arm.n_axes, path[0].shape[0]
    ctl = _control_record(controller, limits, n, dt)
    run, state, rec = _run_record(q, qd, path, noise, dt, error_bound, n, m)
    cr = CompiledRun(None, arm, None, None, None, rob, ctl, run, state, rec)
    qrun = QPRun(controller.inverse, cr, N, integrate=True)
    step = qrun.command(cr, planar_qp_rows)
    status, reason, last, code = drive(cr, step, N, dt, limits)
    out: FastRun = finish_run(controller, cr, code, last, status, reason, dt, error_bound, qrun)
    return out
