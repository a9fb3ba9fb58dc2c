"""The named robustness scenarios: uncertain kinematics, noise and singular paths.

Each [`RobustnessScenario`][afstik.studies.scenarios.RobustnessScenario] fixes a robot (the paper's
planar arms, all nominal links 1 m), a desired path, the initial joints, a duration and an
[`Uncertainty`][afstik.sim.uncertainty.Uncertainty] (how the true robot and the
measurement differ from the controller's model). Singular scenarios also run
with the exact inverse besides damped least squares.

Unless a scenario says otherwise the arm starts *on* the path and moving with
it, according to its nominal model (``q0`` solves the nominal inverse
kinematics at ``x_d(0)`` and ``qd0 = J(q0)^-1 xd_d(0)``), so that every tracking
error comes from the uncertainty or the path, not from a start-up transient.

The set (``afstik robustness --list`` prints it):

two-link arm, task (x, y), circle centre (1.0, 0.5) m, radius 0.4 m, period 6 s, 6 s
    ``p2-exact``     exact model (the control case)
    ``p2-mild``      links +1/-1 cm, joint zeros +0.01/-0.005 rad, Jacobian 2 %
    ``p2-severe``    links +10/-5 cm, joint zeros +0.05/-0.05 rad, Jacobian 20 %
    ``p2-noise``     1 mm Gaussian noise on the measured x_e
    ``p2-tool``      an unknown 15 cm tool on the last link
two-link arm, singular paths (DLS and exact inverse), circles of period 6 s, 6 s
    ``p2-near-base``    circle passing 2.4 cm from the base (elbow almost folded)
    ``p2-near-reach``   circle reaching 1.999 m of the 2 m reach (arm almost stretched)
    ``p2-through-base`` the paper's figure-eight, five times faster (period 16 s),
                        from the paper's q(0): passes exactly through the base at 8 s;
                        10 s, late metrics over 6-10 s
two-link arm, refused
    ``p2-figure8-tool`` the paper's figure-eight with a 10 cm tool: a1 != a2, the
                        base point (0, 0) is outside the true workspace
three-link arm, task (x, y, phi), the butterfly (phi_d = 0), first 6 s
    ``p3-exact``, ``p3-mild``, ``p3-severe``, ``p3-noise``, ``p3-tool`` as above
three-link arm, singular paths (DLS and exact inverse), phi_d = 0, period 6 s, 6 s
    ``p3-near-wrist``    circle whose wrist point passes 2 cm from the base
    ``p3-through-wrist`` circle whose wrist point passes exactly through the base at 3 s
actuator limits and delay ([`afstik.sim.actuators`][afstik.sim.actuators]), exact kinematics, the
paths above, 6 s
    ``p2-sat-qdd``   circle, |qdd| <= 0.8 rad/s^2 per joint (the path needs up to 0.91)
    ``p2-sat-qd``    circle, |qd| <= 0.55 rad/s per joint (the path needs up to 0.62)
    ``p2-delay-5ms`` circle, the controller sees q, qd 5 samples (5 ms at dt = 1 ms) late
    ``p3-sat-qdd``   butterfly, |qdd| <= 10 rad/s^2 per joint (the path needs up to 13)
    ``p3-sat-qd``    butterfly, |qd| <= 2 rad/s per joint (the path needs up to 2.15)
    ``p3-delay-5ms`` butterfly, the controller sees q, qd 5 samples late

The limits are set just below what the path itself needs at its peaks, so
every method must fall behind for part of the path and then recover; the
controller does not know the limits.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from afstik.errors import InputError, check_choice
from afstik.kinematics import ROBOTS, PlanarArm
from afstik.paths.planar import Butterfly, Circle, FigureEight, Trajectory, WithOrientation
from afstik.sim.actuators import ActuatorLimits
from afstik.sim.uncertainty import Uncertainty

__all__ = ["RobustnessScenario", "SCENARIOS", "get_scenario", "describe_scenarios", "planar_ik"]


@dataclass(frozen=True)
class RobustnessScenario:
    """One named robustness case.

    Attributes
    ----------
    name, description : str
    group : str
        ``uncertainty``, ``noise``, ``tool``, ``singular`` or ``refused``.
    robot : str
        ``planar2`` or ``planar3`` (nominal links 1 m).
    path : Trajectory
        The desired path (pose paths include phi_d).
    duration : float
        Length of the run (s).
    uncertainty : Uncertainty
        True robot and measurement versus the nominal model.
    q0 : tuple of float or None
        Initial joints (rad); None starts on the path (nominal IK at x_d(0)).
    elbow : int
        +1 or -1: which inverse-kinematics branch ``q0 = None`` uses.
    inverses : tuple of str
        Inverses to compare; singular scenarios run both ``dls`` and ``exact``.
    transient : float
        Seconds left out of the "late" metrics (RMS and max after the
        transient), 1 s by default; 6 s for ``p2-through-base`` so that those
        metrics cover the crossing at 8 s, not the start from the paper's q(0).
    qd_max, qdd_max : float, tuple of float or None
        Actuator limits of every joint, or one per joint (rad/s, rad/s^2);
        None: no limit.
    delay_steps : int
        Measurement delay in samples (``delay_steps * dt`` seconds).
    """

    name: str
    description: str
    group: str
    robot: str
    path: Trajectory
    duration: float
    uncertainty: Uncertainty = field(default_factory=Uncertainty)
    q0: tuple[float, ...] | None = None
    elbow: int = 1
    inverses: tuple[str, ...] = ("dls",)
    transient: float = 1.0
    qd_max: float | tuple[float, ...] | None = None
    qdd_max: float | tuple[float, ...] | None = None
    delay_steps: int = 0

    def limits_text(self) -> str:
        """The actuator limits and delay in words, e.g. ``qdd ≤ 0.8 rad/s²``; "" if none."""

        def fmt(v):
            return "/".join(f"{x:g}" for x in v) if isinstance(v, tuple | list) else f"{v:g}"

        what = []
        if self.qd_max is not None:
            what.append(f"qd ≤ {fmt(self.qd_max)} rad/s")
        if self.qdd_max is not None:
            what.append(f"qdd ≤ {fmt(self.qdd_max)} rad/s²")
        if self.delay_steps:
            what.append(f"delay {self.delay_steps} sample{'s' if self.delay_steps > 1 else ''}")
        return ", ".join(what)

    def actuator_limits(self) -> ActuatorLimits | None:
        """The scenario's [`ActuatorLimits`][afstik.sim.actuators.ActuatorLimits], or None without
        limits."""
        if self.qd_max is None and self.qdd_max is None:
            return None
        n = self.model().n_joints
        return ActuatorLimits.from_values(self.qd_max, self.qdd_max, n_joints=n)

    def model(self) -> PlanarArm:
        """The nominal arm the controller uses."""
        return ROBOTS[self.robot]()

    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """``(q0, qd0)`` in rad and rad/s.

        With ``q0`` given the arm starts at rest there (the paper's start).
        Otherwise it starts on the path and moving with it, according to its
        nominal model: ``q0`` solves the IK of ``x_d(0)`` and
        ``qd0 = J(q0)^-1 xd_d(0)``.
        """
        n = self.model().n_joints
        if self.q0 is not None:
            return np.array(self.q0, dtype=float), np.zeros(n)
        x0, v0, _ = self.path.evaluate(np.array([0.0]))
        arm = self.model()
        q0 = planar_ik(arm, x0[0], self.elbow)
        qd0 = np.linalg.solve(arm.jacobian(q0), v0[0])
        return q0, qd0


def planar_ik(arm: PlanarArm, x, elbow: int = 1) -> np.ndarray:
    """Closed-form IK of a 2-link position arm or a 3-link pose arm (rad).

    ``elbow = +1`` picks ``q2 >= 0``. Raises [`InputError`][afstik.errors.InputError] outside the
    workspace.
    """
    x = np.asarray(x, dtype=float)
    a = arm.a
    if arm.task == "pose":
        if arm.n_joints != 3:
            raise InputError("robot", arm.name, "a 2-link position or 3-link pose arm")
        w = x[:2] - a[2] * np.array([np.cos(x[2]), np.sin(x[2])])
        a1, a2 = a[0], a[1]
    else:
        if arm.n_joints != 2:
            raise InputError("robot", arm.name, "a 2-link position or 3-link pose arm")
        w, (a1, a2) = x[:2], a
    c2 = (w @ w - a1**2 - a2**2) / (2 * a1 * a2)
    if not -1 - 1e-12 <= c2 <= 1 + 1e-12:
        raise InputError("x", x.tolist(), f"a point inside the workspace of {arm.name}")
    q2 = elbow * np.arccos(np.clip(c2, -1.0, 1.0))
    q1 = np.arctan2(w[1], w[0]) - np.arctan2(a2 * np.sin(q2), a1 + a2 * np.cos(q2))
    q = [q1, q2]
    if arm.task == "pose":
        q.append(x[2] - q1 - q2)
    return np.array(q) - arm.joint_offsets


# -- the set ------------------------------------------------------------------
_CIRCLE = Circle(cx=1.0, cy=0.5, radius=0.4, omega=2 * np.pi / 6.0)
_MILD2 = Uncertainty(link_errors=(0.01, -0.01), joint_offsets=(0.01, -0.005), jacobian_error=0.02)
_SEVERE2 = Uncertainty(
    link_errors=(0.10, -0.05), joint_offsets=(0.05, -0.05), jacobian_error=0.2, seed=1
)
_MILD3 = Uncertainty(
    link_errors=(0.01, -0.01, 0.01), joint_offsets=(0.01, -0.005, 0.005), jacobian_error=0.02
)
_SEVERE3 = Uncertainty(
    link_errors=(0.10, -0.05, 0.05),
    joint_offsets=(0.05, -0.05, 0.05),
    jacobian_error=0.2,
    seed=1,
)
_NOISE = Uncertainty(noise_std=0.001, seed=3)
_TOOL = Uncertainty(tool_extension=0.15)
_BUTTERFLY = WithOrientation(Butterfly(), phi=0.0)
_BOTH = ("dls", "exact")


def _set() -> dict[str, RobustnessScenario]:
    S = RobustnessScenario  # a short name keeps the table below one case per block
    s = [
        S("p2-exact", "circle, exact model (control case)", "uncertainty", "planar2",
                 _CIRCLE, 6.0),
        S("p2-mild", "circle, links +1/-1 cm, joint zeros +0.01/-0.005 rad, Jacobian 2 %",
                 "uncertainty", "planar2", _CIRCLE, 6.0, _MILD2),
        S("p2-severe",
                 "circle, links +10/-5 cm, joint zeros +0.05/-0.05 rad, Jacobian 20 %",
                 "uncertainty", "planar2", _CIRCLE, 6.0, _SEVERE2),
        S("p2-noise", "circle, 1 mm Gaussian noise on the measured x_e", "noise",
                 "planar2", _CIRCLE, 6.0, _NOISE),
        S("p2-tool", "circle, unknown 15 cm tool on the last link", "tool", "planar2",
                 _CIRCLE, 6.0, _TOOL),
        S("p2-near-base", "circle passing 2.4 cm from the base (elbow almost folded)",
                 "singular", "planar2",
                 Circle(cx=0.3, cy=0.3, radius=0.4, omega=2 * np.pi / 6.0, phase=np.pi / 4),
                 6.0, inverses=_BOTH),
        S("p2-near-reach", "circle reaching 1.999 m of the 2 m reach (almost stretched)",
                 "singular", "planar2",
                 Circle(cx=1.2, cy=0.0, radius=0.799, omega=2 * np.pi / 6.0, phase=np.pi),
                 6.0, inverses=_BOTH),
        S("p2-through-base",
                 "paper's figure-eight 5x faster (period 16 s) from the paper's q(0); "
                 "exactly through the base at t = 8 s",
                 "singular", "planar2",
                 FigureEight(wx=0.25 * np.pi, wy=0.125 * np.pi), 10.0,
                 q0=(0.0, 0.9 * np.pi), inverses=_BOTH, transient=6.0),
        S("p2-figure8-tool",
                 "paper's figure-eight with a 10 cm tool: a1 != a2 puts the base point "
                 "outside the true workspace, so the run is refused",
                 "refused", "planar2", FigureEight(), 80.0,
                 Uncertainty(tool_extension=0.1), q0=(0.0, 0.9 * np.pi)),
        S("p3-exact", "butterfly (phi_d = 0), exact model (control case)", "uncertainty",
                 "planar3", _BUTTERFLY, 6.0, elbow=-1),
        S("p3-mild", "butterfly, links +1/-1/+1 cm, joint zeros 0.01/-0.005/0.005 rad, "
                 "Jacobian 2 %", "uncertainty", "planar3", _BUTTERFLY, 6.0, _MILD3, elbow=-1),
        S("p3-severe", "butterfly, links +10/-5/+5 cm, joint zeros 0.05/-0.05/0.05 rad, "
                 "Jacobian 20 %", "uncertainty", "planar3", _BUTTERFLY, 6.0, _SEVERE3,
                 elbow=-1),
        S("p3-noise", "butterfly, 1 mm / 1 mrad Gaussian noise on the measured x_e",
                 "noise", "planar3", _BUTTERFLY, 6.0, _NOISE, elbow=-1),
        S("p3-tool", "butterfly, unknown 15 cm tool on the last link", "tool", "planar3",
                 _BUTTERFLY, 6.0, _TOOL, elbow=-1),
        S("p3-near-wrist", "circle (phi_d = 0) whose wrist passes 2 cm from the base",
                 "singular", "planar3",
                 WithOrientation(Circle(cx=1.0, cy=0.5, radius=0.48, omega=2 * np.pi / 6.0,
                                        phase=np.pi / 2)),
                 6.0, inverses=_BOTH),
        S("p3-through-wrist",
                 "circle (phi_d = 0) whose wrist passes exactly through the base at t = 3 s",
                 "singular", "planar3",
                 WithOrientation(Circle(cx=1.0, cy=0.5, radius=0.5, omega=2 * np.pi / 6.0,
                                        phase=np.pi / 2)),
                 6.0, inverses=_BOTH),
        S("p2-sat-qdd", "circle, |qdd| <= 0.8 rad/s^2 per joint (path needs 0.91)",
                 "saturation", "planar2", _CIRCLE, 6.0, qdd_max=0.8),
        S("p2-sat-qd", "circle, |qd| <= 0.55 rad/s per joint (path needs 0.62)",
                 "saturation", "planar2", _CIRCLE, 6.0, qd_max=0.55),
        S("p2-delay-5ms", "circle, q and qd measured 5 samples late (5 ms at dt = 1 ms)",
                 "delay", "planar2", _CIRCLE, 6.0, delay_steps=5),
        S("p3-sat-qdd", "butterfly, |qdd| <= 10 rad/s^2 per joint (path needs 13)",
                 "saturation", "planar3", _BUTTERFLY, 6.0, elbow=-1, qdd_max=10.0),
        S("p3-sat-qd", "butterfly, |qd| <= 2 rad/s per joint (path needs 2.15)",
                 "saturation", "planar3", _BUTTERFLY, 6.0, elbow=-1, qd_max=2.0),
        S("p3-delay-5ms",
                 "butterfly, q and qd measured 5 samples late (5 ms at dt = 1 ms)", "delay",
                 "planar3", _BUTTERFLY, 6.0, elbow=-1, delay_steps=5),
    ]  # fmt: skip
    return {sc.name: sc for sc in s}


#: Every scenario by name, in table order.
SCENARIOS: dict[str, RobustnessScenario] = _set()


def get_scenario(name: str) -> RobustnessScenario:
    """The scenario called ``name``."""
    check_choice("scenario", name, SCENARIOS)
    return SCENARIOS[name]


def describe_scenarios() -> str:
    """One line per scenario, for ``afstik robustness --list``."""
    width = max(len(n) for n in SCENARIOS)
    lines = []
    for sc in SCENARIOS.values():
        inv = "+".join(sc.inverses)
        lines.append(
            f"{sc.name:<{width}}  {sc.robot}  {sc.duration:>4g} s  {inv:<9}  {sc.description}"
        )
    return "\n".join(lines)
