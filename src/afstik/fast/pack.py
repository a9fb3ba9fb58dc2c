"""Turning afstik objects into the plain arrays the kernels take, and back.

[`unsupported_reason`][afstik.fast.pack.unsupported_reason] says whether a controller / plant pair
can run in the compiled path; [`pack_controller`][afstik.fast.pack.pack_controller] and
[`pack_robot`][afstik.fast.pack.pack_robot] build the kernel arguments;
[`divergence_reason`][afstik.fast.pack.divergence_reason] rebuilds the readable path's message from
a kernel's divergence code.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np

from afstik.controllers.cik import ConventionalCIK
from afstik.controllers.csosm import CSOSMAIK
from afstik.controllers.fuzzy import FuzzySelfTuningCIK
from afstik.controllers.inverse import DampedLeastSquares, ExactInverse
from afstik.fast.records import GainLaw, PlanarRobot, PlantLimits, Recording
from afstik.fuzzy.spec import INPUT_KINDS, MAX_SETS, PAPER_SPECS, SupervisorSpec, smoothing_factor
from afstik.fuzzy.supervisor import FuzzySupervisor
from afstik.kinematics.planar import PlanarArm
from afstik.paths.planar import Butterfly, Circle, FigureEight, Rose, WithOrientation
from afstik.sim.uncertainty import PerturbedJacobian

__all__ = [
    "unsupported_reason",
    "arm_reason",
    "pack_controller",
    "pack_robot",
    "pack_supervisor",
    "stack_controllers",
    "inverse_kind",
    "path_code",
    "stack_records",
    "divergence_reason",
    "pack_plant_limits",
    "FastRun",
    "new_recording",
    "recorded_arrays",
    "end_state",
]

_METHOD: dict[type, int] = {ConventionalCIK: 0, CSOSMAIK: 1, FuzzySelfTuningCIK: 2}


def model_of(kin, cls):
    """``(robot, S)`` for a ``cls`` or a PerturbedJacobian of one, else ``(None, None)``.

    ``S`` (m, n): the Jacobian scale of the perturbed model, else ones.
    """
    if type(kin) is cls:
        return kin, np.ones((kin.n_axes, kin.n_joints))
    if type(kin) is PerturbedJacobian and type(kin.base) is cls:
        return kin.base, np.asarray(kin.scale, dtype=float)
    return None, None


def _planar_of(kin):
    """``(arm, S)`` for a PlanarArm or a PerturbedJacobian of one, else ``(None, None)``."""
    return model_of(kin, PlanarArm)


def unsupported_reason(controller, plant=None) -> str:
    """Why this run cannot use the compiled path, or ``""`` if it can."""
    if type(controller) not in _METHOD:
        return f"controller {type(controller).__name__} has no compiled form"
    if getattr(controller, "secondary", None) is not None:
        return "null-space secondary tasks have no compiled form"
    if type(controller.inverse) not in (ExactInverse, DampedLeastSquares):
        return f"inverse {type(controller.inverse).__name__} has no compiled form"
    if isinstance(controller, FuzzySelfTuningCIK) and type(controller.supervisor) is not (
        FuzzySupervisor
    ):
        return "FuzzySupervisor subclasses have no compiled form (any SupervisorSpec has)"
    return arm_reason(controller.model, plant)


def arm_reason(kin, plant=None) -> str:
    """Why the model ``kin`` and ``plant`` are not a pair of planar arms the kernels take, or
    ``""``: a `PlanarArm` (or a PerturbedJacobian of one) with ``m <= n``, measured on itself
    or on another planar arm with the same joints and task."""
    model, _ = _planar_of(kin)
    if model is None:
        return f"model {kin.name!r} is not a planar arm"
    if plant is not None and plant is not kin:
        arm, _ = _planar_of(plant)
        if arm is None:
            return f"plant {plant.name!r} is not a planar arm"
        if arm.n_joints != model.n_joints or arm.task != model.task:
            return "plant and model differ in joints or task"
    if model.n_axes > model.n_joints:
        return "more task axes than joints (m > n) has no compiled form"
    return ""


def pack_robot(model, plant=None, measure: bool = False):
    """The `PlanarRobot` record of a planar ``model`` (and ``plant``).

    ``measure``: the controller sees the plant's fk (plus noise), not the model's.
    """
    arm, S = _planar_of(model)
    p_arm = arm if plant is None or plant is model else _planar_of(plant)[0]
    return PlanarRobot(
        np.ascontiguousarray(arm.a, dtype=float),
        np.ascontiguousarray(arm.joint_offsets, dtype=float),
        np.ascontiguousarray(S, dtype=float),
        np.ascontiguousarray(p_arm.a, dtype=float),
        np.ascontiguousarray(p_arm.joint_offsets, dtype=float),
        bool(measure),
    )


def stack_records(records: list, cls):
    """One batch record of type ``cls``: every field of ``records`` stacked along a run axis.

    Scalars become arrays of their type (bool, int64, float); arrays are stacked.
    """
    fields = {}
    for name in cls._fields:
        vals = [getattr(r, name) for r in records]
        first = vals[0]
        if isinstance(first, (bool, np.bool_)):
            fields[name] = np.array(vals, dtype=np.bool_)
        elif isinstance(first, (int, np.integer)):
            fields[name] = np.array(vals, dtype=np.int64)
        elif isinstance(first, (float, np.floating)):
            fields[name] = np.array(vals, dtype=float)
        else:
            fields[name] = np.ascontiguousarray(np.stack(vals))
    return cls(**fields)


#: Kernel code of each fuzzy input kind (kernels.IN_*).
_INPUT_CODE = {k: i for i, k in enumerate(INPUT_KINDS)}


@functools.lru_cache(maxsize=256)
def _fuzzy_arrays(spec: SupervisorSpec, dt: float | None = None) -> dict:
    """The fuzzy fields ``fz_meta``, ``fz_tab`` of the gain-law record of one spec (cached).

    ``dt`` (s): the period the filters' factors are computed for (needed only
    when the spec has a filter on).
    """
    from afstik.fast import records as R

    S = MAX_SETS
    meta = np.zeros(R.FZ_META_SIZE, dtype=np.int64)
    tab = np.zeros((4, S, S))
    meta[R.FZ_NP : R.FZ_NP + 2] = 2
    tab[R.TB_PEAKS, :2, 1:] = 1.0
    tab[R.TB_INV, :2, : S - 1] = 1.0
    for k, inp in enumerate(spec.inputs):
        p = np.asarray(inp.peaks, dtype=float)
        meta[R.FZ_KIND + k], meta[R.FZ_NP + k] = _INPUT_CODE[inp.kind], p.size
        tab[R.TB_PEAKS, k, : p.size] = p
        tab[R.TB_PEAKS, k, p.size :] = p[-1]
        tab[R.TB_INV, k, : p.size - 1] = 1.0 / np.diff(p)
    cp, cd = (np.atleast_2d(c) for c in spec.rule_centres())
    tab[R.TB_CP, : cp.shape[0], : cp.shape[1]] = cp
    tab[R.TB_CD, : cd.shape[0], : cd.shape[1]] = cd
    meta[R.FZ_N] = len(spec.inputs)
    meta[R.FZ_MIN] = spec.tnorm == "min"
    meta[R.FZ_CRIT] = spec.kd_mode == "critical"
    if spec.filtered:
        if dt is None:
            raise ValueError("a filtered supervisor needs the period dt to be packed")
        for col, tau in ((R.FF_IN, spec.tau_in), (R.FF_GAIN, spec.tau_gain)):
            tab[R.TB_PEAKS, R.TB_FILT, col] = smoothing_factor(dt, tau) if tau > 0 else 0.0
    return {"fz_meta": meta, "fz_tab": tab}


def pack_supervisor(sup, dt: float | None = None) -> dict:
    """The fuzzy fields of `GainLaw` for a FuzzySupervisor (at period ``dt``, s).

    Cached per spec and ``dt``: the arrays are shared, read-only by convention.
    """
    return _fuzzy_arrays(sup.spec, None if dt is None else float(dt))


def unconstrained_inverse(ctrl):
    """The controller's inverse, or the unconstrained one of a constrained step (``"qp"``)."""
    return getattr(ctrl.inverse, "unconstrained", ctrl.inverse)


def inverse_kind(ctrl) -> int:
    """Kernel code of the controller's (unconstrained) inverse: ``EXACT = 0``, ``DLS = 1``."""
    return 1 if type(unconstrained_inverse(ctrl)) is DampedLeastSquares else 0


def pack_controller(ctrl, dt: float | None = None) -> GainLaw:
    """The `GainLaw` record of a controller run at period ``dt`` (s; needed by a
    filtered fuzzy supervisor)."""
    m = ctrl.model.n_axes
    method = _METHOD[type(ctrl)]
    gains = np.ones((4, m))
    if method == 0:
        gains[0], gains[1] = ctrl.kp_fixed, ctrl.kd_fixed
        fz = _fuzzy_arrays(PAPER_SPECS["rrbsi-afstik"])  # unused
    elif method == 1:
        gains[0], gains[1], gains[2], gains[3] = ctrl.kp_fixed, ctrl.kd_fixed, ctrl.ki, ctrl.k1
        fz = _fuzzy_arrays(PAPER_SPECS["rrbsi-afstik"])  # unused
    else:
        fz = pack_supervisor(ctrl.supervisor, dt)
    inv = unconstrained_inverse(ctrl)
    dls = inverse_kind(ctrl) == 1
    return GainLaw(
        method=int(method),
        gains=gains,
        eps=float(inv.eps) if dls else 0.0,
        lmax=float(inv.lambda_max) if dls else 0.0,
        **fz,
    )


def stack_controllers(records: list) -> GainLaw:
    """One batch `GainLaw` record: every field gets a run axis."""
    return stack_records(records, GainLaw)


def pack_plant_limits(actuators, delay_steps: int, n: int):
    """The kernels' `PlantLimits` record of one run.

    ``actuators``: an [`ActuatorLimits`][afstik.sim.actuators.ActuatorLimits] or None (no
    limits: ``inf``); ``delay_steps``: samples; ``n``: joints. The ``counts``
    field is a fresh (2, n) buffer the kernel fills.
    """
    inf = np.full(n, np.inf)
    return PlantLimits(
        inf if actuators is None else np.ascontiguousarray(actuators.qd_max, dtype=float),
        inf.copy() if actuators is None else np.ascontiguousarray(actuators.qdd_max, dtype=float),
        int(delay_steps),
        np.zeros((2, n), dtype=np.int64),
    )


def divergence_reason(code: int, axis: int, fail: np.ndarray, n: int, m: int, axes, bound) -> str:
    """The readable path's divergence message for a kernel code (see kernels.BAD_*)."""
    if code in (1, 2, 3, 4):
        name = ("q", "qd", "qdd", "e")[code - 1]
        v = fail[code - 1, : (m if code == 4 else n)]
        return f"{name} is not finite ({v.tolist()})"
    if code == 5:
        return f"|e_{axes[axis]}| = {abs(fail[3, axis]):.4g} exceeds the error bound {bound:g}"
    return ""


def path_code(traj) -> tuple[int, np.ndarray] | None:
    """Kernel code and parameters of a path, or None if the kernel cannot evaluate it.

    Codes: 0 figure-eight (``ax, ay, wx, wy`` in m, rad/s), 1 circle (``cx, cy,
    radius`` in m, ``omega`` in rad/s, ``phase`` in rad), 2 butterfly (``sx, sy,
    cx, cy`` in m), 3 rose (``cx, cy, radius`` in m, ``omega`` in rad/s, ``phase`` in rad,
    ``petals``); ``P[7]`` holds the desired phi (rad) of a pose task.

    >>> from afstik.paths.planar import FigureEight
    >>> path_code(FigureEight())[0]
    0
    """
    P = np.zeros(8)
    if isinstance(traj, WithOrientation):
        P[7] = traj.phi
        traj = traj.path
    if type(traj) is FigureEight:
        P[:4] = traj.ax, traj.ay, traj.wx, traj.wy
        return 0, P
    if type(traj) is Circle:
        P[:5] = traj.cx, traj.cy, traj.radius, traj.omega, traj.phase
        return 1, P
    if type(traj) is Butterfly:
        P[:4] = traj.sx, traj.sy, traj.cx, traj.cy
        return 2, P
    if type(traj) is Rose:
        P[:6] = traj.cx, traj.cy, traj.radius, traj.omega, traj.phase, traj.petals
        return 3, P
    return None


class FastRun(NamedTuple):
    """What a compiled run hands back to
    [`afstik.sim.simulator.simulate`][afstik.sim.simulator.simulate]."""

    #: ``Q, QD, X, E, ED, KP, KD, LAM`` of the readable loop (all ``N`` rows
    #: allocated, the first ``last`` filled).
    arrays: dict
    #: ``"ok"``, ``"diverged"`` or ``"interrupted"``.
    status: str
    #: Why it stopped early (the readable path's message), else ``""``.
    reason: str
    #: Samples computed.
    last: int


def new_recording(N: int, n: int, m: int) -> Recording:
    """An empty `Recording` of ``N`` rows (``record`` on)."""
    return Recording(True, np.empty((2, N, n)), np.empty((5, N, m)), np.empty(N))


def recorded_arrays(rec: Recording) -> dict:
    """``Q, QD, X, E, ED, KP, KD, LAM`` of a recording (contiguous views)."""
    QQ, XE = rec.QQ, rec.XE
    return {"Q": QQ[0], "QD": QQ[1], "X": XE[0], "E": XE[1], "ED": XE[2], "KP": XE[3],
            "KD": XE[4], "LAM": rec.LAM}  # fmt: skip


def end_state(controller, out: dict, last: int, w_int) -> None:
    """Leave ``controller`` in the readable loop's end state (row ``last - 1`` of ``out``)."""
    k = max(last - 1, 0)
    controller.x = out["X"][k].copy()
    controller.e, controller.e_dot = out["E"][k].copy(), out["ED"][k].copy()
    controller.kp, controller.kd = out["KP"][k].copy(), out["KD"][k].copy()
    controller.inverse.damping = float(out["LAM"][k])
    if hasattr(controller, "w"):
        controller.w = np.array(w_int, dtype=float)
