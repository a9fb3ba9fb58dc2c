"""Peer IK libraries as afstik controllers: pink (Pinocchio) and mink (MuJoCo).

Each peer solves a velocity-level differential IK each period and a
joint-space computed-torque layer tracks the integrated reference
([`VelocityIK`][afstik.peers.base.VelocityIK]). As
[`Controller`][afstik.controllers.base.Controller]s they run in
[`afstik.simulate`][afstik.sim.simulator.simulate]'s readable loop on any plant, so
``afstik tune --method pink,mink`` tunes them on the same scenarios, budget and
optimizer as afstik's methods ([`afstik.tuning.peer_runs`][afstik.tuning.peer_runs]).
They need the ``peers`` extra: ``pip install ".[peers]"`` (pin-pink, mink, daqp).
"""

from afstik.peers.base import (
    DEFAULT_GAINS,
    PEERS,
    POSITION_COST,
    POSTURE_COST,
    SOLVER,
    VelocityIK,
)
from afstik.peers.make import make_peer

__all__ = ["DEFAULT_GAINS", "PEERS", "POSITION_COST", "POSTURE_COST", "SOLVER", "VelocityIK",
           "make_peer"]  # fmt: skip
