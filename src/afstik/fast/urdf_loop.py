"""The loop of a compiled URDF run on the kinematic plant, and when a run can take it.

[`run_arrays`][afstik.fast.urdf_loop.run_arrays] calls Pinocchio and then the compiled step
of [`afstik.fast.urdf_step`][afstik.fast.urdf_step] once per sample (or, with
``inverse="qp"``, the constrained step of [`afstik.fast.qp_step`][afstik.fast.qp_step]);
[`unsupported_reason`][afstik.fast.urdf_loop.unsupported_reason] says why a run cannot, or
``""``. The step modules never import this one, so the constrained step can
build on `afstik.fast.urdf_step` without an import cycle; the loops (this one and
`afstik.fast.mujoco_loop`) choose between the two steps.

Units: rad, m, s.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from afstik.fast.pack import FastRun
from afstik.fast.qp_step import QPRun
from afstik.fast.qp_step import unsupported_reason as qp_reason
from afstik.fast.records import OK
from afstik.fast.urdf_step import (
    NEED_CLAMP,
    _entry_point,
    _pinocchio_views_work,
    _urdf_of,
    advance,
    clamp_in_place,
    constrained,
    finish_run,
    interrupted,
    model_angles,
    observe,
    plant_state,
    prepare_run,
    saturation_counts,
    urdf_command,
    urdf_step,
)

__all__ = ["unsupported_reason", "controller_reason", "run_arrays", "drive"]


def unsupported_reason(controller, plant=None, limits=None) -> str:
    """Why this URDF run cannot use the compiled step, or ``""`` if it can.

    Everything not listed here runs compiled: the five methods (the fuzzy
    supervisor of [`FuzzySupervisor`][afstik.fuzzy.supervisor.FuzzySupervisor] with any
    [`SupervisorSpec`][afstik.fuzzy.spec.SupervisorSpec]: 1-2 inputs, up to 9 sets, both
    t-norms, Kd modes and output modes), the exact and DLS inverses with ``m <= n``,
    position and subset tasks, pose tasks with either orientation error
    (``"exact"`` SO(3) rates or ``"approx"``), null-space centring and joint-limit
    avoidance, joint limits enforced / avoided / off, measurement noise, a
    plant that is another URDF robot with the same joints and task axes (a
    tool offset), and a model with a Jacobian error and joint offsets
    ([`Uncertainty.miscalibrated`][afstik.sim.uncertainty.Uncertainty.miscalibrated]:
    Pinocchio is called at the model's angles ``q - delta``, the plant's at ``q``).
    """
    why = controller_reason(controller)
    if why:
        return why
    robot, _ = _urdf_of(controller.model)
    if robot is None:
        return f"model {controller.model.name!r} is not a URDF robot"
    if robot.n_axes > robot.n_joints:
        return "more task axes than joints (m > n) has no compiled form"
    if plant is not None and plant is not controller.model:
        from afstik.kinematics.urdf import URDFRobot

        if type(plant) is not URDFRobot:
            return f"plant {plant.name!r} is not a URDF robot"
        if plant.n_joints != robot.n_joints or tuple(plant.axes) != tuple(robot.axes):
            return "plant and model differ in joints or task axes"
    if limits is not None and type(limits).__name__ != "JointLimits":
        return f"joint limits {type(limits).__name__} have no compiled form"
    if not _pinocchio_views_work():
        return "this Pinocchio build does not expose data.J and oMi as numpy views"
    return ""


def controller_reason(controller) -> str:
    """Why the controller has no compiled form in the records' step (`afstik.fast.urdf_step`,
    also the planar arms' constrained step), or ``""``: its method, inverse (the constrained
    step: [`afstik.fast.qp_step.unsupported_reason`][afstik.fast.qp_step.unsupported_reason]),
    fuzzy supervisor or null-space task."""
    from afstik.controllers.fuzzy import FuzzySelfTuningCIK
    from afstik.controllers.inverse import DampedLeastSquares, ExactInverse
    from afstik.controllers.nullspace import JointCentring, JointLimitAvoidance
    from afstik.fast.pack import _METHOD
    from afstik.fuzzy.supervisor import FuzzySupervisor

    if type(controller) not in _METHOD:
        return f"controller {type(controller).__name__} has no compiled form"
    if constrained(controller):
        why = qp_reason(controller)
        if why:
            return why
    elif type(controller.inverse) not in (ExactInverse, DampedLeastSquares):
        return f"inverse {type(controller.inverse).__name__} has no compiled form"
    if isinstance(controller, FuzzySelfTuningCIK) and type(controller.supervisor) is not (
        FuzzySupervisor
    ):
        return "FuzzySupervisor subclasses have no compiled form (any SupervisorSpec has)"
    sec = getattr(controller, "secondary", None)
    if sec is not None and type(sec) not in (JointCentring, JointLimitAvoidance):
        return f"null-space task {type(sec).__name__} has no compiled form"
    return ""


def run_arrays(
    controller, plant, q, qd, x_d, xd_d, xdd_d, noise, dt, error_bound, limits=None,
    *, actuators=None, delay_steps=0,
) -> FastRun:  # fmt: skip
    """Simulate a URDF run with the compiled step; returns a [`FastRun`][afstik.fast.pack.FastRun].

    The same contract as [`run_arrays`][afstik.fast.simulate_fast.run_arrays], plus
    ``limits``: with ``"enforce"`` the state is clamped through
    ``limits.clamp`` (which records every clamp) whenever the compiled step
    reports that it left the limits. With ``actuators``
    ([`ActuatorLimits`][afstik.sim.actuators.ActuatorLimits]) or ``delay_steps`` the
    step stops at the command ([`urdf_command`][afstik.fast.urdf_step.urdf_command]) and
    [`advance`][afstik.fast.urdf_step.advance] holds the true state (saturated,
    counts written back into ``actuators``), while Pinocchio and the controller see
    the state of ``delay_steps`` samples ago ([`observe`][afstik.fast.urdf_step.observe]),
    as in the readable loop.
    """
    cr = prepare_run(controller, plant, q, qd, (x_d, xd_d, xdd_d), noise, dt, error_bound, limits)
    pin = cr.pin
    robot, model, data, pdata, pmodel = cr.robot, cr.robot.model, cr.data, cr.pdata, cr.pmodel
    cont = bool(robot.continuous.any())
    pcont = pdata is not None and bool(plant.continuous.any())
    jjtv = pin.computeJointJacobiansTimeVariation
    fk: Any = pin.forwardKinematics
    qv, qdv = cr.state["q"], cr.state["qd"]  # the arrays the compiled step updates in place
    off, qm = cr.offsets, np.empty_like(qv)  # the model's joint offsets and angles
    lim, st, limited = plant_state(cr.state, actuators, delay_steps)
    see: Any = _entry_point(observe, (0, lim, st, qv, qdv)) if lim.delay else None

    def kinematics(k):
        if see is not None:  # the controller's (q, qd): the true state of delay samples ago
            see(k, lim, st, qv, qdv)
        # Pinocchio's configuration differs from the angles with continuous joints only
        qs = model_angles(off, qv, qm)
        jjtv(model, data, robot.configuration(qs) if cont else qs, qdv)
        if pdata is not None:
            fk(pmodel, pdata, plant.configuration(qv) if pcont else qv)

    N = x_d.shape[0]
    step = _entry_point(urdf_command if limited else urdf_step, (0, cr.rob, cr.ctl, cr.run))
    qrun = None
    if constrained(controller):  # the QP step of afstik.fast.qp_step in place of urdf_step
        qrun = QPRun(controller.inverse, cr, N, integrate=not limited)
        step = qrun.command(cr)
    if limited:  # the command, then the hold of the true state in `advance`
        command = step
        hold_true = _entry_point(advance, (0, 0, lim, st, cr.run, cr.ctl))

        def step(k, rob, ctl, run):
            return hold_true(k, command(k, rob, ctl, run), lim, st, run, ctl)

    status, reason, last, code = drive(cr, step, N, dt, limits, kinematics, (st.q, st.qd))
    saturation_counts(actuators, lim)
    return finish_run(controller, cr, code, last, status, reason, dt, error_bound, qrun)


def drive(
    cr, step, N: int, dt: float, limits, kinematics=None, true_state=None
) -> tuple[str, str, int, int]:
    """The loop over the ``N`` samples of a compiled run on the kinematic plant.

    Per sample: ``kinematics(k)`` (Pinocchio's calls; None when the compiled step
    evaluates the kinematics itself, as for planar arms), then ``step(k, rob, ctl,
    run)``; a `NEED_CLAMP` code clamps the state through ``limits``: ``true_state``,
    ``(q, qd)`` (default the run's own ``q, qd``). Returns
    ``(status, reason, last, code)`` for [`finish_run`][afstik.fast.urdf_step.finish_run].
    """
    rob, ctl, run = cr.rob, cr.ctl, cr.run
    qv, qdv = true_state or (cr.state["q"], cr.state["qd"])
    status, reason, last, code = "ok", "", N, OK
    k = 0
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            for k in range(N):
                if kinematics is not None:
                    kinematics(k)
                code = step(k, rob, ctl, run)
                if code:
                    if code != NEED_CLAMP:
                        last = k + 1
                        break
                    clamp_in_place(limits, qv, qdv, k + 1)
                    code = OK
    except KeyboardInterrupt:
        status, last, code, reason = interrupted(k, dt)
    return status, reason, last, code
