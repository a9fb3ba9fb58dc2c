"""The paper's adaptive fuzzy self-tuning IK (AFSTIK and its reduced forms).

    kp_i, kd_i = F(e_i, e_dot_i)        per task axis, fuzzy supervisor
    v_i = kd_i e_dot_i + kp_i e_i

``F`` is one of the three rule bases of
[`FuzzySupervisor`][afstik.fuzzy.supervisor.FuzzySupervisor]: ``afstik`` (49 rules),
``rrb-afstik`` (16 rules) or ``rrbsi-afstik`` (7 rules, the paper's
proposal). The gains are re-evaluated at every step from that step's error.

Optionally (a spec's ``tau_in`` and ``tau_gain``, s; off by default, so the
paper's method stays the paper's) the supervisor is filtered, per axis:

    e_f     <- e_f     + a_in (e     - e_f)        a = 1 - exp(-dt / tau)
    e_dot_f <- e_dot_f + a_in (e_dot - e_dot_f)
    kp, kd  <- kp + a_gain (F(e_f, e_dot_f) - kp)  (each gain the same way)
    v_i = kd_i e_dot_i + kp_i e_i                  (the raw e, e_dot)

Measurement noise reaches ``e_dot`` (a differentiated signal) strongly, so
``d = |e| - |e_dot|`` and the rule firing jump from sample to sample and the
supervisor injects a disturbance of its own; the input filter is the usual
low-pass on a derivative term (the "filtered derivative" of practical PID),
applied here to the schedule's inputs only, and the gain filter is the
smoothing of a scheduled gain, which keeps the loop a slowly varying linear
one. The feedback law keeps the raw ``e`` and ``e_dot``, so the closed loop
with constant gains is CIK's. The first sample after
[`reset`][afstik.controllers.fuzzy.FuzzySelfTuningCIK.reset] initialises the
filter state (no start-up transient).

Example
-------
>>> import numpy as np
>>> from afstik.fuzzy.spec import paper_spec
>>> from afstik.kinematics import planar2
>>> sup = FuzzySupervisor(paper_spec("rrbsi-afstik", tau_gain=0.01))
>>> ctrl = FuzzySelfTuningCIK(planar2(), supervisor=sup)
>>> _ = ctrl.feedback(np.array([0.05, 0.05]), np.zeros(2), 1e-3)
>>> ctrl.kp                  # the first sample initialises the filter: F(0.05, 0)
array([750.25, 750.25])
>>> _ = ctrl.feedback(np.zeros(2), np.zeros(2), 1e-3)
>>> ctrl.kp.round(2)         # F(0, 0) = 500.5, reached with a 10 ms time constant
array([726.48, 726.48])
>>> ctrl.reset()
>>> _ = ctrl.feedback(np.zeros(2), np.zeros(2), 1e-3)
>>> ctrl.kp
array([500.5, 500.5])
"""

from __future__ import annotations

import numpy as np

from afstik.controllers.base import Controller
from afstik.fuzzy.spec import smoothing_factor
from afstik.fuzzy.supervisor import FuzzySupervisor

__all__ = ["FuzzySelfTuningCIK"]


class FuzzySelfTuningCIK(Controller):
    """CIK whose diagonal gains come from a fuzzy supervisor.

    Parameters
    ----------
    model, inverse
        As for [`Controller`][afstik.controllers.base.Controller].
    supervisor : FuzzySupervisor, optional
        Defaults to the 7-rule RRBSI-AFSTIK supervisor with the paper's ranges.
        Its spec's ``tau_in``, ``tau_gain`` (s) switch on the filters of the
        module docstring.
    """

    def __init__(self, model, inverse="dls", supervisor: FuzzySupervisor | None = None):
        self.supervisor = supervisor or FuzzySupervisor("rrbsi-afstik")
        self.method = self.supervisor.rule_base
        super().__init__(model, inverse)

    def reset(self) -> None:
        """Forget the filter state: the next sample initialises it."""
        self._e_f: np.ndarray | None = None
        self._ed_f: np.ndarray | None = None
        self._k_f: tuple[np.ndarray, np.ndarray] | None = None

    def feedback(self, e, e_dot, dt):
        spec = self.supervisor.spec
        e_in, ed_in = e, e_dot
        if spec.tau_in > 0.0:
            a = smoothing_factor(dt, spec.tau_in)
            if self._e_f is None or self._ed_f is None:
                self._e_f, self._ed_f = np.array(e, dtype=float), np.array(e_dot, dtype=float)
            else:
                self._e_f = self._e_f + a * (e - self._e_f)
                self._ed_f = self._ed_f + a * (e_dot - self._ed_f)
            e_in, ed_in = self._e_f, self._ed_f
        kp, kd = self.supervisor.gains(e_in, ed_in)
        if spec.tau_gain > 0.0:
            if self._k_f is not None:
                a = smoothing_factor(dt, spec.tau_gain)
                kp = self._k_f[0] + a * (kp - self._k_f[0])
                kd = self._k_f[1] + a * (kd - self._k_f[1])
            self._k_f = (kp, kd)
        self.kp, self.kd = kp, kd
        return self.kd * e_dot + self.kp * e

    def describe(self):
        """One line: the method, its supervisor and its inverse."""
        return f"{self.method}: {self.supervisor!r} with {self.inverse!r}"
