"""The paper's adaptive fuzzy self-tuning IK (AFSTIK and its reduced forms).

    kp_i, kd_i = F(e_i, e_dot_i)        per task axis, fuzzy supervisor
    v_i = kd_i e_dot_i + kp_i e_i

``F`` is one of the three rule bases of
[`FuzzySupervisor`][afstik.fuzzy.supervisor.FuzzySupervisor]: ``afstik`` (49 rules),
``rrb-afstik`` (16 rules) or ``rrbsi-afstik`` (7 rules, the paper's
proposal). The gains are re-evaluated at every step from that step's error.
"""

from __future__ import annotations

from afstik.controllers.base import Controller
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
    """

    def __init__(self, model, inverse="dls", supervisor: FuzzySupervisor | None = None):
        self.supervisor = supervisor or FuzzySupervisor("rrbsi-afstik")
        self.method = self.supervisor.rule_base
        super().__init__(model, inverse)

    def feedback(self, e, e_dot, dt):
        self.kp, self.kd = self.supervisor.gains(e, e_dot)
        return self.kd * e_dot + self.kp * e

    def describe(self):
        """One line: the method, its supervisor and its inverse."""
        return f"{self.method}: {self.supervisor!r} with {self.inverse!r}"
