"""The five controllers behind one interface, and a factory by name."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal, overload

from numpy.typing import ArrayLike

from afstik.controllers.base import Controller
from afstik.controllers.cik import ConventionalCIK
from afstik.controllers.csosm import CSOSMAIK
from afstik.controllers.fuzzy import FuzzySelfTuningCIK
from afstik.controllers.inverse import Inverse
from afstik.errors import InputError, check_choice
from afstik.fuzzy.spec import SupervisorSpec
from afstik.fuzzy.supervisor import FuzzySupervisor
from afstik.kinematics.base import Kinematics
from afstik.spec.defaults import DEFAULTS, FUZZY_DEFAULTS

if TYPE_CHECKING:
    from afstik.fast.user_step import FastStep

__all__ = [
    "Controller",
    "ConventionalCIK",
    "FuzzySelfTuningCIK",
    "CSOSMAIK",
    "METHODS",
    "FUZZY_METHODS",
    "make_controller",
]

#: Fuzzy methods and their rule counts.
FUZZY_METHODS = {"afstik": 49, "rrb-afstik": 16, "rrbsi-afstik": 7}
#: Every method, in the order tables list them.
METHODS = ("cik", "csosm-aik", "afstik", "rrb-afstik", "rrbsi-afstik")
#: Values of ``make_controller``'s ``backend``.
BACKENDS = ("python", "fast", "auto")


@overload
def make_controller(
    method: str, model: Kinematics, inverse: Inverse | str = ..., *,
    backend: Literal["python"] = ..., **options: Any,
) -> Controller: ...  # fmt: skip


@overload
def make_controller(
    method: str, model: Kinematics, inverse: Inverse | str = ..., *,
    backend: Literal["fast"], **options: Any,
) -> FastStep: ...  # fmt: skip


@overload
def make_controller(
    method: str, model: Kinematics, inverse: Inverse | str = ..., *, backend: str, **options: Any
) -> Controller | FastStep: ...


def make_controller(
    method: str,
    model: Kinematics,
    inverse: Inverse | str = DEFAULTS["inverse.name"],
    *,
    kp: ArrayLike | None = None,
    kd: ArrayLike | None = None,
    tnorm: str = FUZZY_DEFAULTS["tnorm"],
    kd_mode: str = FUZZY_DEFAULTS["kd_mode"],
    kp_range: tuple[float, float] = FUZZY_DEFAULTS["kp_range"],
    kd_range: tuple[float, float] = FUZZY_DEFAULTS["kd_range"],
    input_range: float = FUZZY_DEFAULTS["input_range"],
    output: str = FUZZY_DEFAULTS["output"],
    k0: tuple[float, float] | None = None,
    tau_in: float = FUZZY_DEFAULTS["tau_in"],
    tau_gain: float = FUZZY_DEFAULTS["tau_gain"],
    supervisor: SupervisorSpec | None = None,
    backend: str = "python",
    **csosm,
) -> Controller | FastStep:
    """Build a controller by method name.

    ``kp``/``kd`` set the fixed gains of ``cik`` (default 450, 450) and of
    ``csosm-aik`` (default 450, 200); ``ki``/``k1`` go to ``csosm-aik``. The
    fuzzy options go to [`paper_spec`][afstik.fuzzy.spec.paper_spec] for the
    method's rule base; ``output="increment"`` adds the supervisor's output to
    ``k0`` (default: the CIK gains ``(kp, kd)``, 450 and 450); ``tau_in`` and
    ``tau_gain`` (s; 0, the default: off) low-pass the supervisor's inputs and
    gains ([`afstik.controllers.fuzzy`][afstik.controllers.fuzzy]). ``supervisor``
    (a [`SupervisorSpec`][afstik.fuzzy.spec.SupervisorSpec]) replaces the rule base of
    a fuzzy method altogether; the fuzzy options must then stay at their
    defaults (the spec holds them). Every default is in
    `afstik.spec.defaults.DEFAULTS`.

    ``backend="fast"`` returns the compiled step for your own loop, a
    [`FastStep`][afstik.fast.user_step.FastStep] with the same ``step`` (URDF
    robots; anything else is refused with one line); ``"auto"`` returns it when
    the controller has a compiled form, else the readable controller; ``"python"``
    (the default) the readable controller.
    """
    check_choice("backend", backend, BACKENDS)
    ctrl = _readable(method, model, inverse, kp, kd, supervisor, csosm, options={
        "tnorm": tnorm, "kd_mode": kd_mode, "kp_range": kp_range, "kd_range": kd_range,
        "input_range": input_range, "output": output, "k0": k0, "tau_in": tau_in,
        "tau_gain": tau_gain,
    })  # fmt: skip
    if backend == "python":
        return ctrl
    # the compiled step imports numba and Pinocchio: only its users pay for that
    from afstik.fast.mujoco_loop import config_reason
    from afstik.fast.urdf_loop import unsupported_reason
    from afstik.fast.urdf_step import constrained
    from afstik.fast.user_step import FastStep, filtered_reason

    why = unsupported_reason(ctrl) or config_reason(ctrl.model) or constrained(ctrl)
    why = why or filtered_reason(ctrl)
    if backend == "auto" and why:
        return ctrl
    return FastStep(ctrl)


def _readable(method, model, inverse, kp, kd, supervisor, csosm, options) -> Controller:
    """The readable controller of [`make_controller`][afstik.controllers.make_controller]."""
    check_choice("method", method, METHODS)
    cik_kp = DEFAULTS["cik.kp"] if kp is None else kp
    cik_kd = DEFAULTS["cik.kd"] if kd is None else kd
    if supervisor is not None:
        if method not in FUZZY_METHODS:
            raise InputError("supervisor", supervisor.name, "only with a fuzzy method")
        k0 = options["k0"]
        given = {}
        for key, v in options.items():
            v = tuple(v) if key in ("kp_range", "kd_range") else v
            if key != "k0" and v != FUZZY_DEFAULTS[key]:
                given[key] = v
        if k0 is not None:
            given["k0"] = k0
        if given:
            key = next(iter(given))
            allowed = "its default with a supervisor spec (set it in the spec)"
            raise InputError(key, given[key], allowed)
        return FuzzySelfTuningCIK(model, inverse, supervisor=FuzzySupervisor(supervisor))
    if method == "cik":
        return ConventionalCIK(model, inverse, kp=cik_kp, kd=cik_kd)
    if method == "csosm-aik":
        gains = {k: v for k, v in (("kp", kp), ("kd", kd)) if v is not None}
        return CSOSMAIK(model, inverse, **gains, **csosm)
    k0 = options["k0"]
    sup = FuzzySupervisor(
        method,
        input_range=options["input_range"],
        kp_range=options["kp_range"],
        kd_range=options["kd_range"],
        tnorm=options["tnorm"],
        kd_mode=options["kd_mode"],
        output=options["output"],
        k0=(cik_kp, cik_kd) if k0 is None else k0,
        tau_in=options["tau_in"],
        tau_gain=options["tau_gain"],
    )
    return FuzzySelfTuningCIK(model, inverse, supervisor=sup)
