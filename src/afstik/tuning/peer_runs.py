"""The peers (pink, mink) in ``afstik tune``: their search space's settings run as batch runs do.

A peer arm's settings are ``{"method": "pink" | "mink", "task_gain", "kp", "kd"}``
([`space_for`][afstik.tuning.spaces.space_for]). A peer run is the scenario's own
[`build_run`][afstik.spec.build.build_run] (the same plant, payload, friction, torque
noise and limits, delay, joint limits, path, start and duration as every method's run)
with the controller replaced by the peer ([`make_peer`][afstik.peers.make.make_peer]), simulated
by [`afstik.simulate`][afstik.sim.simulator.simulate] on `BACKEND` (the peers' QP is
Python: on the MuJoCo plant the lean loop of [`afstik.fast.lean_loop`][afstik.fast.lean_loop],
which gives the readable loop's values, elsewhere the readable loop), and scored from the
same run document as
[`run_batch`][afstik.studies.batch.run_batch] writes: the objective, the held-out rows and
the references (untuned CIK) are those of every other arm. ``--inverse`` does not apply
to a peer (its QP is its own inverse).

A peer's step costs more than afstik's compiled loop: about 0.24 ms (pink) and 0.40 ms
(mink) for its ``step`` alone, the QP and the peer's wrapper, on the Panda
(``benchmarks/peer_loop.py``); the lean loop adds 7-15 % around it and MuJoCo's and
Pinocchio's calls (the readable loop 24-50 %). One evaluation of the 14-run Panda MuJoCo
training set takes about 16 s (pink) and 25 s (mink) of CPU (21 s and 29 s on the readable
loop), where afstik's methods take tens of milliseconds (``docs/dynamics.md``,
``docs/performance.md``).

Example
-------
>>> is_peer({"method": "pink", "task_gain": 1.0}), is_peer({"method": "cik"})
(True, False)
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from afstik.errors import InputError
from afstik.peers.base import DEFAULT_GAINS, PEERS, require_peer
from afstik.peers.make import make_peer
from afstik.spec.build import build_run
from afstik.studies.batch import _run_one, _unreachable_docs

__all__ = ["is_peer", "peer_docs", "check_peer_target", "load_best", "gains_of", "BACKEND"]

#: The ``simulate`` backend of peer runs: ``"auto"`` resolves to ``"lean"`` on the MuJoCo plant
#: and ``"python"`` (the readable loop) on the kinematic plant; both give the same values.
BACKEND = "auto"


def is_peer(params: dict) -> bool:
    """Whether tuned settings belong to a peer arm (their ``method`` is pink or mink)."""
    return params.get("method") in PEERS


def gains_of(params: dict) -> dict:
    """The peer's gains of ``params`` (`DEFAULT_GAINS` keys; missing ones at their default)."""
    return {k: float(params.get(k, v)) for k, v in DEFAULT_GAINS.items()}


def peer_docs(runs: list, params: dict, transient: float = 2.0, settle_tol: float = 1e-3) -> list:
    """Run documents of the peer ``params`` on every scenario (RunSpec) of ``runs``, in order.

    Each is the batch's document of the scenario's run with the peer as the
    controller (on `BACKEND`); a path that leaves the workspace gives
    the batch's ``unreachable`` document.
    """
    docs = []
    for i, spec in enumerate(runs):
        b = build_run(spec)
        (doc,), todo = _unreachable_docs([b])
        if todo:
            peer = make_peer(params["method"], b.kinematics, **gains_of(params))
            doc, _ = _run_one(0, replace(b, controller=peer), BACKEND, transient, settle_tol)
        doc["index"] = i
        doc["peer"] = {"method": params["method"], **gains_of(params)}
        docs.append(doc)
    return docs


def check_peer_target(labels, robot: str, task: str | None) -> None:
    """Peers need a URDF robot's position task and their library (one-line errors)."""
    peers = [m for m in labels if m in PEERS]
    if not peers:
        return
    if robot in ("planar2", "planar3"):
        raise InputError("--method", ",".join(peers),
                         "afstik's methods with a planar arm (pink and mink: panda, ur5, "
                         "PATH.urdf)")  # fmt: skip
    if (task or "position") != "position":
        raise InputError("--task", task, "position with pink or mink (they track a point)")
    for p in peers:
        require_peer(p)


def load_best(path) -> dict:
    """A peer's tuned settings from its ``best_<peer>.toml`` (written by ``afstik tune``).

    Returns ``{"method", "task_gain", "kp", "kd"}`` plus ``robot``, ``task``,
    ``plant`` when the file has them.
    """
    import tomllib

    p = Path(path)
    try:
        doc = tomllib.loads(p.read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise InputError("best file", str(path), f"a readable best_<peer>.toml ({exc})") from None
    if doc.get("method") not in PEERS:
        raise InputError(f"{path}: method", doc.get("method"), " or ".join(PEERS))
    out = {"method": doc["method"]}
    for k in DEFAULT_GAINS:
        key = k.replace("_", "-")
        if key not in doc:
            raise InputError(f"{path}: {key}", None, "a positive number")
        out[k] = float(doc[key])
    out.update({k: doc[k] for k in ("robot", "task", "plant") if k in doc})
    return out
