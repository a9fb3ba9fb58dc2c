"""Fixed-step simulation of a closed-loop IK controller on a robot.

The commanded joint acceleration is held over each sample (zero-order hold)
and integrated exactly:

    q_{k+1}  = q_k + dt qd_k + dt^2 / 2 qdd_k
    qd_{k+1} = qd_k + dt qdd_k

at samples ``t_k = k dt``, ``k = 0 .. N`` with ``N = round(duration / dt)``,
by the default plant, [`KinematicPlant`][afstik.plants.kinematic.KinematicPlant]. Another
[`afstik.plants.Plant`][afstik.plants.base.Plant] (for example the MuJoCo plant, which realises the
command through joint torques) can take its place: ``plant.step(q, qd, qdd, dt)``
gives the next state. The measured ``x_e`` comes from the plant's kinematics
(the "true" robot), which defaults to the controller's own model.

With ``limits`` ([`afstik.sim.limits.JointLimits`][afstik.sim.limits.JointLimits]) whose handling is
``"enforce"``, the state is clamped to the joint limits after each step and
every clamp is recorded; the result's ``joint_limits`` reports the handling,
the clamps and any remaining violations.

With ``actuators`` ([`ActuatorLimits`][afstik.sim.actuators.ActuatorLimits]) the commanded
``qdd`` is saturated to the joint acceleration and velocity limits before it
is integrated (see [`afstik.sim.actuators`][afstik.sim.actuators] for exactly how, within a step);
with ``delay_steps = k`` the controller sees ``q, qd`` (and ``x_e``) of
sample ``t_(i-k)``, the initial state for ``i < k``. The controller knows
neither. The recorded ``q, qd`` are the true states; ``x, e, e_dot`` are what
the controller saw. The result's ``actuators`` reports the limits, the delay
and the saturation counts per joint.

With measurement ``noise`` the controller sees ``x_e + noise``, and its
``e`` is that of the measurement; the result's ``e_true`` is the true
tracking error, ``x_d`` against the plant's ``x_e`` (of the state the
controller saw), and the metrics are on it, the measured error's beside them
([`SimulationResult.measured_metrics`][afstik.sim.result.SimulationResult.measured_metrics]).
Without noise the two are the same.

A run that finishes but is held at its joint limits on most samples, or whose
error after the transient exceeds a stated bound, ends with
``status = "degraded"`` and the reason
([`afstik.sim.result.degradation`][afstik.sim.result.degradation]). With a constrained inverse
(``inverse="qp"``, [`ConstrainedStep`][afstik.constraints.step.ConstrainedStep] built without
limits) the step is given the run's joint limits, actuator limits and the plant's torque limits
([`run_limits`][afstik.constraints.binding.run_limits]), and the result's ``constraints``
reports its active rows, solver failures and solve time.

The run stops early, with ``status = "diverged"`` and a reason, when the state
or command becomes non-finite, an error exceeds ``error_bound`` or ``J qdd = b``
cannot be solved (an exactly singular J with the exact inverse); the samples
computed so far are kept. Ctrl-C raises
[`SimulationInterrupted`][afstik.sim.simulator.SimulationInterrupted], which carries the samples
finished so far (``status = "interrupted"``).

Three backends compute the same loop: ``"python"`` (this module, readable, one
``Controller.step`` per sample), ``"fast"`` ([`afstik.fast`][afstik.fast], compiled
with numba; on the MuJoCo plant [`afstik.fast.mujoco_loop`][afstik.fast.mujoco_loop]) and,
on the MuJoCo plant, ``"lean"`` ([`afstik.fast.lean_loop`][afstik.fast.lean_loop]: the
controller's own Python ``step`` each sample, everything around it preallocated or
compiled; the pink and mink peers and a user's controller run there).
``backend="auto"`` (the default) picks ``"fast"`` whenever the run has a
compiled form, else ``"lean"`` on the MuJoCo plant and ``"python"`` otherwise;
``meta["backend"]`` says which one ran. An explicit ``"lean"`` on another
plant is refused.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from afstik.controllers.base import Controller
from afstik.controllers.nullspace import JointLimitAvoidance
from afstik.errors import InputError, check_choice, check_positive, check_vector
from afstik.fast import BACKENDS, choose_backend
from afstik.kinematics.base import Kinematics
from afstik.paths.planar import Trajectory, check_reachable
from afstik.plants.base import Plant
from afstik.plants.kinematic import KinematicPlant
from afstik.sim.actuators import ActuatorLimits, MeasurementDelay
from afstik.sim.reference import desired_path
from afstik.sim.result import SimulationResult, degradation

if TYPE_CHECKING:
    from afstik.sim.limits import JointLimits

__all__ = ["simulate", "sample_times", "SimulationInterrupted", "true_error", "SIM_BACKENDS"]

#: Values of ``simulate``'s ``backend``: `afstik.fast.BACKENDS` and ``"lean"``.
SIM_BACKENDS = BACKENDS + ("lean",)


def sample_times(dt: float, duration: float) -> np.ndarray:
    """Sample instants ``k dt`` for ``k = 0 .. round(duration / dt)`` (s)."""
    dt = check_positive("dt", dt)
    duration = check_positive("duration", duration)
    n = int(round(duration / dt))
    if n < 1:
        raise InputError("duration", duration, f"at least one step of dt = {dt} s")
    if n > 50_000_000:
        raise InputError("duration", duration, f"at most 5e7 steps of dt = {dt} s")
    return np.arange(n + 1) * dt


class Reference(NamedTuple):
    """The desired path at every sample: ``x_d`` (m, rad), ``xd_d`` (per s), ``xdd_d`` (per s^2).

    Each array has shape ``(N, m)``: one row per sample, one column per task axis.
    """

    x_d: np.ndarray
    xd_d: np.ndarray
    xdd_d: np.ndarray


@dataclass(frozen=True)
class PlantSide:
    """What stands between the command and the measurement, for the readable loop.

    ``kinematics`` is the robot ``x_e`` is measured on, ``noise`` (shape
    ``(N, m)`` or None) is added to that measurement, ``dynamics`` turns the
    (saturated) command into the next state, ``actuators`` saturates the
    command, ``delay`` (reset) gives the state the controller sees and
    ``limits`` clamps the state after each step when enforced.
    """

    kinematics: Kinematics
    dynamics: Plant
    noise: np.ndarray | None = None
    limits: JointLimits | None = None
    actuators: ActuatorLimits | None = None
    delay: MeasurementDelay | None = None


class LoopOutput(NamedTuple):
    """What a loop hands back: the recorded rows, the run status and how many rows are valid.

    ``arrays`` maps ``Q, QD`` (shape ``(N, n)``), ``X, E, ED, KP, KD``
    (``(N, m)``) and ``LAM`` (``(N,)``) to their buffers; rows
    ``0 .. last - 1`` are valid. ``status`` is ``"ok"``, ``"diverged"`` or
    ``"interrupted"`` and ``reason`` says why (``""`` when ok). With measurement
    noise, ``ET`` (``(N, m)``) holds the true error (`true_error`).
    """

    arrays: dict[str, np.ndarray]
    status: str
    reason: str
    last: int


def simulate(
    controller: Controller,
    trajectory: Trajectory,
    q0: ArrayLike,
    *,
    dt: float = 1e-3,
    duration: float | None = None,
    qd0: ArrayLike | None = None,
    plant: Kinematics | Plant | None = None,
    error_bound: float = 10.0,
    check_reach: bool = True,
    noise: np.ndarray | None = None,
    meta: dict | None = None,
    limits: JointLimits | None = None,
    backend: str = "auto",
    actuators: ActuatorLimits | None = None,
    delay_steps: int = 0,
) -> SimulationResult:
    """Run ``controller`` along ``trajectory`` from ``q0`` (rad).

    Parameters
    ----------
    controller : Controller
        Any afstik controller; it is reset first.
    trajectory : Trajectory
        Desired path with as many coordinates as the task has axes.
    q0, qd0 : array_like
        Initial joint positions (rad) and velocities (rad/s, default 0).
    dt, duration : float
        Step and length of the run (s); duration defaults to one period.
    plant : Kinematics or Plant, optional
        A [`Kinematics`][afstik.kinematics.base.Kinematics]: the robot ``x_e`` is
        measured on, moved by the exact zero-order hold; a
        [`Plant`][afstik.plants.base.Plant]: what turns the command into motion
        (its ``kinematics``, if any, is measured). Default: the controller's
        model under the exact zero-order hold.
    error_bound : float
        Largest allowed ``|e|`` on any axis (m or rad) before the run is
        declared diverged.
    check_reach : bool
        Refuse a path that leaves the plant's workspace (default True).
    noise : ndarray, shape (N, m), optional
        Added to the measured ``x_e`` at each sample (see
        [`Uncertainty.noise`][afstik.sim.uncertainty.Uncertainty.noise]); the
        result's ``e_true`` and metrics are then on the true error.
    limits : JointLimits, optional
        Joint position and velocity limits, enforced by clamping when their
        handling is ``"enforce"``, otherwise only reported.
    backend : {"auto", "fast", "python", "lean"}
        Compiled, readable or lean loop (see the module docstring).
    actuators : ActuatorLimits, optional
        Joint velocity (rad/s) and acceleration (rad/s^2) limits applied to
        the commanded ``qdd``; ``|qd0|`` must not exceed them.
    delay_steps : int
        Measurement delay in samples (>= 0; ``delay_steps * dt`` seconds).
    """
    model = controller.model
    dynamics, plant = _split_plant(plant, model)
    n, m = model.n_joints, model.n_axes
    q = check_vector("q0", q0, n).copy()
    qd = np.zeros(n) if qd0 is None else check_vector("qd0", qd0, n).copy()
    error_bound = check_positive("error_bound", error_bound)
    delay = MeasurementDelay(delay_steps)
    _check_actuators(actuators, n, qd)
    if duration is None:
        duration = trajectory.period
    t = sample_times(dt, duration)
    ref = Reference(*desired_path(trajectory, t))
    if check_reach:
        check_reachable(plant, trajectory, t, ref.x_d)
    if ref.x_d.shape[1] != m:
        raise InputError("trajectory", trajectory.name, f"a path with {m} coordinates")
    N = len(t)
    if noise is not None and np.shape(noise) != (N, m):
        raise InputError("noise", np.shape(noise), f"an array of shape ({N}, {m})")
    asked = check_choice("backend", backend, SIM_BACKENDS)
    backend = "python" if asked == "lean" else asked  # "lean" is resolved after the choice
    _check_avoidance(controller, limits)
    backend = _pick_backend(backend, controller, plant, dynamics, limits, actuators, delay)
    dynamics.reset(N, n)
    backend = _lean_or(asked, backend, dynamics)
    controller.reset()
    prepare = getattr(controller.inverse, "prepare_run", None)
    if prepare is not None:  # a constrained step takes the run's limits as data
        prepare(n, joint_limits=limits, actuators=actuators, plant=dynamics)
    if limits is not None:
        limits.reset()
        if limits.enforce:
            q, qd = limits.clamp(q, qd, 0)
    side = PlantSide(plant, dynamics, noise, limits, actuators, delay)
    if backend == "fast":
        loop = _fast_loop(controller, side, q, qd, ref, dt, error_bound)
    else:
        delay.reset(q, qd)
        python_loop = _lean_loop if backend == "lean" else _python_loop
        loop = python_loop(controller, side, q, qd, ref, dt, error_bound)
    info = _run_info(controller, plant, trajectory, q0, dt, t, backend, limits, dynamics)
    plant_report = _plant_report(actuators, delay, dt)
    if plant_report:
        info["delay_steps"] = delay.steps
    info.update(meta or {})
    inverse = controller.inverse
    constraints = inverse.report() if hasattr(inverse, "report") else {}
    if noise is not None and "ET" not in loop.arrays:  # a compiled loop: from its measured x
        s = slice(0, loop.last)
        loop.arrays["ET"] = np.zeros((N, m))
        loop.arrays["ET"][s] = true_error(model, ref.x_d[s], loop.arrays["X"][s], noise[s])
    result = _result(t, ref, loop, model.axes, info, limits, plant_report, dynamics, constraints)
    if result.status == "ok":
        _judge(result, inverse)
    if loop.status == "interrupted":
        raise SimulationInterrupted(result)
    return result


def _split_plant(plant: Kinematics | Plant | None, model: Kinematics) -> tuple[Plant, Kinematics]:
    """``(dynamics, kinematics)`` of ``simulate``'s ``plant`` argument.

    A [`Plant`][afstik.plants.base.Plant] moves the robot and its ``kinematics`` (if any) is
    measured; a [`Kinematics`][afstik.kinematics.base.Kinematics] is measured and moved by the exact
    zero-order hold; with neither, the controller's ``model`` is.
    """
    dynamics = plant if isinstance(plant, Plant) else KinematicPlant()
    if isinstance(plant, Plant):
        plant = plant.kinematics
    return dynamics, plant or model


def _check_actuators(actuators: ActuatorLimits | None, n: int, qd: np.ndarray) -> None:
    """Refuse actuator limits for another number of joints or a start above them; reset them."""
    if actuators is None:
        return
    if actuators.n_joints != n:
        raise InputError("actuators", repr(actuators), f"limits for {n} joints")
    actuators.check_start(qd)
    actuators.reset()


def _check_avoidance(controller: Controller, limits: JointLimits | None) -> None:
    """Joint-limit handling ``"avoid"`` needs a controller that avoids them."""
    if limits is None or limits.handling != "avoid":
        return
    if not isinstance(controller.secondary, JointLimitAvoidance):
        raise InputError(
            "joint limits",
            "avoid",
            "a controller whose secondary task is JointLimitAvoidance (or enforce / off)",
        )


def _pick_backend(
    backend: str,
    controller: Controller,
    plant: Kinematics,
    dynamics: Plant,
    limits: JointLimits | None,
    actuators: ActuatorLimits | None,
    delay: MeasurementDelay,
) -> str:
    """The loop that runs: ``"fast"`` or ``"python"`` (``meta["backend"]``).

    A dynamic plant runs compiled when
    [`afstik.fast.mujoco_loop.unsupported_reason`][afstik.fast.mujoco_loop.unsupported_reason]
    is empty (the MuJoCo plant under a URDF robot), otherwise on the readable loop.
    """
    if not isinstance(dynamics, KinematicPlant):
        from afstik.fast import mujoco_loop  # the kernels' import cost: only for dynamic plants

        # actuator limits and a delay are compiled on the MuJoCo plant: no flag for them
        return mujoco_loop.choose_backend(backend, controller, plant, dynamics, limits)
    return choose_backend(
        backend, controller, plant, limits, plant_limits=actuators is not None or delay.steps > 0
    )


def _run_info(controller, plant, trajectory, q0, dt, t, backend, limits, dynamics) -> dict:
    """The result's ``meta``: what ran, on what, for how long (s)."""
    info = {
        "robot": plant.name,
        "trajectory": trajectory.name,
        "method": controller.method,
        "dt": float(dt),
        "duration": float(t[-1]),
        "inverse": repr(controller.inverse),
        "q0": np.asarray(q0, dtype=float).tolist(),
        "backend": backend,
    }
    if limits is not None:
        info["joint_limits"] = limits.handling
    if not isinstance(dynamics, KinematicPlant):
        info.update(dynamics.settings())
    return info


def _plant_report(actuators: ActuatorLimits | None, delay: MeasurementDelay, dt: float) -> dict:
    """The result's ``actuators``: the delay (samples, s) and saturation counts, or {}."""
    if actuators is None and not delay.steps:
        return {}
    report = {"delay_steps": delay.steps, "delay_s": delay.steps * float(dt)}
    if actuators is not None:
        report.update(actuators.report())
    return report


def _result(
    t, ref, loop, axes, info, limits, plant_report, dynamics, constraints
) -> SimulationResult:
    """The [`SimulationResult`][afstik.sim.result.SimulationResult] of the valid rows ``0 ..
    loop.last - 1``."""
    out, s = loop.arrays, slice(0, loop.last)
    Q, QD = out["Q"], out["QD"]
    lim = {} if limits is None else limits.report(t[s], Q[s], QD[s])
    clamps = None if limits is None else limits.events_array()
    return SimulationResult(
        t=t[s],
        q=Q[s],
        qd=QD[s],
        x_d=ref.x_d[s],
        x=out["X"][s],
        e=out["E"][s],
        e_dot=out["ED"][s],
        kp=out["KP"][s],
        kd=out["KD"][s],
        damping=out["LAM"][s],
        axes=tuple(axes),
        meta=info,
        status=loop.status,
        reason=loop.reason,
        joint_limits=lim,
        clamps=clamps,
        actuators=plant_report,
        constraints=constraints,
        e_true=out["ET"][s] if "ET" in out else None,
        **dynamics.finish(loop.last),
    )


def _judge(result: SimulationResult, inverse) -> None:
    """Mark a finished run ``degraded`` (with the reason) when
    [`degradation`][afstik.sim.result.degradation] says so, or when the constrained step did not
    keep a limit ([`ConstrainedStep.breach`][afstik.constraints.step.ConstrainedStep.breach]); an
    off-path reason names the obstacle whose rows held the run off its path."""
    held = (
        inverse.held_samples(("position", "velocity")) if hasattr(inverse, "held_samples") else ()
    )
    reasons = [degradation(result, held, getattr(inverse, "held_off", None))]
    if hasattr(inverse, "breach"):  # a limit the step did not keep (a pair too close)
        reasons.append(inverse.breach())
    result.reason = "; ".join(r for r in reasons if r)
    result.status = "degraded" if result.reason else "ok"


class SimulationInterrupted(KeyboardInterrupt):
    """Ctrl-C during [`simulate`][afstik.sim.simulator.simulate]; ``result`` holds the samples
    finished so far.

    It is a `KeyboardInterrupt`, so code that does not look for it
    stops as usual; the CLI catches it to save the partial run.
    """

    def __init__(self, result: SimulationResult):
        super().__init__(result.reason)
        self.result = result


def _fast_loop(controller, side: PlantSide, q, qd, ref: Reference, dt, error_bound) -> LoopOutput:
    """The compiled loop: [`afstik.fast.mujoco_loop`][afstik.fast.mujoco_loop] on a dynamic plant,
    else [`afstik.fast.simulate_fast`][afstik.fast.simulate_fast] (same contract as
    `_python_loop`)."""
    # The compiled kernels take a noticeable time to import; only fast runs pay it.
    delay = side.delay.steps if side.delay is not None else 0
    if not isinstance(side.dynamics, KinematicPlant):
        from afstik.fast import mujoco_loop

        return LoopOutput(
            *mujoco_loop.run_arrays(controller, side.kinematics, side.dynamics, q, qd, ref,
                                    side.noise, dt, error_bound, side.limits,
                                    actuators=side.actuators, delay_steps=delay)
        )  # fmt: skip
    from afstik.fast.simulate_fast import run_arrays

    return LoopOutput(
        *run_arrays(
            controller, side.kinematics, q, qd, *ref, side.noise, dt, error_bound,
            actuators=side.actuators, delay_steps=delay, limits=side.limits,
        )
    )  # fmt: skip


def _lean_or(asked: str, picked: str, dynamics: Plant) -> str:
    """``picked``, or ``"lean"`` when it was asked for or ``"auto"`` picked the readable loop
    on a plant that has a lean loop ([`afstik.fast.lean_loop`][afstik.fast.lean_loop])."""
    if asked not in ("auto", "lean") or picked != "python":
        return picked
    if isinstance(dynamics, KinematicPlant):
        why = "the kinematic plant has no lean loop (the MuJoCo plant has)"
    else:
        from afstik.fast.lean_loop import unsupported_reason  # the kernels' import cost

        why = unsupported_reason(dynamics)
    if why and asked == "lean":
        raise InputError("backend", asked, f"auto, fast or python here: {why}")
    return "python" if why else "lean"


def _lean_loop(controller, side: PlantSide, q, qd, ref: Reference, dt, error_bound) -> LoopOutput:
    """[`afstik.fast.lean_loop`][afstik.fast.lean_loop]: the readable loop's contract, with only
    ``controller.step`` in Python (``side.delay`` reset)."""
    from afstik.fast.lean_loop import LeanRun, run_arrays

    run = LeanRun(side, tuple(ref), float(dt), error_bound, _divergence)
    return LoopOutput(*run_arrays(controller, run, q, qd))


def _python_loop(
    controller: Controller,
    side: PlantSide,
    q: np.ndarray,
    qd: np.ndarray,
    ref: Reference,
    dt: float,
    error_bound: float,
) -> LoopOutput:
    """The readable loop: one [`Controller.step`][afstik.controllers.base.Controller.step] and one
    ``dynamics.step`` per sample.

    ``side.delay`` (a reset [`MeasurementDelay`][afstik.sim.actuators.MeasurementDelay], or None)
    gives the state the controller sees; ``side.actuators`` saturates ``qdd`` before
    integration. Rows ``0 .. last - 1`` of the output are valid. Ctrl-C ends
    it with status ``"interrupted"`` and the rows finished so far.
    """
    model = controller.model
    n, m = model.n_joints, model.n_axes
    plant, noise, limits, delay = side.kinematics, side.noise, side.limits, side.delay
    x_d, xd_d, xdd_d = ref
    N = x_d.shape[0]
    t = np.arange(N) * dt
    Q, QD = np.empty((N, n)), np.empty((N, n))
    X, E, ED = np.empty((N, m)), np.empty((N, m)), np.empty((N, m))
    KP, KD, LAM = np.empty((N, m)), np.empty((N, m)), np.empty(N)
    ET = np.empty((N, m)) if noise is not None else None
    measure = plant is not model or noise is not None
    clamp = limits.clamp if limits is not None and limits.enforce else None
    status, reason, last = "ok", "", N
    inverse = controller.inverse
    k = 0
    try:
        with np.errstate(over="ignore", invalid="ignore"):  # divergence is detected below
            for k in range(N):
                # what the controller sees: the state of delay.steps samples ago
                qs, qds = (q, qd) if delay is None else delay.measure(q, qd)
                x = None
                if measure:
                    x_true = plant.fk(qs)
                    x = x_true if noise is None else x_true + noise[k]
                try:
                    qdd = controller.step(qs, qds, x_d[k], xd_d[k], xdd_d[k], dt, x=x)
                except np.linalg.LinAlgError as exc:
                    status, last = "diverged", k
                    reason = f"t = {t[k]:.6g} s: solving J qdd = b failed ({exc}); J is singular"
                    break
                Q[k], QD[k] = q, qd
                E[k], ED[k] = controller.e, controller.e_dot
                X[k] = controller.x
                if ET is not None:  # the true error: x_d against the plant's x_e
                    ET[k] = model.task_error(x_d[k], x_true)
                KP[k], KD[k], LAM[k] = controller.kp, controller.kd, inverse.damping
                bad = _divergence(q, qd, qdd, controller.e, error_bound, model.axes)
                if bad:
                    status, reason, last = "diverged", f"t = {t[k]:.6g} s: {bad}", k + 1
                    break
                q, qd = _advance(side, q, qd, qdd, dt)
                if clamp is not None:
                    q, qd = clamp(q, qd, k + 1)
    except KeyboardInterrupt:
        # Rows 0 .. k-1 are complete; hand them over with the interrupt.
        status, last = "interrupted", k
        reason = f"interrupted at t = {t[k]:.6g} s"
    out = {"Q": Q, "QD": QD, "X": X, "E": E, "ED": ED, "KP": KP, "KD": KD, "LAM": LAM}
    if ET is not None:
        out["ET"] = ET
    return LoopOutput(out, status, reason, last)


def true_error(model: Kinematics, x_d: np.ndarray, x: np.ndarray, noise: np.ndarray) -> np.ndarray:
    """The true tracking error ``e_true = x_d - (x - noise)`` (m, rad), shape ``(N, m)``.

    ``x`` (N, m) is the measured ``x_e`` (the plant's plus ``noise``); the
    error is ``model.task_error`` (a rotation error on a full-orientation
    task). For the compiled loops, which record the measured ``x`` only.

    >>> import numpy as np
    >>> from afstik.kinematics import planar2
    >>> true_error(planar2(), np.ones((1, 2)), np.array([[0.9, 1.2]]), np.array([[-0.1, 0.1]]))
    array([[ 0. , -0.1]])
    """
    x_true = x - noise
    if type(model).task_error is Kinematics.task_error:  # the plain difference: all rows at once
        return x_d - x_true
    return np.array([model.task_error(a, b) for a, b in zip(x_d, x_true, strict=True)])


def _advance(side: PlantSide, q, qd, qdd, dt) -> tuple[np.ndarray, np.ndarray]:
    """The next ``(q, qd)``: the plant realises the command, saturated when there are limits."""
    actuators, dynamics = side.actuators, side.dynamics
    if actuators is None:
        return dynamics.step(q, qd, qdd, dt)
    if isinstance(dynamics, KinematicPlant):
        # saturate the command, then the same exact integration
        return actuators.step(q, qd, qdd, dt)
    # a dynamic plant realises the saturated command
    return dynamics.step(q, qd, actuators.saturate(qd, qdd, dt), dt)


def _divergence(q, qd, qdd, e, bound, axes) -> str:
    """Describe why the state is unacceptable, or return ``""``."""
    if np.isfinite(q.sum() + qd.sum() + qdd.sum() + e.sum()) and np.abs(e).max() <= bound:
        return ""
    for name, v in (("q", q), ("qd", qd), ("qdd", qdd), ("e", e)):
        if not np.all(np.isfinite(v)):
            return f"{name} is not finite ({np.asarray(v).tolist()})"
    big = np.abs(e) > bound
    if np.any(big):
        i = int(np.argmax(big))
        return f"|e_{axes[i]}| = {abs(e[i]):.4g} exceeds the error bound {bound:g}"
    return ""
