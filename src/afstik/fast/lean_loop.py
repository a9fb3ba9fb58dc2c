"""The lean loop: a controller whose ``step`` is Python on the MuJoCo plant, the rest lean.

``simulate(..., plant=MujocoPlant(robot), backend="auto" | "lean")`` runs here
for a run that has no compiled loop ([`afstik.fast.mujoco_loop`][afstik.fast.mujoco_loop])
but whose plant is a [`MujocoPlant`][afstik.plants.mujoco.MujocoPlant]
([`unsupported_reason`][afstik.fast.lean_loop.unsupported_reason]): the peers pink and
mink ([`afstik.peers`][afstik.peers]), a user's own controller, and afstik's methods
with actuator limits or a measurement delay. Each control period ``k`` it makes
the calls the readable loop of [`afstik.sim.simulator`][afstik.sim.simulator] makes, in
the same order, with the same arguments, but without its per-step allocations:

1. what the controller sees: the same
   [`MeasurementDelay`][afstik.sim.actuators.MeasurementDelay] and, when the
   measured robot is not the model (or there is measurement noise), its ``fk``;
2. ``controller.step`` (Python: the only per-step work of substance);
3. the records: the state rows are the state itself (MuJoCo's new state is
   read straight into row ``k + 1``), the controller's ``e, e_dot, x, Kp, Kd``
   and damping are copied into rows allocated once;
4. divergence: one compiled test of ``q, qd, qdd, e``; only when it fails is
   the readable loop's description asked for (same status and reason);
5. the actuator limits' ``saturate`` (Python, as the readable loop) when there
   are actuator limits;
6. the torque layer: Pinocchio's ``rnea`` into its data's ``tau`` in place for
   [`PinocchioRNEA`][afstik.plants.inverse_dynamics.PinocchioRNEA], else the layer's
   call;
7. the compiled [`apply_torque`][afstik.fast.mujoco_loop.apply_torque] of the
   MuJoCo loop (noise drawn for the whole run from the same generator stream,
   limits, torque and clip records, ``qpos``, ``qvel``, ``qfrc_applied`` through
   live views), ``mj_step`` (``substeps`` times) and a compiled read of the new
   state (NaN when MuJoCo's acceleration went bad or a torque is not finite,
   as [`MujocoPlant.step_torque`][afstik.plants.mujoco.MujocoPlant.step_torque]),
   which also says whether the state left the enforced joint limits (then the
   same [`clamp`][afstik.sim.limits.JointLimits.clamp] is called).

At the end the plant holds the same records (torques, clips, ``qacc``) as
after a readable run. The readable loop stays the oracle:
``tests/fast/test_lean_loop.py`` runs both to 1e-9. The kinematic plant has no
lean loop (its readable step is one NumPy update; the readable loop runs it).

Units: rad, m, s, N m.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from afstik.fast.jit import JIT, compiled
from afstik.fast.mujoco_loop import (
    TorqueSide,
    _torque_side,
    apply_torque,
    keep_qacc,
    take_state,
)
from afstik.fast.urdf_step import _entry_point
from afstik.plants.inverse_dynamics import PinocchioRNEA
from afstik.plants.mujoco import MujocoPlant

__all__ = ["unsupported_reason", "run_arrays", "LeanRun", "acceptable", "read_into"]


class LeanRun(NamedTuple):
    """One run of the lean loop besides its controller.

    ``side``: the simulator's plant side (``kinematics``, ``dynamics`` (the
    MuJoCo plant, reset), ``noise``, ``limits``, ``actuators``, ``delay`` (reset));
    ``ref``: ``(x_d, xd_d, xdd_d)``, each (N, m); ``dt`` (s); ``error_bound``
    (m or rad); ``describe(q, qd, qdd, e, bound, axes)``: the readable loop's
    description of an unacceptable state (``""`` when it is acceptable).
    """

    side: Any
    ref: tuple
    dt: float
    error_bound: float
    describe: Callable[..., str]


def unsupported_reason(dynamics) -> str:
    """Why a run on ``dynamics`` has no lean loop (``""`` if it has one: the MuJoCo plant)."""
    from afstik.fast import AVAILABLE

    if type(dynamics) is not MujocoPlant:
        return f"plant {dynamics.name!r} has no lean loop (the MuJoCo plant has)"
    if not AVAILABLE:  # pragma: no cover - numba is a core dependency
        return "numba is not installed"
    return ""


@compiled(JIT)
def acceptable(q, qd, qdd, e, bound):
    """Whether every ``q, qd, qdd, e`` is finite and every ``|e| <= bound``.

    When it is not, the loop asks the readable description (which alone says why).
    """
    for v in (q, qd, qdd):
        for j in range(v.size):
            if not math.isfinite(v[j]):
                return False
    for j in range(e.size):
        if not abs(e[j]) <= bound:
            return False
    return True


@compiled(JIT)
def read_into(q, qd, ts, bad, lim):
    """MuJoCo's new state into ``q, qd`` (NaN if ``bad``); ``qacc`` kept with one sub-step.

    ``lim`` (3, n): enforced lower, upper (rad) and velocity (rad/s) limits, or
    (0, n) when none are. Returns whether the state left them.
    """
    take_state(q, qd, ts, bad)
    left = False
    for j in range(q.size):
        if lim.shape[0] == 3 and (q[j] < lim[0, j] or q[j] > lim[1, j] or abs(qd[j]) > lim[2, j]):
            left = True
    return left


class Rows(NamedTuple):
    """The records, allocated once: ``Q, QD`` (N + 1, n; row ``k`` is the state of sample
    ``k``), ``X, E, ED, KP, KD`` (N, m), ``LAM`` (N,), ``ET`` (N, m) or None."""

    Q: np.ndarray
    QD: np.ndarray
    X: np.ndarray
    E: np.ndarray
    ED: np.ndarray
    KP: np.ndarray
    KD: np.ndarray
    LAM: np.ndarray
    ET: np.ndarray | None

    @classmethod
    def empty(cls, N: int, n: int, m: int, true_error: bool) -> Rows:
        """Rows for ``N`` samples of ``n`` joints and ``m`` task axes (``ET`` with
        ``true_error``)."""
        x, e, ed, kp, kd = (np.empty((N, m)) for _ in range(5))
        et = np.empty((N, m)) if true_error else None
        return cls(np.empty((N + 1, n)), np.empty((N + 1, n)), x, e, ed, kp, kd, np.empty(N), et)

    def arrays(self) -> dict[str, np.ndarray]:
        """The simulator's ``LoopOutput.arrays`` (``Q, QD`` cut to N rows)."""
        N = self.X.shape[0]
        out = {"Q": self.Q[:N], "QD": self.QD[:N], "X": self.X, "E": self.E, "ED": self.ED,
               "KP": self.KP, "KD": self.KD, "LAM": self.LAM}  # fmt: skip
        if self.ET is not None:
            out["ET"] = self.ET
        return out


class _Torque:
    """The torque layer of one run: Pinocchio's RNEA in place, or the layer's own call."""

    def __init__(self, layer, n: int):
        self.layer, self.n = layer, n
        self.rnea = None
        if type(layer) is PinocchioRNEA:
            self.rnea, self.model = layer._pin.rnea, layer.model
            self.data = layer.model.createData()
            self.configuration = layer.configuration

    def __call__(self, q, qd, qdd) -> np.ndarray:
        if self.rnea is None:
            tau = np.asarray(self.layer(q, qd, qdd), dtype=float)  # as the plant broadcasts it
            return np.ascontiguousarray(np.broadcast_to(tau, (self.n,)))
        self.rnea(self.model, self.data, self.configuration(q), qd, qdd)
        return self.data.tau  # a live view: rnea wrote it in place


class _Mujoco:
    """The MuJoCo plant of one run of ``N`` periods: torque, noise, limits, steps, records."""

    def __init__(self, dynamics: MujocoPlant, N: int, n: int, limits):
        import mujoco

        self.dynamics, self.torque = dynamics, _Torque(dynamics.inverse_dynamics, n)
        self.ts: TorqueSide = _torque_side(dynamics, N, n)
        self.mj_step, self.m, self.d = mujoco.mj_step, dynamics.model, dynamics.data
        self.warn = self.d.warning[mujoco.mjtWarning.mjWARN_BADQACC]  # live: its count grows
        self.substeps = dynamics.substeps
        enforce = limits is not None and limits.enforce
        self.lim = np.zeros((0, n))
        if enforce:
            self.lim = np.array([limits.lower, limits.upper, limits.velocity], dtype=float)
        q0 = np.zeros(n)
        tau = self.torque.data.tau if self.torque.rnea is not None else q0
        self.apply = _entry_point(apply_torque, (0, tau, q0, q0, self.ts))
        self.read = _entry_point(read_into, (q0, q0, self.ts, False, self.lim))

    def step(self, k: int, q, qd, qdd, out_q, out_qd) -> bool:
        """Period ``k`` from ``(q, qd)`` under ``qdd``: the new state into ``out_q, out_qd``.

        Returns whether it left the enforced joint limits.
        """
        seen = self.warn.number
        ok = self.apply(k, self.torque(q, qd, qdd), q, qd, self.ts)
        self.mj_step(self.m, self.d)
        if self.substeps > 1:
            keep_qacc(self.ts)
            for _ in range(self.substeps - 1):
                self.mj_step(self.m, self.d)
        return bool(self.read(out_q, out_qd, self.ts, self.warn.number != seen or not ok, self.lim))

    def finish(self) -> None:
        """Hand the run's torques, clips and ``qacc`` to the plant as its own records."""
        ts = self.ts
        applied, clips = int(ts.counts[0]), int(ts.counts[1])
        self.dynamics.load_records(ts.TAU[:applied], ts.CLIP[:clips], ts.qacc_first)


def run_arrays(controller, run: LeanRun, q: np.ndarray, qd: np.ndarray) -> tuple:
    """Simulate ``controller`` from ``(q, qd)`` on the lean loop.

    Returns ``(arrays, status, reason, last)``, the contract of the simulator's
    readable loop: rows ``0 .. last - 1`` are valid; Ctrl-C ends the run with
    status ``"interrupted"`` and the rows finished so far.
    """
    model, side = controller.model, run.side
    N = run.ref[0].shape[0]
    rows = Rows.empty(N, model.n_joints, model.n_axes, side.noise is not None)
    rows.Q[0], rows.QD[0] = q, qd
    run.side.dynamics.set_period(run.dt)
    plant = _Mujoco(side.dynamics, N, model.n_joints, side.limits)
    try:
        status, reason, last = _loop(controller, run, rows, plant)
    finally:  # the plant's records, also when the controller raised
        plant.finish()
    return rows.arrays(), status, reason, last


def _loop(controller, run: LeanRun, rows: Rows, plant: _Mujoco) -> tuple[str, str, int]:
    """The periods of one run: ``(status, reason, last)`` (see `run_arrays`)."""
    t = np.arange(run.ref[0].shape[0]) * run.dt
    k = 0
    try:
        with np.errstate(over="ignore", invalid="ignore"):  # divergence is detected below
            for k in range(t.size):
                why = _period(k, controller, run, rows, plant)
                if why is not None:
                    status, reason, last = why
                    return status, f"t = {t[k]:.6g} s: {reason}", last
    except KeyboardInterrupt:
        # Rows 0 .. k-1 are complete; hand them over with the interrupt.
        return "interrupted", f"interrupted at t = {t[k]:.6g} s", k
    return "ok", "", t.size


def _period(k: int, controller, run: LeanRun, rows: Rows, plant: _Mujoco):
    """Sample ``k``: None, or ``(status, reason, last)`` when the run stops here."""
    side, model, (x_d, xd_d, xdd_d) = run.side, controller.model, run.ref
    q, qd = rows.Q[k], rows.QD[k]
    qs, qds = side.delay.measure(q, qd)  # the state of delay.steps samples ago
    x = x_true = None
    if side.kinematics is not model or side.noise is not None:
        x_true = side.kinematics.fk(qs)
        x = x_true if side.noise is None else x_true + side.noise[k]
    try:
        qdd = controller.step(qs, qds, x_d[k], xd_d[k], xdd_d[k], run.dt, x=x)
    except np.linalg.LinAlgError as exc:
        return "diverged", f"solving J qdd = b failed ({exc}); J is singular", k
    e = controller.e
    rows.E[k], rows.ED[k], rows.X[k] = e, controller.e_dot, controller.x
    if rows.ET is not None:  # the true error: x_d against the plant's x_e
        rows.ET[k] = model.task_error(x_d[k], x_true)
    rows.KP[k], rows.KD[k], rows.LAM[k] = controller.kp, controller.kd, controller.inverse.damping
    qdd = np.asarray(qdd, dtype=float)
    if not acceptable(q, qd, qdd, np.asarray(e, dtype=float), run.error_bound):
        bad = run.describe(q, qd, qdd, e, run.error_bound, model.axes)
        if bad:
            return "diverged", bad, k + 1
    if side.actuators is not None:  # a dynamic plant realises the saturated command
        qdd = side.actuators.saturate(qd, qdd, run.dt)
    q1, qd1 = rows.Q[k + 1], rows.QD[k + 1]
    if plant.step(k, q, qd, qdd, q1, qd1):
        q1[:], qd1[:] = side.limits.clamp(q1, qd1, k + 1)
    return None
