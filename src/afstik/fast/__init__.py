"""The compiled (numba) fast path: same time series as the readable path, ~100x quicker.

``simulate(..., backend="auto")`` uses it whenever
[`unsupported_reason`][afstik.fast.unsupported_reason] is empty: planar arms (``PlanarArm``,
optionally with a ``PerturbedJacobian`` model), the five controllers, the exact and DLS inverses,
``m <= n``; the constrained step (``inverse="qp"``) on planar arms
([`afstik.fast.planar_qp`][afstik.fast.planar_qp], with joint limits and null-space tasks);
and URDF robots ([`afstik.fast.urdf_step`][afstik.fast.urdf_step]: one Pinocchio call
and one compiled step per sample, with null-space tasks, joint limits, actuator limits
and a measurement delay). The
readable Python path stays the oracle (``backend="python"``).

The kernels compile on first use (a few seconds) and are cached on disk
(``cache=True``), so later processes start quickly.
"""

from __future__ import annotations

try:  # numba is a core dependency, but keep afstik importable without it
    import numba  # noqa: F401

    AVAILABLE = True
except ImportError:  # pragma: no cover
    AVAILABLE = False

from afstik.fast.pack import unsupported_reason as _planar_reason

BACKENDS = ("auto", "fast", "python")

__all__ = ["AVAILABLE", "BACKENDS", "unsupported_reason", "choose_backend"]


def unsupported_reason(controller, plant=None, limits=None, plant_limits: bool = False) -> str:
    """Why this run has no compiled form (``""`` if it has one).

    URDF models go to [`unsupported_reason`][afstik.fast.urdf_loop.unsupported_reason], planar
    arms with the constrained step (``inverse="qp"``) to
    [`unsupported_reason`][afstik.fast.planar_qp.unsupported_reason], the rest to
    [`unsupported_reason`][afstik.fast.pack.unsupported_reason] (planar arms, which have no
    compiled joint limits without ``qp``). ``plant_limits``: the run has actuator
    limits or a measurement delay (compiled for URDF robots and for planar arms without
    ``qp``).
    """
    from afstik.fast.urdf_loop import unsupported_reason as urdf_reason
    from afstik.fast.urdf_step import constrained, is_urdf_model

    if is_urdf_model(controller.model):
        return urdf_reason(controller, plant, limits)
    if constrained(controller):
        from afstik.fast.planar_qp import unsupported_reason as planar_qp_reason

        return planar_qp_reason(controller, plant, limits, plant_limits)
    if limits is not None:
        return "joint limits on a planar arm have no compiled form"
    return _planar_reason(controller, plant)


def choose_backend(
    backend: str, controller, plant=None, limits=None, plant_limits: bool = False
) -> str:
    """Resolve ``"auto" | "fast" | "python"`` to ``"fast"`` or ``"python"``.

    ``"fast"`` raises [`InputError`][afstik.errors.InputError] when the run has no
    compiled form; ``"auto"`` then falls back to ``"python"``.
    """
    from afstik.errors import InputError, check_choice

    check_choice("backend", backend, BACKENDS)
    if backend == "python":
        return "python"
    why = (
        "numba is not installed"
        if not AVAILABLE
        else unsupported_reason(controller, plant, limits, plant_limits)
    )
    if not why:
        return "fast"
    if backend == "fast":
        raise InputError("backend", backend, f"auto or python here: {why}")
    return "python"
