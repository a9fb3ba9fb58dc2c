"""The compiled MuJoCo loop: a URDF robot on the MuJoCo plant at compiled speed.

``simulate(..., plant=MujocoPlant(robot), backend="auto" | "fast")`` runs here
when [`unsupported_reason`][afstik.fast.mujoco_loop.unsupported_reason] is empty.
Each control period ``k`` makes only the calls that must be made, all into
memory allocated once per run:

0. with a measurement delay of ``d`` samples
   ([`MeasurementDelay`][afstik.sim.actuators.MeasurementDelay]), the compiled
   `observe`: the controller's ``(q, qd)`` become the true state of sample
   ``k - d`` (the initial state before that), from the ring buffers of the planar
   kernels (`afstik.fast.step.delay_ring`, `delayed_state`); `observe` and `actuate`
   are those of [`afstik.fast.urdf_step`][afstik.fast.urdf_step], which the URDF loop
   on the kinematic plant shares;
1. Pinocchio, ``computeJointJacobiansTimeVariation(model, data, q, qd)`` on the
   controller's nominal model at the state the controller sees (at ``q - delta``
   when the model has joint offsets; plus ``forwardKinematics`` on a measured
   robot that differs from it);
2. the compiled [`urdf_command`][afstik.fast.urdf_step.urdf_command]: the URDF
   step of [`afstik.fast.urdf_step`][afstik.fast.urdf_step] up to the command
   ``qdd`` (the same control law, recording and divergence detection);
   with actuator limits or a delay then the compiled `actuate`: under a delay the
   row records the true ``q, qd`` and divergence is judged on them, and with
   [`ActuatorLimits`][afstik.sim.actuators.ActuatorLimits] the command is saturated
   on the true ``qd`` as
   [`ActuatorLimits.saturate`][afstik.sim.actuators.ActuatorLimits.saturate] does
   (`afstik.fast.step.saturated_accel`, the planar kernels' own; the counts are
   written back into the ``ActuatorLimits`` at the end);
3. Pinocchio, ``rnea(model, data, q, qd, qdd)`` on the nominal model at the true
   state with the (saturated) command (the
   [`PinocchioRNEA`][afstik.plants.inverse_dynamics.PinocchioRNEA] torque layer),
   read from ``data.tau`` in place;
4. the compiled `apply_torque`: ``tau = clip(tau_rnea + w_k, -tau_max, tau_max)``
   (``w_k`` the plant's torque noise, drawn for the whole run up front from the
   same generator stream), the torque and every clip recorded, ``qpos``,
   ``qvel``, ``qfrc_applied`` written through numpy views of MuJoCo's data;
5. MuJoCo, ``mj_step(model, data)`` (``substeps`` times);
6. the compiled `read_state`: the new ``(q, qd)`` from ``qpos, qvel`` (NaN when
   MuJoCo's acceleration went bad or ``tau`` is not finite, as
   [`MujocoPlant.step_torque`][afstik.plants.mujoco.MujocoPlant.step_torque]
   returns), and whether it left the enforced joint limits (then the loop
   calls the same [`clamp`][afstik.sim.limits.JointLimits.clamp] as the
   readable loop, on the true state).

MuJoCo, RNEA, the records ``Q, QD``, the divergence test and the joint-limit
clamps act on the true state; the controller's kinematics (and the measured
robot's) on the state it sees, as in the readable loop's ``_python_loop``.

The readable loop of [`afstik.sim.simulator`][afstik.sim.simulator] with
[`MujocoPlant.step`][afstik.plants.mujoco.MujocoPlant.step] stays the oracle: the
tests run both to 1e-9. At the end the plant holds the same records (torques,
clips, ``qacc``) as after a readable run.

Units: rad, m, s, N m.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from afstik.errors import InputError, check_choice
from afstik.fast import BACKENDS
from afstik.fast.jit import JIT, compiled
from afstik.fast.pack import FastRun
from afstik.fast.qp_step import QPRun
from afstik.fast.records import OK
from afstik.fast.urdf_loop import unsupported_reason as urdf_reason
from afstik.fast.urdf_step import (
    NEED_CLAMP,
    _entry_point,
    _urdf_of,
    actuate,
    clamp_in_place,
    constrained,
    finish_run,
    interrupted,
    left_limits,
    model_angles,
    observe,
    plant_state,
    prepare_run,
    saturation_counts,
    urdf_command,
)
from afstik.plants.inverse_dynamics import PinocchioRNEA
from afstik.plants.mujoco import MujocoPlant

__all__ = [
    "choose_backend",
    "unsupported_reason",
    "config_reason",
    "run_arrays",
    "apply_torque",
    "read_state",
    "TorqueSide",
]


class TorqueSide(NamedTuple):
    """The plant side of one compiled MuJoCo run (numba reads it field by field).

    ``idx`` (n,): MuJoCo ``qpos``/``qvel`` index of each joint; ``lim`` (n,):
    torque limits (N m, inf where none); ``noise`` (N, n) torque noise (N m) or
    (0, n); ``qpos, qvel, qfrc, qacc``: live views of MuJoCo's data; ``tau``
    (n,): the period's applied torque; ``TAU`` (N, n) and ``CLIP`` (N n, 4):
    the records; ``counts`` (3,): periods applied, clips recorded, and whether
    ``qacc`` is taken by `read_state` (one sub-step) or after the first
    sub-step; ``qacc_first`` (n,): that acceleration (rad/s^2).
    """

    idx: np.ndarray
    lim: np.ndarray
    noise: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    qfrc: np.ndarray
    qacc: np.ndarray
    tau: np.ndarray
    TAU: np.ndarray
    CLIP: np.ndarray
    counts: np.ndarray
    qacc_first: np.ndarray


@compiled(JIT)
def apply_torque(k, tau_id, q, qd, ts):
    """Period ``k``'s torque: noise, limits, records, and the state handed to MuJoCo.

    ``tau_cmd = tau_id + noise[k]`` (N m), ``tau = clip(tau_cmd, -lim, lim)``
    (NaN stays NaN); a clip is recorded ``(k, j, tau_cmd_j, lim_j)`` when every
    ``tau_cmd`` is finite, as the readable plant does. Returns whether every
    applied torque is finite.
    """
    n = q.size
    tau, lim, idx = ts.tau, ts.lim, ts.idx
    noisy = ts.noise.shape[0] > 0
    all_finite = True
    for j in range(n):
        t = tau_id[j]
        if noisy:
            t = t + ts.noise[k, j]
        tau[j] = t
        if not np.isfinite(t):
            all_finite = False
    ok = True
    for j in range(n):
        t = tau[j]
        c = t
        if t > lim[j]:
            c = lim[j]
        elif t < -lim[j]:
            c = -lim[j]
        if c != t and all_finite:
            r = ts.counts[1]
            ts.CLIP[r, 0] = k
            ts.CLIP[r, 1] = j
            ts.CLIP[r, 2] = t
            ts.CLIP[r, 3] = lim[j]
            ts.counts[1] = r + 1
        if not np.isfinite(c):
            ok = False
        tau[j] = c
        ts.TAU[k, j] = c
        ts.qpos[idx[j]] = q[j]
        ts.qvel[idx[j]] = qd[j]
        ts.qfrc[idx[j]] = c
    ts.counts[0] = k + 1
    return ok


@compiled(JIT)
def keep_qacc(ts):
    """Keep MuJoCo's ``qacc`` after the first of several sub-steps (rad/s^2)."""
    for j in range(ts.idx.size):
        ts.qacc_first[j] = ts.qacc[ts.idx[j]]


@compiled(JIT)
def take_state(q, qd, ts, bad):
    """MuJoCo's new state into ``q, qd`` (NaN if ``bad``); ``qacc`` kept with one sub-step."""
    idx = ts.idx
    take_acc = ts.counts[2] == 1
    for j in range(q.size):
        if bad:
            q[j] = np.nan
            qd[j] = np.nan
        else:
            q[j] = ts.qpos[idx[j]]
            qd[j] = ts.qvel[idx[j]]
        if take_acc:
            ts.qacc_first[j] = ts.qacc[idx[j]]


@compiled(JIT)
def read_state(q, qd, ts, bad, ctl):
    """The state after MuJoCo's steps into ``q, qd`` (NaN if ``bad``).

    Returns `NEED_CLAMP` when it left the joint limits ``ctl`` enforces, else ``OK``.
    """
    n = q.size
    take_state(q, qd, ts, bad)
    code = OK
    if left_limits(ctl, q, qd, n):
        code = NEED_CLAMP
    return code


def choose_backend(backend, controller, plant, dynamics, limits=None) -> str:
    """Resolve ``"auto" | "fast" | "python"`` for a run on the dynamic plant ``dynamics``.

    ``"fast"`` when `unsupported_reason` is empty, else ``"python"``; an explicit
    ``"fast"`` that has no compiled loop raises
    [`InputError`][afstik.errors.InputError] naming the reason.
    """
    check_choice("backend", backend, BACKENDS)
    if backend == "python":
        return backend
    why = unsupported_reason(controller, plant, dynamics, limits)
    if why and backend == "fast":
        raise InputError(
            "backend", backend, f"auto or python with the {dynamics.name} plant here: {why}"
        )
    return "python" if why else "fast"


def unsupported_reason(controller, plant, dynamics, limits=None) -> str:
    """Why this run on ``dynamics`` has no compiled loop, or ``""`` if it has one.

    ``plant``: the robot ``x_e`` is measured on; ``dynamics``: the
    [`MujocoPlant`][afstik.plants.mujoco.MujocoPlant]. Compiled: every controller,
    task and joint-limit handling that the URDF step compiles
    ([`afstik.fast.urdf_loop.unsupported_reason`][afstik.fast.urdf_loop.unsupported_reason]),
    with the Pinocchio RNEA torque layer, payload, friction, torque noise,
    torque limits, any number of sub-steps, actuator limits and a measurement delay.
    """
    from afstik.fast import AVAILABLE

    if type(dynamics) is not MujocoPlant:
        return f"plant {dynamics.name!r} has no compiled loop"
    if not AVAILABLE:  # pragma: no cover - numba is a core dependency
        return "numba is not installed"
    why = urdf_reason(controller, plant, limits) or config_reason(controller.model)
    if why:
        return why
    torque = dynamics.inverse_dynamics
    if type(torque) is not PinocchioRNEA:
        return f"torque layer {type(torque).__name__} has no compiled form (PinocchioRNEA has)"
    if torque.n_joints != controller.model.n_joints:
        return "the torque layer and the controller's model differ in joints"
    return ""


def config_reason(model) -> str:
    """Why a model's joint angles are not its Pinocchio configuration (``""`` if they are).

    The compiled MuJoCo loop and `afstik.fast.user_step.FastStep` hand ``q``
    to Pinocchio as is, which needs ``nq == nv`` (no continuous joints).
    """
    robot, _ = _urdf_of(model)
    pmodel = getattr(robot if robot is not None else model, "model", None)
    if pmodel is not None and pmodel.nq != pmodel.nv:
        return "joints whose Pinocchio configuration is not the angle (continuous joints)"
    return ""


def _torque_side(dynamics: MujocoPlant, N: int, n: int) -> TorqueSide:
    """The `TorqueSide` of one run of ``N`` periods on ``dynamics`` (its noise drawn here)."""
    d = dynamics.data
    return TorqueSide(
        np.ascontiguousarray(dynamics.joint_index, dtype=np.int64),
        np.ascontiguousarray(dynamics.effort_limit, dtype=float),
        np.ascontiguousarray(dynamics.noise_draws(N), dtype=float),
        d.qpos,
        d.qvel,
        d.qfrc_applied,
        d.qacc,
        np.zeros(n),
        np.full((N, n), np.nan),
        np.zeros((N * n, 4)),
        np.array([0, 0, int(dynamics.substeps == 1)], dtype=np.int64),
        np.array(dynamics.qacc, dtype=float),
    )


def run_arrays(
    controller, plant, dynamics, q, qd, path, noise, dt, error_bound, limits=None,
    *, actuators=None, delay_steps=0,
) -> FastRun:  # fmt: skip
    """Simulate on the MuJoCo plant ``dynamics`` with the compiled loop.

    The contract of [`afstik.fast.urdf_loop.run_arrays`][afstik.fast.urdf_loop.run_arrays]
    (``path``: ``(x_d, xd_d, xdd_d)``, each (N, m)), with ``dynamics.step`` in
    place of the zero-order hold; ``dynamics`` must have been reset. ``actuators``
    ([`ActuatorLimits`][afstik.sim.actuators.ActuatorLimits], optional; reset) saturates
    the command before the torque layer and gets the saturation counts written back;
    ``delay_steps`` (samples) delays the state the controller sees, as in the readable
    loop. Leaves the controller in its end state and the plant holding the run's
    torques and clips.
    """
    import mujoco

    N = path[0].shape[0]
    cr = prepare_run(controller, plant, q, qd, path, noise, dt, error_bound, limits)
    pin, model, data, pdata, pmodel = cr.pin, cr.robot.model, cr.data, cr.pdata, cr.pmodel
    rob, ctl, run, A = cr.rob, cr.ctl, cr.run, cr.state
    n = model.nv
    rmodel = dynamics.inverse_dynamics.model
    rdata = rmodel.createData()
    tau_id = rdata.tau  # a live view: rnea writes it in place
    qv, qdv, qdd = A["q"], A["qd"], A["qdd"]
    off, qm = cr.offsets, np.empty_like(qv)  # the model's joint offsets and angles
    # qt, qdt: the true state; qv, qdv: what the controller sees (the same arrays
    # without delay); acc: what the torque layer realises (the saturated command)
    lim, st, limited = plant_state(A, actuators, delay_steps)
    delay, qt, qdt = lim.delay, st.q, st.qd
    acc = st.a if limited else qdd
    dynamics.set_period(dt)
    ts = _torque_side(dynamics, N, n)
    m_mj, d_mj, mj_step, substeps = dynamics.model, dynamics.data, mujoco.mj_step, dynamics.substeps
    warn = d_mj.warning[mujoco.mjtWarning.mjWARN_BADQACC]  # live: its count grows in place
    jjtv, fk, rnea = pin.computeJointJacobiansTimeVariation, pin.forwardKinematics, pin.rnea
    command = _entry_point(urdf_command, (0, rob, ctl, run))
    qrun = None
    if constrained(controller):  # the QP step of afstik.fast.qp_step in place of urdf_command
        qrun = QPRun(controller.inverse, cr, N, integrate=False)
        command = qrun.command(cr)
    apply = _entry_point(apply_torque, (0, tau_id, qt, qdt, ts))
    read = _entry_point(read_state, (qt, qdt, ts, False, ctl))
    see: Any = _entry_point(observe, (0, lim, st, qv, qdv)) if delay else None
    actuated: Any = _entry_point(actuate, (0, 0, lim, st, run)) if limited else None
    keep: Any = _entry_point(keep_qacc, (ts,))
    status, reason, last, code = "ok", "", N, OK
    seen = warn.number
    k = 0
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            for k in range(N):
                if delay:
                    see(k, lim, st, qv, qdv)
                jjtv(model, data, model_angles(off, qv, qm), qdv)
                if pdata is not None:
                    fk(pmodel, pdata, qv)
                code = command(k, rob, ctl, run)
                if limited:
                    code = actuated(k, code, lim, st, run)
                if code:
                    last = k + 1
                    break
                rnea(rmodel, rdata, qt, qdt, acc)
                ok = apply(k, tau_id, qt, qdt, ts)
                mj_step(m_mj, d_mj)
                if substeps > 1:
                    keep(ts)
                    for _ in range(substeps - 1):
                        mj_step(m_mj, d_mj)
                now = warn.number
                if read(qt, qdt, ts, now != seen or not ok, ctl):
                    clamp_in_place(limits, qt, qdt, k + 1)
                seen = now
    except KeyboardInterrupt:
        status, last, code, reason = interrupted(k, dt)
    saturation_counts(actuators, lim)
    applied, clips = int(ts.counts[0]), int(ts.counts[1])
    dynamics.load_records(ts.TAU[:applied], ts.CLIP[:clips], ts.qacc_first)
    return finish_run(controller, cr, code, last, status, reason, dt, error_bound, qrun)
