"""The fuzzy supervisor that tunes the diagonal gains Kp and Kd per task axis.

For each task axis i the supervisor reads the error ``e_i`` (m or rad) and its
rate ``e_dot_i`` (per s) and evaluates a [`SupervisorSpec`][afstik.fuzzy.spec.SupervisorSpec]:
the spec's fuzzy inputs (clipped to their universes), the rule strengths
(product or min t-norm) and the centre averages

    dKp = sum_r w_r kp_c[r] / sum_r w_r,   dKd = sum_r w_r kd_c[r] / sum_r w_r

with ``kp = dKp`` (``output="absolute"``) or ``kp = kp0 + dKp``
(``output="increment"``), and the same for kd, or ``kd = 2 sqrt(kp)`` with
``kd_mode="critical"`` (an extension, not the paper's method).

The paper's three rule bases are built-in specs ([`paper_spec`][afstik.fuzzy.spec.paper_spec]):

* ``"afstik"`` (Table 1, 49 rules): inputs ``(e_dot, e)``, 7 triangles each;
* ``"rrb-afstik"`` (Table 2, 16 rules): inputs ``(|e_dot|, |e|)``, 4 triangles
  on ``[0, r]``;
* ``"rrbsi-afstik"`` (Table 3, 7 rules): input ``d = |e| - |e_dot|``, formed
  from ``e`` and ``e_dot`` clipped to ``[-r, r]``, 7 triangles on ``[-r, r]``;

with the seven gain labels VVL..VVH centred evenly on the gain universe (1,
167.5, ..., 1000 for ``[1, 1000]``), the same label for Kp and Kd.

Example
-------
>>> import numpy as np
>>> sup = FuzzySupervisor("rrbsi-afstik")
>>> kp, kd = sup.gains(np.array([0.0, 0.1]), np.array([0.0, 0.0]))
>>> kp.round(1).tolist()
[500.5, 1000.0]
>>> inc = FuzzySupervisor("rrbsi-afstik", output="increment")   # K = 450 + dK
>>> float(inc.gains(np.array(0.0), np.array(0.0))[0])
950.5
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from afstik.errors import InputError
from afstik.fuzzy.inference import FuzzySystem
from afstik.fuzzy.membership import TriangularPartition
from afstik.fuzzy.rulebases import RULE_TABLES
from afstik.fuzzy.spec import SPEC_KD_MODES, SupervisorSpec, paper_spec

__all__ = ["FuzzySupervisor", "RULE_BASES", "KD_MODES"]

RULE_BASES = tuple(RULE_TABLES)
KD_MODES = SPEC_KD_MODES


class FuzzySupervisor:
    """Maps per-axis ``(e, e_dot)`` to gains ``(kp, kd)`` with a supervisor spec.

    Parameters
    ----------
    rule_base : SupervisorSpec or {"afstik", "rrb-afstik", "rrbsi-afstik"}
        A spec, or the name of one of the paper's rule bases (49, 16 or 7
        rules), built by [`paper_spec`][afstik.fuzzy.spec.paper_spec] with the
        keyword options below.
    **options
        Keyword options of [`paper_spec`][afstik.fuzzy.spec.paper_spec], only with
        a rule-base name:

        * ``input_range`` (float): half-width ``r`` of the input universe
          ``[-r, r]`` (task units);
        * ``kp_range``, ``kd_range`` ((float, float)): gain universes
          (1/s^2 and 1/s), each ``[min, max]``;
        * ``tnorm`` ({"product", "min"}): antecedent conjunction for the
          two-input bases;
        * ``kd_mode`` ({"paper", "critical"}): ``"paper"``, kd from its own
          centres; ``"critical"``, ``kd = 2 sqrt(kp)``;
        * ``output`` ({"absolute", "increment"}): ``"increment"`` gives
          ``K = K0 + dK`` on the nominal gains ``k0``;
        * ``k0`` ((float, float)): nominal ``(kp0, kd0)`` of increment mode
          (1/s^2, 1/s).
    """

    def __init__(self, rule_base: SupervisorSpec | str = "rrbsi-afstik", **options):
        spec = rule_base
        if isinstance(spec, SupervisorSpec):
            if options:
                raise InputError("options", sorted(options), "none with a SupervisorSpec")
        elif isinstance(spec, str):
            spec = paper_spec(spec, **options)
        else:
            raise InputError("rule_base", spec, "a SupervisorSpec or " + ", ".join(RULE_BASES))
        self.spec: SupervisorSpec = spec
        parts = tuple(TriangularPartition(i.peaks, i.labels) for i in spec.inputs)
        self.system = FuzzySystem(
            parts, spec.rule_array(), np.zeros(len(spec.output_labels)), spec.tnorm
        )
        self._centres = spec.gain_centres()

    @property
    def rule_base(self) -> str:
        """The spec's name (a paper rule base's name for the built-in specs)."""
        return self.spec.name

    @property
    def tnorm(self) -> str:
        return self.spec.tnorm

    @property
    def kd_mode(self) -> str:
        return self.spec.kd_mode

    @property
    def output(self) -> str:
        return self.spec.output

    @property
    def n_rules(self) -> int:
        return self.spec.n_rules

    def inputs(self, e: ArrayLike, e_dot: ArrayLike) -> tuple[np.ndarray, ...]:
        """The fuzzy inputs after clipping (what FLL/FIS engines are given)."""
        return tuple(i.value(e, e_dot) for i in self.spec.inputs)

    def gains(self, e: ArrayLike, e_dot: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Gains ``(kp, kd)`` for errors ``e`` and rates ``e_dot`` of any shape."""
        kp_c, kd_c = self._centres
        crit = self.spec.kd_mode == "critical"
        out = self.system.outputs(self.inputs(e, e_dot), (kp_c,) if crit else (kp_c, kd_c))
        kp = out[0]
        kd = 2.0 * np.sqrt(kp) if crit else out[1]
        return kp, kd

    def __repr__(self) -> str:
        s = self.spec
        return (
            f"FuzzySupervisor({s.name!r}, {s.n_rules} rules on "
            f"{', '.join(i.kind for i in s.inputs)}, tnorm={s.tnorm!r}, "
            f"kd_mode={s.kd_mode!r}, output={s.output!r})"
        )
