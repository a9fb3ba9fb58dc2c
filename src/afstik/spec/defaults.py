"""The defaults of a run, in one table that every layer reads.

The command line (``afstik run``), experiment files (``--config``), batch
scenarios ([`afstik.spec.run.RunSpec`][afstik.spec.run.RunSpec]),
[`afstik.make_controller`][afstik.controllers.make_controller] and the paper's fuzzy rule bases
([`afstik.fuzzy.spec.paper_spec`][afstik.fuzzy.spec.paper_spec]) take their defaults from
`DEFAULTS`, as python-control keeps its defaults in one dict. Keys are ``group.name``; units are SI:

============================  =================  ==============================
key                           default            meaning
============================  =================  ==============================
``run.robot``                 ``"planar2"``      robot name
``run.method``                ``"rrbsi-afstik"`` IK method
``run.dt``                    0.001              time step (s)
``run.phi``                   0.0                desired phi of pose tasks (rad)
``run.error_bound``           10.0               divergence bound on abs(e) (m or rad)
``run.backend``               ``"auto"``         compiled when possible
``inverse.name``              ``"dls"``          damped least squares
``inverse.dls_eps``           0.05               DLS threshold on sigma_min
``inverse.dls_lambda_max``    0.05               DLS largest damping
``cik.kp`` / ``cik.kd``       450.0 / 450.0      fixed CIK gains (1/s^2, 1/s)
``csosm.kp`` / ``csosm.kd``   450.0 / 200.0      CSOSM-AIK sliding surface gains
``csosm.ki`` / ``csosm.k1``   400.0 / 150.0      super-twisting gains
``fuzzy.tnorm``               ``"product"``      fuzzy conjunction
``fuzzy.kd_mode``             ``"paper"``        Kd from the rules
``fuzzy.kp_range``            (1.0, 1000.0)      Kp universe (1/s^2)
``fuzzy.kd_range``            (1.0, 1000.0)      Kd universe (1/s)
``fuzzy.input_range``         0.1                input half-width r (m or rad)
``fuzzy.output``              ``"absolute"``     K = dK (``increment``: K0 + dK)
``fuzzy.tau_in``              0.0                input low-pass time constant (s; 0: off)
``fuzzy.tau_gain``            0.0                gain low-pass time constant (s; 0: off)
``plant.kind``                ``"kinematic"``    exact integration of qdd
``actuators.delay_steps``     0                  measurement delay (samples)
``urdf.trajectory``           ``"figure-eight"`` path of URDF robots
``urdf.task``                 ``"position"``     task of URDF robots
``urdf.limits``               ``"enforce"``      joint-limit handling
``urdf.nullspace``            ``"none"``         secondary task
``urdf.orientation``          ``"fixed"``        orientation along planar paths
``urdf.orientation_error``    ``"exact"``        rate of the orientation error
============================  =================  ==============================

`TNORMS`, `KD_MODES`, `OUTPUT_MODES` and `MAX_SETS`
(the most fuzzy sets per input, also the compiled kernels' array size) are the
allowed values the fuzzy modules share.

Example
-------
>>> from afstik.spec.defaults import DEFAULTS, FUZZY_DEFAULTS
>>> DEFAULTS["run.dt"]
0.001
>>> FUZZY_DEFAULTS["kp_range"]
(1.0, 1000.0)
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Any

__all__ = [
    "DEFAULTS",
    "FUZZY_DEFAULTS",
    "TNORMS",
    "KD_MODES",
    "OUTPUT_MODES",
    "MAX_SETS",
    "group",
]

#: T-norms of the fuzzy conjunction.
TNORMS = ("product", "min")
#: ``paper``: Kd from the rules; ``critical``: kd = 2 sqrt(kp).
KD_MODES = ("paper", "critical")
#: ``absolute``: K is the defuzzified value; ``increment``: K = K0 + dK.
OUTPUT_MODES = ("absolute", "increment")
#: Most fuzzy sets per input (a spec's limit and the compiled kernels' array size).
MAX_SETS = 9

_TABLE: dict[str, Any] = {
    "run.robot": "planar2",
    "run.method": "rrbsi-afstik",
    "run.dt": 1e-3,
    "run.phi": 0.0,
    "run.error_bound": 10.0,
    "run.backend": "auto",
    "inverse.name": "dls",
    "inverse.dls_eps": 0.05,
    "inverse.dls_lambda_max": 0.05,
    "cik.kp": 450.0,
    "cik.kd": 450.0,
    "csosm.kp": 450.0,
    "csosm.kd": 200.0,
    "csosm.ki": 400.0,
    "csosm.k1": 150.0,
    "fuzzy.tnorm": "product",
    "fuzzy.kd_mode": "paper",
    "fuzzy.kp_range": (1.0, 1000.0),
    "fuzzy.kd_range": (1.0, 1000.0),
    "fuzzy.input_range": 0.1,
    "fuzzy.output": "absolute",
    "fuzzy.tau_in": 0.0,
    "fuzzy.tau_gain": 0.0,
    "plant.kind": "kinematic",
    "actuators.delay_steps": 0,
    "urdf.trajectory": "figure-eight",
    "urdf.task": "position",
    "urdf.limits": "enforce",
    "urdf.nullspace": "none",
    "urdf.orientation": "fixed",
    "urdf.orientation_error": "exact",
}

#: Every default, by ``group.name`` (read-only; see the module docstring).
DEFAULTS = MappingProxyType(_TABLE)


def group(name: str) -> dict[str, Any]:
    """The defaults of one group without its prefix, e.g. ``group("csosm")["ki"]``."""
    pre = name + "."
    return {k[len(pre) :]: v for k, v in _TABLE.items() if k.startswith(pre)}


#: The fuzzy options a supervisor spec replaces, with their defaults.
FUZZY_DEFAULTS = MappingProxyType(group("fuzzy"))
