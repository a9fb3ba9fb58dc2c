"""[`make_peer`][afstik.peers.make.make_peer]: a peer controller by name."""

from __future__ import annotations

from afstik.errors import InputError, check_choice
from afstik.peers.base import DEFAULT_GAINS, PEERS, VelocityIK, require_peer
from afstik.peers.mink_ik import MinkIK
from afstik.peers.pink_ik import PinkIK
from afstik.scene.scene import Scene

__all__ = ["make_peer"]


def make_peer(name: str, model, scene: Scene | None = None, **gains) -> VelocityIK:
    """The peer ``name`` (`PEERS`) on ``model`` (a URDF robot's position task) with ``gains``
    (`DEFAULT_GAINS` keys: ``task_gain``, ``kp`` in 1/s^2, ``kd`` in 1/s; the others at
    their defaults). Needs the peer's library (the ``peers`` extra).

    With ``scene`` the peer keeps clear of its obstacles: mink with its
    ``CollisionAvoidanceLimit`` ([`MinkIK`][afstik.peers.mink_ik.MinkIK]), pink with a
    ``SelfCollisionBarrier`` ([`PinkIK`][afstik.peers.pink_ik.PinkIK])."""
    check_choice("peer", name, PEERS)
    bad = sorted(set(gains) - set(DEFAULT_GAINS))
    if bad:
        raise InputError(f"{name} gains", bad[0], ", ".join(DEFAULT_GAINS))
    require_peer(name)
    if scene is None:
        cls = PinkIK if name == "pink" else MinkIK
        return cls(model, **{**DEFAULT_GAINS, **gains})
    cls = PinkIK if name == "pink" else MinkIK
    return cls(model, scene=scene, **{**DEFAULT_GAINS, **gains})
