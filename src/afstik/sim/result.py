"""The result of one simulated run: time series, metrics, plots and export.

Modelled on python-control's response objects: the arrays are attributes,
and the object knows how to summarise
([`SimulationResult.metrics`][afstik.sim.result.SimulationResult.metrics]), draw
([`SimulationResult.plot`][afstik.sim.result.SimulationResult.plot]) and save itself
([`SimulationResult.to_csv`][afstik.sim.result.SimulationResult.to_csv],
[`SimulationResult.save`][afstik.sim.result.SimulationResult.save]).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from afstik.files.run import timeseries_header
from afstik.io import write_csv, write_json
from afstik.sim.metrics import gain_metrics, tracking_metrics

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "SimulationResult",
    "STATUSES",
    "degradation",
    "off_path",
    "HELD_FRACTION",
    "DEGRADED_ERROR",
]

#: ``ok``: ran to the end; ``degraded``: ran to the end but held at its limits or
#: off the path ([`degradation`][afstik.sim.result.degradation]); ``diverged``: stopped early,
#: arrays hold what was computed; ``interrupted``: stopped by Ctrl-C, arrays hold the samples
#: finished.
STATUSES = ("ok", "degraded", "diverged", "interrupted")

#: A run is degraded when its joint limits acted on more than this fraction of its samples.
HELD_FRACTION = 0.5
#: ... or when its RMS error after the transient exceeds this on some axis (m or rad).
DEGRADED_ERROR = 0.05
#: The transient (s) excluded from the error test, as in
#: [`SimulationResult.metrics`][afstik.sim.result.SimulationResult.metrics].
DEGRADED_TRANSIENT = 2.0
#: The error test needs at least this much of the run (s) after the transient.
DEGRADED_LATE = 1.0


@dataclass
class SimulationResult:
    """Samples ``t_k = k dt`` of one closed-loop IK run.

    Attributes
    ----------
    t : (N,) s
    q, qd : (N, n) joint positions (rad) and velocities (rad/s)
    x_d, x : (N, m) desired and measured task coordinates (m, rad)
    e, e_dot : (N, m) task error (m, rad) and error rate (per s) the controller saw:
        of the measured ``x`` (with the measurement noise, if any)
    kp, kd : (N, m) gains applied at each sample (1/s^2, 1/s)
    damping : (N,) DLS damping lambda^2 used at each sample (0 if undamped)
    axes : task axis names
    meta : robot, trajectory, method, dt, duration and settings
    status : one of `STATUSES`; ``reason`` says why it stopped
    joint_limits : how joint limits were handled (``handling``: enforce, avoid
        or off), clamp counts and remaining violations; empty without limits
    clamps : (K, 5) every clamp as (sample k, joint index, kind index into
        `afstik.sim.limits.CLAMP_KINDS`, value before, bound), or None
    tau : (N, n) joint torques (N m, or N for prismatic joints) applied over
        ``[t_k, t_{k+1})`` by a dynamic plant, or None (kinematic plant)
    torque : the dynamic plant's torque report (limits, clips per joint,
        max |tau| per joint); empty for the kinematic plant
    tau_clips : (K, 4) every torque clip as (sample k, joint index, commanded
        tau, limit), or None
    constraints : the constrained step's report (limits, active rows per kind,
        solver failures, solve time;
        [`ConstrainedStep.report`][afstik.constraints.step.ConstrainedStep.report]); empty for the
        other inverses
    e_true : (N, m) the true tracking error (m, rad) under measurement noise: ``x_d``
        against the plant's ``x_e`` without the noise (of the state the controller saw,
        so with a delay the delayed one), or None without noise (then it equals ``e``).
        [`metrics`][afstik.sim.result.SimulationResult.metrics] score it;
        [`measured_metrics`][afstik.sim.result.SimulationResult.measured_metrics] score ``e``
    actuators : the plant's actuator limits and measurement delay
        ([`afstik.sim.actuators`][afstik.sim.actuators]): ``delay_steps``, ``delay_s``, ``qd_max``,
        ``qdd_max`` (null = none) and the counts ``qd_saturations``,
        ``qdd_saturations`` per joint; empty without limits or delay
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    x_d: np.ndarray
    x: np.ndarray
    e: np.ndarray
    e_dot: np.ndarray
    kp: np.ndarray
    kd: np.ndarray
    damping: np.ndarray
    axes: tuple[str, ...]
    meta: dict = field(default_factory=dict)
    status: str = "ok"
    reason: str = ""
    joint_limits: dict = field(default_factory=dict)
    clamps: np.ndarray | None = None
    tau: np.ndarray | None = None
    torque: dict = field(default_factory=dict)
    tau_clips: np.ndarray | None = None
    actuators: dict = field(default_factory=dict)
    constraints: dict = field(default_factory=dict)
    e_true: np.ndarray | None = None

    @property
    def n_samples(self) -> int:
        return len(self.t)

    @property
    def method(self) -> str:
        return self.meta.get("method", "?")

    def metrics(self, transient: float = 2.0, settle_tol: float = 1e-3) -> dict:
        """IAE, ISE, ITAE, max |e|, RMS after ``transient`` s, settling time; per axis.

        Of the true tracking error: ``e_true`` under measurement noise, else ``e``
        (the same then). A controller that follows the noise is not rewarded.
        With them the gains' chatter after the same transient (``kp_sd``,
        ``kp_tv_per_s``, ``kd_sd``, ``kd_tv_per_s``:
        [`gain_metrics`][afstik.sim.metrics.gain_metrics]).
        """
        e = self.e if self.e_true is None else self.e_true
        return _metrics(self.t, e, self.kp, self.kd, self.axes, transient, settle_tol)

    def measured_metrics(self, transient: float = 2.0, settle_tol: float = 1e-3) -> dict:
        """The same metrics of the measured error ``e`` (what the controller saw; the
        gains' are the same as in [`metrics`][afstik.sim.result.SimulationResult.metrics])."""
        return _metrics(self.t, self.e, self.kp, self.kd, self.axes, transient, settle_tol)

    def summary(self, **kw) -> dict:
        """The ``metrics.json`` document: run description plus metrics.

        The metrics are those of the true error
        ([`metrics`][afstik.sim.result.SimulationResult.metrics]); under measurement
        noise ``measured`` holds those of the measured one.
        """
        doc = {
            "robot": self.meta.get("robot"),
            "trajectory": self.meta.get("trajectory"),
            "method": self.meta.get("method"),
            "dt": self.meta.get("dt"),
            "duration": self.meta.get("duration"),
            "axes": list(self.axes),
        }
        doc.update(self.metrics(**kw))
        if self.e_true is not None:  # under measurement noise: the measured error's beside them
            doc["measured"] = self.measured_metrics(**kw)
        doc["status"] = self.status
        doc["reason"] = self.reason
        doc["samples"] = self.n_samples
        if self.joint_limits:
            doc["joint_limits"] = self.joint_limits
        if self.torque:
            doc.update(self.torque)
        if self.actuators:
            doc["actuators"] = self.actuators
        if self.constraints:
            doc["constraints"] = self.constraints
        doc["settings"] = {
            k: v
            for k, v in self.meta.items()
            if k not in ("robot", "trajectory", "method", "dt", "duration")
        }
        return doc

    # -- export -----------------------------------------------------------
    def columns(self) -> tuple[list[str], np.ndarray]:
        """Header and data of ``timeseries.csv``."""
        n = self.q.shape[1]
        header = timeseries_header(
            n, self.axes, tau=self.tau is not None, e_true=self.e_true is not None
        )
        cols = [self.t[:, None], self.q, self.qd]
        for i in range(len(self.axes)):
            cols.append(
                np.stack(
                    [self.x_d[:, i], self.x[:, i], self.e[:, i], self.kp[:, i], self.kd[:, i]],
                    axis=1,
                )
            )
        if self.tau is not None:
            cols.append(self.tau)
        if self.e_true is not None:
            cols.append(self.e_true)
        return header, np.hstack(cols)

    def to_csv(self, path: str | Path) -> Path:
        """Write ``timeseries.csv`` (one row per sample) atomically."""
        header, data = self.columns()
        return write_csv(path, header, data)

    def save(self, out_dir: str | Path) -> tuple[Path, Path]:
        """Write ``timeseries.csv`` and ``metrics.json`` into ``out_dir``."""
        out = Path(out_dir)
        csv = self.to_csv(out / "timeseries.csv")
        js = write_json(out / "metrics.json", self.summary())
        return csv, js

    # -- plots ------------------------------------------------------------
    def plot(self, kind: str = "errors", ax: Axes | None = None, **kw) -> Figure:
        """Draw ``"errors"``, ``"path"``, ``"kp"`` or ``"kd"``; returns the figure."""
        # matplotlib on first use, so that ``import afstik`` does not load it
        from afstik.plots import paper as plots

        return plots.plot_results([self], kind=kind, ax=ax, **kw)

    def __repr__(self) -> str:
        return (
            f"SimulationResult({self.meta.get('robot')}, {self.meta.get('trajectory')}, "
            f"{self.method}, {self.n_samples} samples, status={self.status!r})"
        )


def _metrics(t, e, kp, kd, axes, transient, settle_tol) -> dict:
    """``tracking_metrics | gain_metrics`` of one run: by one compiled pass
    ([`afstik.fast.run_metrics`][afstik.fast.run_metrics], the same values) when numba is
    there."""
    from afstik.fast import AVAILABLE

    if AVAILABLE:
        from afstik.fast.run_metrics import run_metrics

        return run_metrics(t, e, kp, kd, axes, transient, settle_tol)
    out = tracking_metrics(t, e, axes, transient, settle_tol)
    return out | gain_metrics(t, kp, kd, axes, transient)


def degradation(result: SimulationResult, held=(), held_off=None) -> str:
    """Why a finished run is ``degraded``, or ``""``.

    Degraded means either

    * held at its joint limits: on more than `HELD_FRACTION` of the
      samples a joint-limit clamp fired (position or velocity,
      [`afstik.sim.limits.JointLimits`][afstik.sim.limits.JointLimits]) or a position or velocity
      row of the constrained step was active (``held``, sample indices); or
    * off the path ([`off_path`][afstik.sim.result.off_path]): the RMS error after
      `DEGRADED_TRANSIENT` s exceeds `DEGRADED_ERROR` (m or rad)
      on some axis, in a run that lasts `DEGRADED_LATE` s beyond it.

    ``held_off(start)``, optional: what held the run off its path from sample ``start`` on
    (a constrained step's obstacle,
    [`ConstrainedStep.held_off`][afstik.constraints.step.ConstrainedStep.held_off]), added to
    the off-path reason when it says something.

    Torque clips and actuator saturations do not count as held (a run that
    saturates its actuators on most samples and still tracks is not
    degraded); what they cost in tracking shows in the second test.
    A clamped state stays bounded, so the divergence test alone does not see
    such runs.
    """
    n = result.n_samples
    if n == 0:
        return ""
    marks = [np.asarray(held, dtype=int).ravel()]
    if result.clamps is not None and len(result.clamps):
        marks.append(np.asarray(result.clamps)[:, 0].astype(int))
    count = len(np.unique(np.concatenate(marks)))
    if count > HELD_FRACTION * n:
        return f"held at its joint limits on {count} of {n} samples (more than {HELD_FRACTION:.0%})"
    late = float(result.t[-1]) - DEGRADED_TRANSIENT
    why = off_path(result.metrics(transient=DEGRADED_TRANSIENT), late)
    if why and held_off is not None:
        why = ", ".join(
            filter(None, (why, held_off(int(np.searchsorted(result.t, DEGRADED_TRANSIENT)))))
        )
    return why


def off_path(metrics: dict, late_s: float) -> str:
    """Why a run's metrics say it left the path, or ``""``.

    ``metrics`` as [`SimulationResult.metrics`][afstik.sim.result.SimulationResult.metrics] gives
    them (a batch run's document holds the same): some axis's ``rms_after_transient`` above
    `DEGRADED_ERROR` (m or rad), over at least `DEGRADED_LATE` s
    after the transient (``late_s``; a shorter tail is not judged).
    """
    if not late_s >= DEGRADED_LATE:
        return ""
    for axis, v in metrics.get("rms_after_transient", {}).items():
        if v > DEGRADED_ERROR:  # nan (no sample after the transient) is not
            return f"RMS |e_{axis}| after the transient is {v:.4g}, beyond {DEGRADED_ERROR:g}"
    return ""
