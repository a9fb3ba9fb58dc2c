"""Turning afstik objects into the plain arrays the kernels take, and back.

[`unsupported_reason`][afstik.fast.pack.unsupported_reason] says whether a controller / plant pair
can run in the compiled path; [`pack_controller`][afstik.fast.pack.pack_controller] and
[`pack_robot`][afstik.fast.pack.pack_robot] build the kernel arguments;
[`divergence_reason`][afstik.fast.pack.divergence_reason] rebuilds the readable path's message from
a kernel's divergence code.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from afstik.controllers.cik import ConventionalCIK
from afstik.controllers.csosm import CSOSMAIK
from afstik.controllers.fuzzy import FuzzySelfTuningCIK
from afstik.controllers.inverse import DampedLeastSquares, ExactInverse
from afstik.fuzzy.spec import INPUT_KINDS, MAX_SETS, PAPER_SPECS, SupervisorSpec
from afstik.fuzzy.supervisor import FuzzySupervisor
from afstik.kinematics.planar import PlanarArm
from afstik.paths.planar import Butterfly, Circle, FigureEight, WithOrientation
from afstik.sim.uncertainty import PerturbedJacobian

__all__ = [
    "unsupported_reason",
    "pack_controller",
    "pack_robot",
    "pack_supervisor",
    "stack_controllers",
    "inverse_kind",
    "path_code",
    "RobotArgs",
    "divergence_reason",
    "pack_plant_limits",
]

_METHOD: dict[type, int] = {ConventionalCIK: 0, CSOSMAIK: 1, FuzzySelfTuningCIK: 2}


def _planar_of(kin):
    """``(arm, S)`` for a PlanarArm or a PerturbedJacobian of one, else ``(None, None)``."""
    if type(kin) is PlanarArm:
        return kin, np.ones((kin.n_axes, kin.n_joints))
    if type(kin) is PerturbedJacobian and type(kin.base) is PlanarArm:
        return kin.base, np.asarray(kin.scale, dtype=float)
    return None, None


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
    model, _ = _planar_of(controller.model)
    if model is None:
        return f"model {controller.model.name!r} is not a planar arm"
    if plant is not None and plant is not controller.model:
        arm, _ = _planar_of(plant)
        if arm is None:
            return f"plant {plant.name!r} is not a planar arm"
        if arm.n_joints != model.n_joints or arm.task != model.task:
            return "plant and model differ in joints or task"
    if model.n_axes > model.n_joints:
        return "more task axes than joints (m > n) has no compiled form"
    return ""


@dataclass
class RobotArgs:
    """Model lengths (m), offsets (rad), Jacobian scale S, plant lengths and offsets."""

    a_m: np.ndarray
    off_m: np.ndarray
    S: np.ndarray
    a_p: np.ndarray
    off_p: np.ndarray


def pack_robot(model, plant=None) -> RobotArgs:
    """The compiled kernels' robot record of a planar ``model`` (and the true ``plant``)."""
    arm, S = _planar_of(model)
    p_arm = arm if plant is None or plant is model else _planar_of(plant)[0]
    return RobotArgs(
        np.ascontiguousarray(arm.a, dtype=float),
        np.ascontiguousarray(arm.joint_offsets, dtype=float),
        np.ascontiguousarray(S, dtype=float),
        np.ascontiguousarray(p_arm.a, dtype=float),
        np.ascontiguousarray(p_arm.joint_offsets, dtype=float),
    )


#: Kernel code of each fuzzy input kind (kernels.IN_*).
_INPUT_CODE = {k: i for i, k in enumerate(INPUT_KINDS)}


@functools.lru_cache(maxsize=256)
def _fuzzy_arrays(spec: SupervisorSpec) -> dict:
    """The fuzzy fields of the controller record for one spec (cached; read-only)."""
    S = MAX_SETS
    kinds = np.zeros(2, dtype=np.int64)
    sizes = np.full(2, 2, dtype=np.int64)
    peaks = np.zeros((2, S))
    peaks[:, 1:] = 1.0
    inv = np.ones((2, S - 1))
    for k, inp in enumerate(spec.inputs):
        p = np.asarray(inp.peaks, dtype=float)
        kinds[k], sizes[k] = _INPUT_CODE[inp.kind], p.size
        peaks[k, : p.size] = p
        peaks[k, p.size :] = p[-1]
        inv[k, : p.size - 1] = 1.0 / np.diff(p)
    cp, cd = (np.atleast_2d(c) for c in spec.rule_centres())
    CP = np.zeros((S, S))
    CD = np.zeros((S, S))
    CP[: cp.shape[0], : cp.shape[1]] = cp
    CD[: cd.shape[0], : cd.shape[1]] = cd
    return {
        "fz_n": len(spec.inputs),
        "fz_kind": kinds,
        "fz_np": sizes,
        "fz_peaks": peaks,
        "fz_inv": inv,
        "fz_cp": CP,
        "fz_cd": CD,
        "fz_min": spec.tnorm == "min",
        "fz_crit": spec.kd_mode == "critical",
    }


def pack_supervisor(sup) -> dict:
    """The fuzzy fields of `afstik.fast.kernels.Controller` for a FuzzySupervisor.

    Cached per spec: the arrays are shared, read-only by convention.
    """
    return _fuzzy_arrays(sup.spec)


def inverse_kind(ctrl) -> int:
    """Kernel code of the controller's inverse: ``EXACT = 0``, ``DLS = 1``."""
    return 1 if type(ctrl.inverse) is DampedLeastSquares else 0


def pack_controller(ctrl):
    """The `afstik.fast.kernels.Controller` record of a controller."""
    from afstik.fast.kernels import Controller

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
        fz = pack_supervisor(ctrl.supervisor)
    inv = ctrl.inverse
    dls = inverse_kind(ctrl) == 1
    return Controller(
        method=int(method),
        gains=gains,
        eps=float(inv.eps) if dls else 0.0,
        lmax=float(inv.lambda_max) if dls else 0.0,
        **fz,
    )


def stack_controllers(records: list):
    """One batch `Controller` record: every field gets a run axis."""
    from afstik.fast.kernels import Controller

    fields = {}
    for name in Controller._fields:
        vals = [getattr(r, name) for r in records]
        if name in ("fz_min", "fz_crit"):
            fields[name] = np.array(vals, dtype=np.bool_)
        elif name in ("method", "fz_n"):
            fields[name] = np.array(vals, dtype=np.int64)
        elif name in ("eps", "lmax"):
            fields[name] = np.array(vals, dtype=float)
        else:
            fields[name] = np.ascontiguousarray(np.stack(vals))
    return Controller(**fields)


def pack_plant_limits(actuators, delay_steps: int, n: int):
    """The kernels' `PlantLimits` record of one run.

    ``actuators``: an [`ActuatorLimits`][afstik.sim.actuators.ActuatorLimits] or None (no
    limits: ``inf``); ``delay_steps``: samples; ``n``: joints. The ``counts``
    field is a fresh (2, n) buffer the kernel fills.
    """
    from afstik.fast.kernels import PlantLimits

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
    cx, cy`` in m); ``P[7]`` holds the desired phi (rad) of a pose task.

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
    return None
