"""The tuning objective: one batch-kernel call over every training scenario.

For a candidate ``p`` (Scenario fields from `Space.decode`) and training
scenarios ``s = 1..S``, with ``J_s(p)`` the chosen metric summed over the
position axes x, y (x, y, z for a URDF robot; orientation rows are not scored; SI units):

    r_s(p) = min(J_s(p) / J_s(ref), PENALTY),    f(p) = A(r_1(p), ..., r_S(p))

with the aggregate ``A`` of ``--aggregate`` ([`aggregate`][afstik.tuning.objective.aggregate]):
``mean`` (``(1/S) sum_s r_s``), ``max`` (the worst scenario) or ``cvar:ALPHA`` (the
mean of the worst ``ceil(ALPHA S)`` scores, ``0 < ALPHA <= 1``: the
conditional value at risk; ``cvar:1`` is the mean, ``cvar:ALPHA`` with
``ALPHA S <= 1`` the max).

``J_s(ref)`` is the same metric of CIK with the paper's gains (Kp = Kd = 450)
on the scenario's *nominal twin*: the same path and start, without model
errors, noise, actuator limits or delay (untuned CIK diverges with a delay of
3 samples or more, so the scenario itself cannot always give the scale). The
references only weight the scenarios; they are the same for every method. On
``nominal`` scenarios ``f = 1`` means "as good as untuned CIK". A run that
diverges (``|e|`` beyond the error bound, or a non-finite state) or whose
metric is not finite scores `PENALTY` for that scenario instead of a
crash; the evaluation's status is ``diverged`` if any run diverged.

The metrics are those of the true tracking error: under measurement noise, ``x_d``
against the plant's ``x_e`` without the noise (a run document's ``metrics``; its
``measured_metrics`` are not scored), so gains that follow the noise gain nothing.

Metrics (``--objective``): ``iae`` (IAE, m s), ``itae`` (ITAE, m s^2) and
``rms`` (RMS of the position error after the transient, m: the root of the
sum over the axes of the squared per-axis RMS). Training runs use a transient
of `TRAIN_TRANSIENT` s. ``iae+clips`` (for the MuJoCo plant) adds a torque penalty
to each scenario's score,

    r_s(p) = min(IAE_s(p) / IAE_s(ref) + CLIP_WEIGHT c_s(p), PENALTY),

with ``c_s`` the share of (step, joint) torques that the plant clipped at its torque
limits (0 to 1; ``CLIP_WEIGHT = 10``: clipping every torque of the run weighs as
ten times the untuned error); on the kinematic plant ``c_s = 0``. The default
objective stays ``iae`` on either plant.

[`Objective`][afstik.tuning.objective.Objective] evaluates a generation's candidates one after
another in this process or, given a Dask ``client`` (``afstik tune --workers N`` or
``--scheduler ADDRESS``), as [`run_chunks`][afstik.distributed.engine.run_chunks] tasks of
consecutive candidates, one task per worker thread
([`evaluate_payload`][afstik.tuning.objective.evaluate_payload]); the values are the same either
way.

Example
-------
>>> from afstik.tuning.scenarios import scenario_set
>>> obj = Objective(scenario_set("train", "planar2", quick=True)[:1], "iae")
>>> round(obj.evaluate({"method": "cik", "kp": 450.0, "kd": 450.0}).value, 9)
1.0
"""

from __future__ import annotations

import hashlib
import math
import threading
from dataclasses import dataclass, fields, replace

import numpy as np

from afstik.controllers.inverse import INVERSES
from afstik.errors import InputError, check_choice
from afstik.spec.build import build_run, with_controller
from afstik.studies.batch import run_batch, run_built
from afstik.tuning.peer_runs import is_peer, peer_docs

__all__ = [
    "Objective",
    "Evaluation",
    "OBJECTIVES",
    "PENALTY",
    "TRAIN_TRANSIENT",
    "run_metrics",
    "evaluate_candidate",
    "evaluate_payload",
    "evaluate_runs",
    "score_docs",
    "nominal_twin",
    "position_axes",
    "aggregate",
    "check_aggregate",
    "AGGREGATES",
    "CLIP_OBJECTIVES",
    "CLIP_WEIGHT",
    "clip_share",
    "set_key",
    "built_runs",
]

#: ``--objective`` name -> batch metric.
OBJECTIVES = {"iae": "IAE", "rms": "rms_after_transient", "itae": "ITAE", "iae+clips": "IAE"}
#: Objectives that add the MuJoCo plant's torque clips (module docstring).
CLIP_OBJECTIVES = ("iae+clips",)
#: Weight of the clipped share of (step, joint) torques in ``iae+clips``.
CLIP_WEIGHT = 10.0
#: Score of one diverged (or non-finite) training run, relative to untuned CIK.
PENALTY = 1000.0
#: Transient (s) before the RMS of training runs starts.
TRAIN_TRANSIENT = 1.0
POSITION_AXES = ("x", "y")
#: The position axes of a URDF robot's task (orientation rows, if any, are not scored).
SPATIAL_AXES = ("x", "y", "z")
#: ``--aggregate`` forms (``cvar`` takes ``:ALPHA``).
AGGREGATES = ("mean", "max", "cvar:ALPHA")


def check_aggregate(text: str) -> str:
    """``text`` if it names an aggregate (``mean``, ``max``, ``cvar:ALPHA``); else InputError.

    >>> check_aggregate("cvar:0.2")
    'cvar:0.2'
    """
    t = str(text).strip()
    if t in ("mean", "max"):
        return t
    if t.startswith("cvar:"):
        try:
            alpha = float(t[5:])
        except ValueError:
            alpha = math.nan
        if 0.0 < alpha <= 1.0:
            return t
    raise InputError("aggregate", text, "mean, max or cvar:ALPHA with 0 < ALPHA <= 1")


def aggregate(scores, how: str = "mean") -> float:
    """The objective of per-scenario ``scores`` under ``how`` (module docstring).

    >>> aggregate([1.0, 2.0, 3.0, 10.0], "cvar:0.5"), aggregate([1.0, 3.0], "max")
    (6.5, 3.0)
    """
    a = np.sort(np.asarray(scores, dtype=float))[::-1]
    how = check_aggregate(how)
    if how == "mean":
        return float(np.mean(a))
    if how == "max":
        return float(a[0])
    k = max(1, math.ceil(float(how[5:]) * a.size - 1e-9))
    return float(np.mean(a[:k]))


@dataclass(frozen=True)
class Evaluation:
    """One objective evaluation: ``value``, ``status`` and per-scenario scores."""

    value: float
    status: str
    scores: tuple


def position_axes(doc: dict) -> tuple:
    """The position axes of a run document: x, y (planar arms) or x, y, z (URDF robots)."""
    iae = doc.get("metrics", {}).get("IAE", {})
    return SPATIAL_AXES if "z" in iae else POSITION_AXES


def run_metrics(doc: dict) -> dict:
    """IAE, ISE, ITAE summed over the position axes (x, y; x, y, z for a URDF robot) and the
    position RMS, of one batch run document (of its true error: ``metrics``)."""
    met = doc["metrics"]
    axes = position_axes(doc)
    out = {}
    for name in ("IAE", "ISE", "ITAE"):
        out[name] = float(sum(met.get(name, {}).get(a, math.nan) for a in axes))
    rms = met.get("rms_after_transient", {})
    out["rms_after_transient"] = float(math.sqrt(sum(rms.get(a, math.nan) ** 2 for a in axes)))
    return out


def clip_share(doc: dict) -> float:
    """The share (0 to 1) of (step, joint) torques the MuJoCo plant clipped in a run
    document (0 without a torque report: the kinematic plant)."""
    tq = doc.get("torque") or {}
    n = len(tq.get("torque_clips_per_joint", ()))
    if not n or not doc.get("samples"):
        return 0.0
    return float(tq["torque_clips"]) / (doc["samples"] * n)


def _score(doc: dict, metric: str) -> float:
    if doc["status"] != "ok":
        return math.inf
    v = run_metrics(doc)[metric]
    return v if math.isfinite(v) else math.inf


def evaluate_candidate(scenarios: list, params: dict, metric: str, ref: np.ndarray,
                       transient: float = TRAIN_TRANSIENT, how: str = "mean",
                       clips: bool = False, key: str | None = None) -> Evaluation:  # fmt: skip
    """Score ``params`` (Scenario fields, with ``method``) on ``scenarios`` in one batch call.

    With ``key`` (the set's [`set_key`][afstik.tuning.objective.set_key]) the scenarios'
    runs are built once ([`built_runs`][afstik.tuning.objective.built_runs]) and only the
    controller changes; the values are those of building every run again.
    """
    from afstik.tuning.spaces import scenario_fields

    if is_peer(params):  # pink, mink: the same scenarios' runs with the peer as controller
        docs = peer_docs([s.scenario for s in scenarios], params, transient)
        return score_docs(docs, metric, ref, how, clips)
    fields_ = scenario_fields(params)
    runs = [replace(s.scenario, **fields_) for s in scenarios]
    if key is None:
        return evaluate_runs(runs, metric, ref, transient, how, clips)
    built = [with_controller(b, r) for b, r in zip(built_runs(key, scenarios), runs, strict=True)]
    res = run_built(built, transient=transient)
    return score_docs(res.runs, metric, ref, how, clips)


#: Built training runs by (scenario set key, thread): see `built_runs`.
_BUILT: dict = {}
#: Most scenario sets kept built per process (the oldest is dropped first).
BUILT_SETS = 8


def set_key(scenarios: list, *extra) -> str:
    """The identity of a scenario set (and ``extra`` values): a digest of their exact values."""
    text = repr(([(s.name, s.scenario) for s in scenarios], extra))
    return hashlib.sha256(text.encode()).hexdigest()


def built_runs(key: str, scenarios: list) -> list:
    """The [`BuiltRun`][afstik.spec.build.BuiltRun] of every scenario of the set ``key``, built
    once per process and thread (in-process, and on each Dask worker thread).

    The MuJoCo models (payload and friction variants), paths, start postures, noise
    and limits are built here once; a candidate's runs change only the controller
    ([`with_controller`][afstik.spec.build.with_controller]). One list per thread, as the
    plants it holds carry a run's state.
    """
    k = (key, threading.get_ident())
    got = _BUILT.get(k)
    if got is None:
        got = [build_run(s.scenario) for s in scenarios]
        while len(_BUILT) >= BUILT_SETS:
            _BUILT.pop(next(iter(_BUILT)))
        _BUILT[k] = got
    return got


def evaluate_runs(runs: list, metric: str, ref: np.ndarray, transient: float = TRAIN_TRANSIENT,
                  how: str = "mean", clips: bool = False) -> Evaluation:  # fmt: skip
    """Score batch ``runs`` (one per scenario, each with its own settings) in one batch call;
    ``clips`` adds ``CLIP_WEIGHT`` times each run's `clip_share`."""
    return score_docs(run_batch(runs, transient=transient).runs, metric, ref, how, clips)


def score_docs(docs: list, metric: str, ref: np.ndarray, how: str = "mean",
               clips: bool = False) -> Evaluation:  # fmt: skip
    """The [`Evaluation`][afstik.tuning.objective.Evaluation] of batch run documents ``docs``
    (one per scenario, in the order of ``ref``): the module docstring's ``f``."""
    scores = []
    status = "ok"
    for d, r in zip(docs, ref, strict=True):
        j = _score(d, metric)
        if not math.isfinite(j):
            status = "diverged"
            scores.append(PENALTY)
        else:
            scores.append(min(j / r + (CLIP_WEIGHT * clip_share(d) if clips else 0.0), PENALTY))
    return Evaluation(aggregate(scores, how), status, tuple(scores))


def nominal_twin(s):
    """``s`` without model errors (and a URDF robot's tool offset), noise, actuator limits or
    delay (same path and start).

    On the MuJoCo plant also without payload, extra friction, torque noise and
    lowered torque limits (the plant's defaults: the URDF's friction and limits).
    """
    names = {f.name for f in fields(s)}
    nominal = (("qd_max", None), ("qdd_max", None), ("delay_steps", 0), ("payload", None),
               ("payload_com", None), ("friction_scale", None), ("torque_noise", None),
               ("torque_limits", None), ("tool_offset", None))  # fmt: skip
    plant = {k: v for k, v in nominal if k in names}
    return replace(s, uncertainty=None, **plant)


def evaluate_payload(inp: dict) -> dict:
    """[`evaluate_candidate`][afstik.tuning.objective.evaluate_candidate] for each of
    ``inp["params"]`` (a list), for a Dask task.

    Returns plain data, ``{"evaluations": [{"value", "status", "scores"}, ...]}``
    in the order of the candidates. Each candidate is its own
    [`run_batch`][afstik.studies.batch.run_batch] call, exactly as in-process, so the values
    do not depend on how the candidates were grouped into tasks.
    """
    ref = np.asarray(inp["ref"])
    out = []
    for params in inp["params"]:
        ev = evaluate_candidate(inp["scenarios"], params, inp["metric"], ref,
                                how=inp.get("aggregate", "mean"), clips=inp.get("clips", False),
                                key=inp.get("key"))  # fmt: skip
        out.append({"value": ev.value, "status": ev.status, "scores": list(ev.scores)})
    return {"evaluations": out}


def run_fields(inverse: str | None = None, nullspace: str | None = None) -> dict:
    """The RunSpec fields a tune sets in every one of its runs: ``inverse`` (None: the
    scenario's own) and ``nullspace`` (None or ``"none"``: none added).

    >>> run_fields("dls", "centring")
    {'inverse': 'dls', 'nullspace': 'centring'}
    >>> run_fields(None, "none")
    {}
    """
    from afstik.controllers.nullspace import SECONDARY

    out = {}
    if inverse is not None:
        out["inverse"] = check_choice("inverse", inverse, INVERSES)
    if nullspace is not None and check_choice("nullspace", nullspace, SECONDARY) != "none":
        out["nullspace"] = nullspace
    return out


class Objective:
    """``f(p)`` of the module docstring over ``scenarios`` (a list of TunedScenario).

    ``inverse`` (``"dls"``, ``"exact"``, ``"qp"``) replaces the scenarios' own
    inverse in every training run and reference run (``afstik tune --inverse``), and
    ``nullspace`` (``"centring"``, ``"limits"``; a URDF robot's) adds that null-space
    task to each of them (``afstik tune --nullspace``).
    A run that ends ``degraded`` scores `PENALTY`, as a divergence does.
    """

    def __init__(self, scenarios: list, objective: str = "iae", client=None,
                 aggregate: str = "mean", inverse: str | None = None,
                 nullspace: str | None = None):  # fmt: skip
        self.name = check_choice("objective", objective, OBJECTIVES)
        self.aggregate = check_aggregate(aggregate)
        self.metric = OBJECTIVES[objective]
        self.clips = objective in CLIP_OBJECTIVES
        self.scenarios = list(scenarios)
        fields = run_fields(inverse, nullspace)
        if fields:  # every run, the references' too ("qp": compiled)
            self.scenarios = [replace(s, scenario=replace(s.scenario, **fields))
                              for s in self.scenarios]  # fmt: skip
        self.client = client
        self.key = set_key(self.scenarios)
        self.ref = _reference(self.scenarios, self.metric, self.key)

    def evaluate(self, params: dict) -> Evaluation:
        """One evaluation: one batch of the set's runs, built once
        ([`built_runs`][afstik.tuning.objective.built_runs])."""
        return evaluate_candidate(self.scenarios, params, self.metric, self.ref,
                                  how=self.aggregate, clips=self.clips, key=self.key)  # fmt: skip

    def evaluate_many(self, candidates: list) -> list:
        """Evaluations of ``candidates`` (in order): here, or on Dask.

        On Dask the candidates go out in as many tasks as the cluster has
        worker threads (at most one per candidate), consecutive candidates
        together: one evaluation (~30 ms for the default training set) is
        not much more than a task's own overhead (~10 ms,
        ``benchmarks/distributed_bench.py``), and more tasks than threads only
        queue. The values are the same however they are grouped.
        """
        if self.client is None or not candidates:
            return [self.evaluate(c) for c in candidates]
        from afstik.distributed import ChunkStore, run_chunks, split

        tasks = min(len(candidates), max(1, sum(self.client.nthreads().values())))
        size = -(-len(candidates) // tasks)
        inputs = [{"scenarios": self.scenarios, "params": candidates[a:b], "metric": self.metric,
                   "ref": self.ref.tolist(), "aggregate": self.aggregate, "clips": self.clips,
                   "key": self.key}
                  for a, b in split(len(candidates), size)]  # fmt: skip
        store = ChunkStore(None, "tune", [f"candidates-{i:03d}" for i in range(len(inputs))])
        res = run_chunks(evaluate_payload, inputs, store=store, client=self.client,
                         name="afstik-tune")  # fmt: skip
        return [Evaluation(r["value"], r["status"], tuple(r["scores"]))
                for chunk in res.results for r in chunk["evaluations"]]  # fmt: skip


#: The references of `Objective` by (scenario set key, metric), computed once per process.
_REFS: dict = {}


def _reference(scenarios: list, metric: str, key: str) -> np.ndarray:
    """``J_s(ref)`` of every scenario (CIK with the paper's gains on its nominal twin), once
    per set and metric in a process (the arms of a seed share it, on a Dask worker too)."""
    got = _REFS.get((key, metric))
    if got is None:
        twins = [replace(s, scenario=nominal_twin(s.scenario)) for s in scenarios]
        ref = evaluate_candidate(twins, {"method": "cik", "kp": 450.0, "kd": 450.0}, metric,
                                 np.ones(len(scenarios)))  # fmt: skip
        r = np.asarray(ref.scores, dtype=float)
        # A reference that still diverged (scored PENALTY) or is 0 falls back to 1 (SI units).
        got = np.where((r > 0) & (r < PENALTY), r, 1.0)
        while len(_REFS) >= BUILT_SETS:
            _REFS.pop(next(iter(_REFS)))
        _REFS[(key, metric)] = got
    return got.copy()
