"""Many simulations in one call: sweeps over q0, gains, links, rule bases, paths.

A [`Scenario`][afstik.spec.run.RunSpec] (the run spec,
[`afstik.spec.run.RunSpec`][afstik.spec.run.RunSpec]) describes one run with plain values (what a
JSON file holds), for any robot ``afstik run`` takes (planar2, planar3, panda, ur5, a .urdf
file) and either plant. [`run_batch`][afstik.studies.batch.run_batch] validates every scenario,
groups the planar runs that share a compiled kernel (same joints, task axes, rule base and
input range) and runs each group in parallel over the CPU cores (numba ``prange``), returning
per-run metrics and status. Every other run (URDF robots: the compiled URDF step or MuJoCo
loop, ``inverse="qp"`` included; planar ``qp`` runs: the compiled constrained step of
`afstik.fast.planar_qp`, with actuator limits the readable loop, as URDF actuator limits)
is the same [`afstik.simulate`][afstik.sim.simulator.simulate] call as ``afstik run`` makes
for its spec, one run after another (their loops hold the GIL: threads do not help); ``client=`` or
``afstik batch --workers N`` spreads them over processes in chunks. A diverged or
unreachable run does not stop the others; `BatchResult.counts` counts each status. With
``timeseries=True`` every run is simulated one by one with
[`afstik.simulate`][afstik.sim.simulator.simulate] (fast backend when available) and its full
[`SimulationResult`][afstik.sim.result.SimulationResult] is kept.

[`expand`][afstik.studies.batch.expand] turns a sweep description into scenarios:

    {"base":   {"robot": "planar2", "method": "rrbsi-afstik", "duration": 10},
     "grid":   {"method": ["cik", "rrbsi-afstik"], "kp_range": [[1, 1000], [1, 500]]},
     "random": {"runs": 100, "seed": 0,
                "uniform": {"q0": [[-0.1, 2.7], [0.1, 3.0]]}},
     "runs":   [{"q0": [0.0, 2.8]}, ...]}

``grid`` is a Cartesian product over ``base``; ``random`` draws ``runs``
uniform samples per grid point; ``runs`` lists explicit overrides of
``base`` instead. Units: rad, m, s.

``qd_max``, ``qdd_max`` (a number or one per joint, rad/s and rad/s^2) and
``delay_steps`` (samples) put actuator limits and a measurement delay into the
plant ([`afstik.sim.actuators`][afstik.sim.actuators]); each run's document then carries
``actuators`` with its saturation counts per joint, and ``runs.csv`` the
columns ``qd_saturations_<joint>`` and ``qdd_saturations_<joint>``.

Under measurement noise (``uncertainty.noise_std``) a run's ``metrics`` are
those of the true tracking error, ``x_d`` against the plant's ``x_e`` without the
noise; its document carries the measured error's as ``measured_metrics`` (and
``runs.csv`` the columns ``measured_<metric>_<axis>``). Without noise the two are
the same.

Example
-------
>>> from afstik.studies.batch import Scenario, run_batch
>>> res = run_batch([Scenario(duration=0.5, q0=(0.0, 2.8 + 0.01 * i)) for i in range(4)])
>>> res.counts
{'ok': 4}
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from afstik.errors import AfstikError, InputError, check_choice
from afstik.fast.pack import path_code as _traj_code
from afstik.io import write_json, write_text
from afstik.kinematics import ROBOTS
from afstik.paths.planar import check_reachable
from afstik.sim.metrics import GAIN_METRIC_NAMES, METRIC_NAMES
from afstik.sim.result import off_path
from afstik.spec.build import BuiltRun, build_run
from afstik.spec.run import RunSpec

if TYPE_CHECKING:
    from afstik.progress import Progress

__all__ = ["Scenario", "BatchResult", "run_batch", "run_built", "expand", "STATUSES",
           "write_batch"]  # fmt: skip

#: Smallest chunk of compiled runs between two moves of a progress bar (runs).
BAR_CHUNK = 64

#: ``ok``; ``degraded`` (finished, but off the path after the transient,
#: [`afstik.sim.result.off_path`][afstik.sim.result.off_path]; tuning scores it like a divergence);
#: ``diverged`` (stopped early, metrics over the samples computed);
#: ``unreachable`` (the path leaves the plant's workspace; not simulated).
STATUSES = ("ok", "degraded", "diverged", "unreachable")


#: One run of a batch: the run spec (the same class as
#: [`afstik.spec.run.RunSpec`][afstik.spec.run.RunSpec]).
Scenario = RunSpec


def _build(s: Scenario) -> BuiltRun:
    """Check a batch scenario and build its run (any robot, as ``afstik run`` does)."""
    return build_run(s)


def _loop_of(b: BuiltRun, backend: str) -> str:
    """Where run ``b`` goes: ``"kernel"`` (the compiled batch kernel), ``"fast"`` (a compiled
    URDF step or MuJoCo loop, through simulate) or ``"python"``.

    The batch kernel takes the planar arms on the kinematic plant without
    joint limits or the constrained step; every other run goes through
    [`afstik.simulate`][afstik.sim.simulator.simulate] with the loop it resolves to
    (the compiled URDF step or MuJoCo loop when there is one). ``backend="fast"`` on a run
    that has no compiled form raises the same error as ``afstik run``.
    """
    from afstik.fast import AVAILABLE, choose_backend, unsupported_reason
    from afstik.fast.urdf_step import constrained

    planar = b.spec.robot in ROBOTS and b.dynamics is None and b.limits is None
    if (
        planar
        and not constrained(b.controller)  # the batch kernel has no QP: afstik.fast.planar_qp
        and backend != "python"
        and AVAILABLE
        and not unsupported_reason(b.controller, b.plant)
        and _traj_code(b.trajectory) is not None
    ):
        return "kernel"
    if b.dynamics is not None:  # the MuJoCo plant: its compiled loop where it has one
        from afstik.fast import mujoco_loop

        return mujoco_loop.choose_backend(backend, b.controller, b.plant, b.dynamics, b.limits)
    return choose_backend(backend, b.controller, b.plant, b.limits, plant_limits=b.plant_limited)


@dataclass
class BatchResult:
    """Per-run documents (`runs`), status counts and timing of one batch."""

    runs: list
    counts: dict
    elapsed_s: float
    robot_steps: int
    results: list | None = None
    #: How the runs were chunked (``None`` when the batch ran in one piece):
    #: ``chunks``, ``chunk_size``, ``reused``, ``computed``, ``engine``.
    chunks: dict | None = None

    @property
    def steps_per_s(self) -> float:
        """Simulated robot steps per second of wall time."""
        return self.robot_steps / self.elapsed_s if self.elapsed_s > 0 else float("nan")

    def summary(self) -> dict:
        """Counts, timing and, for chunked batches, the chunks (reused and computed)."""
        doc = {
            "runs": len(self.runs),
            "counts": self.counts,
            "elapsed_s": self.elapsed_s,
            "robot_steps": self.robot_steps,
            "robot_steps_per_s": self.steps_per_s,
        }
        if self.chunks is not None:
            doc["chunks"] = self.chunks
        return doc

    def metric(self, name: str, axis: str) -> np.ndarray:
        """One metric of every run as an array (nan for unreachable runs)."""
        return np.array([r["metrics"].get(name, {}).get(axis, np.nan) for r in self.runs])


def _doc(i, b: BuiltRun, status, reason, samples, metrics, backend, saturations=None,
         transient=2.0, measured=None) -> dict:  # fmt: skip
    """One run's document; ``saturations`` (2, n): velocity, acceleration counts per joint.

    ``metrics`` are those of the true error; ``measured`` (under measurement noise)
    those of the measured error, kept as ``measured_metrics``.
    """
    if status == "ok" and metrics:  # off the path after the transient: degraded, as simulate says
        reason = off_path(metrics, (samples - 1) * b.scenario.dt - transient)
        status = "degraded" if reason else status
    doc = {
        "index": i,
        "status": status,
        "reason": reason,
        "samples": samples,
        "backend": backend,
        "scenario": b.scenario.to_dict(),
        "metrics": metrics,
    }
    if measured is not None:
        doc["measured_metrics"] = measured
    if b.plant_limited and status != "unreachable":  # unreachable runs are not simulated
        names = [f"q{j + 1}" for j in range(b.q0.size)]
        if b.actuators is not None:  # a URDF robot's joint names, as afstik run reports them
            names = list(b.actuators.names)
        counts = np.zeros((2, b.q0.size), dtype=int) if saturations is None else saturations
        doc["actuators"] = {
            "delay_steps": b.delay_steps,
            "qd_saturations": dict(zip(names, map(int, counts[0]), strict=True)),
            "qdd_saturations": dict(zip(names, map(int, counts[1]), strict=True)),
        }
    return doc


def run_batch(
    scenarios: Iterable[Scenario | dict],
    *,
    timeseries: bool = False,
    transient: float = 2.0,
    settle_tol: float = 1e-3,
    backend: str = "auto",
    client: Any = None,
    checkpoint: str | Path | None = None,
    chunk_size: int | None = None,
    progress: Callable[[str], None] | None = None,
    bar: Progress | None = None,
) -> BatchResult:
    """Simulate every scenario; see the module docstring.

    Parameters
    ----------
    scenarios : iterable of Scenario or dict
    timeseries : bool
        Keep every run's full [`SimulationResult`][afstik.sim.result.SimulationResult] in
        ``results``.
    transient, settle_tol : float
        As in [`SimulationResult.metrics`][afstik.sim.result.SimulationResult.metrics] (s, and m or
        rad).
    backend : {"auto", "fast", "python"}
        ``"python"`` runs every scenario through the readable loop.
    client : dask.distributed.Client, optional
        Run the batch in chunks on this Dask cluster (see
        [`afstik.distributed`][afstik.distributed]); the runs come back in scenario order,
        with the same numbers as in-process.
    checkpoint : path, optional
        Folder for the chunk files (``checkpoint/chunks/``): each finished
        chunk is written there at once, and a rerun of the same batch into
        the same folder reuses them (``chunks["reused"]``).
    chunk_size : int, optional
        Runs per chunk (default:
        [`choose_chunk_size`][afstik.distributed.chunking.choose_chunk_size]).
    progress : callable, optional
        Called with a line of text as chunks finish.
    bar : afstik.progress.Progress, optional
        Counts the runs as they finish (chunked batches: as chunks finish).
        When it draws, the compiled groups of an in-process batch run in
        chunks of at least `BAR_CHUNK` runs so that it can move.

    Notes
    -----
    With any of ``client``, ``checkpoint``, ``chunk_size`` the batch runs in
    chunks (in-process without a client) and every run document goes through
    the chunk files' round trip, so the results do not depend on where the
    chunks ran; ``timeseries`` is then not available.

    Raises
    ------
    InputError
        Before anything runs, if a scenario is invalid.
    """
    from afstik.fast import BACKENDS

    check_choice("backend", backend, BACKENDS)
    if client is not None or checkpoint is not None or chunk_size is not None:
        if timeseries:
            raise InputError("timeseries", True, "False for a chunked or distributed batch")
        return _run_chunked(
            scenarios,
            transient,
            settle_tol,
            backend,
            client,
            checkpoint,
            chunk_size,
            progress,
            bar,
        )
    t_start = time.perf_counter()
    return run_built(_build_all(scenarios), timeseries=timeseries, transient=transient,
                     settle_tol=settle_tol, backend=backend, bar=bar, t_start=t_start)  # fmt: skip


def run_built(built: list[BuiltRun], *, timeseries: bool = False, transient: float = 2.0,
              settle_tol: float = 1e-3, backend: str = "auto", bar: Progress | None = None,
              t_start: float | None = None) -> BatchResult:  # fmt: skip
    """[`run_batch`][afstik.studies.batch.run_batch] in-process, of runs already built
    ([`build_run`][afstik.spec.build.build_run]; tuning builds its scenarios once and
    changes only the controller, [`with_controller`][afstik.spec.build.with_controller]).
    """
    t_start = time.perf_counter() if t_start is None else t_start
    loops = _loops(built, backend)
    docs, todo = _unreachable_docs(built)
    results: list | None = [None] * len(built) if timeseries else None
    if bar is not None:
        bar.set_total(len(built))
        bar.advance(len(built) - len(todo))
    kernel_runs = []
    for i in todo:
        b = built[i]
        if loops[i] == "kernel" and not timeseries:
            kernel_runs.append(i)
        else:
            loop = backend  # "auto" resolves again in simulate (the lean loop on MuJoCo)
            docs[i], res = _run_one(i, b, loop, transient, settle_tol)
            if results is not None:
                results[i] = res
            if bar is not None:
                bar.advance()
    if kernel_runs:
        _run_kernel_groups(built, kernel_runs, docs, transient, settle_tol, bar)
    counts: dict = {}
    steps = 0
    for d in docs:
        counts[d["status"]] = counts.get(d["status"], 0) + 1
        steps += d["samples"]
    return BatchResult(docs, counts, time.perf_counter() - t_start, steps, results)


def _build_all(scenarios) -> list[BuiltRun]:
    """Every scenario built (checked) before anything runs; errors name the run."""
    built = []
    for i, s in enumerate(scenarios):
        s = s if isinstance(s, Scenario) else Scenario.from_dict(s)
        try:
            built.append(_build(s))
        except InputError as exc:
            raise InputError(f"run {i}: {exc.field}", exc.value, exc.allowed) from None
    return built


def _loops(built: list[BuiltRun], backend: str) -> list[str]:
    """`_loop_of` of every run; errors name the run."""
    loops = []
    for i, b in enumerate(built):
        try:
            loops.append(_loop_of(b, backend))
        except InputError as exc:
            raise InputError(f"run {i}: {exc.field}", exc.value, exc.allowed) from None
    return loops


def _unreachable_docs(built: list[BuiltRun]) -> tuple[list, list[int]]:
    """Documents of the runs whose path leaves the plant's workspace, and the others' indices."""
    docs: list = [None] * len(built)
    # Planar arms: reachability once per distinct (plant lengths, task, path, samples).
    # A URDF robot's path starts at its tool (it depends on q0): checked for every run.
    reach: dict = {}
    todo = []
    for i, b in enumerate(built):
        measured = b.plant or b.kinematics  # the true robot (a URDF robot's tool offset)
        rkey: Any = i
        if b.spec.robot in ROBOTS:
            rkey = (tuple(b.plant.a), b.plant.task, repr(b.trajectory), b.n_samples, b.spec.dt)
        if rkey not in reach:
            t = np.arange(b.n_samples) * b.scenario.dt
            try:
                check_reachable(measured, b.trajectory, t)
                reach[rkey] = ""
            except AfstikError as exc:
                reach[rkey] = str(exc)
        if reach[rkey]:
            docs[i] = _doc(i, b, "unreachable", reach[rkey], 0, {}, None)
        else:
            todo.append(i)
    return docs, todo


def _run_kernel_groups(built, kernel_runs, docs, transient, settle_tol, bar) -> None:
    """The compiled runs, grouped by kernel shape; fills ``docs`` in place."""
    from afstik.fast.batch_kernel import run_group

    groups: dict = {}
    for i in kernel_runs:
        c = built[i].controller
        key = (c.model.n_joints, c.model.n_axes, 0 if c.inverse.name == "exact" else 1)
        groups.setdefault(key, []).append(i)
    for key, group in groups.items():
        size = len(group)
        if bar is not None and bar.drawing:
            size = max(BAR_CHUNK, -(-len(group) // 50))
        for start in range(0, len(group), size):
            idx = group[start : start + size]
            outcomes = run_group([built[i] for i in idx], key, transient, settle_tol)
            for i, (status, reason, samples, met, sat, meas) in zip(idx, outcomes, strict=True):
                docs[i] = _doc(i, built[i], status, reason, samples, met, "fast", sat, transient,
                               meas)  # fmt: skip
            if bar is not None:
                bar.advance(len(idx))


def _run_chunked(
    scenarios, transient, settle_tol, backend, client, checkpoint, chunk_size, progress, bar=None
):
    """run_batch in chunks through [`afstik.distributed`][afstik.distributed] (see run_batch)."""
    from afstik.distributed.chunking import choose_chunk_size, split
    from afstik.distributed.engine import run_chunks
    from afstik.distributed.store import ChunkStore, chunk_key

    t_start = time.perf_counter()
    dicts, steps = [], 0
    seen: dict = {}  # validate everything before anything runs, building each kind once
    for i, s in enumerate(scenarios):
        s = s if isinstance(s, Scenario) else Scenario.from_dict(s)
        d = s.to_dict()
        try:
            steps += _validate(s, d, seen, backend)
        except InputError as exc:
            raise InputError(f"run {i}: {exc.field}", exc.value, exc.allowed) from None
        dicts.append(d)
    if not dicts:
        return BatchResult([], {}, 0.0, 0, None, {"chunks": 0, "reused": 0, "computed": 0})
    size = chunk_size if chunk_size is not None else choose_chunk_size(steps / len(dicts))
    ranges = split(len(dicts), size)
    settings = {"transient": transient, "settle_tol": settle_tol, "backend": backend}
    inputs = [_chunk_input(a, dicts[a:b], settings) for a, b in ranges]
    keys = [chunk_key("batch", settings, dicts[a:b]) for a, b in ranges]
    store = ChunkStore(
        checkpoint,
        "batch",
        keys,
        {"runs": len(dicts), "chunk_size": size, "ranges": ranges, "settings": settings},
    )
    say = progress or (lambda msg: None)
    last = [0.0]
    if bar is not None:
        bar.set_total(len(dicts))

    def on_result(i, payload, reused):
        if bar is not None:
            bar.advance(ranges[i][1] - ranges[i][0])
        n = len(store.done())
        now = time.perf_counter()
        if len(keys) > 1 and (n == len(keys) or now - last[0] > 1.0):
            last[0] = now
            say(f"chunks: {n}/{len(keys)} finished ({store.reused} reused)")

    engine = "in-process" if client is None else f"dask {client.scheduler.address}"
    run = run_chunks(_batch_chunk, inputs, store=store, client=client, on_result=on_result,
                     name="afstik-batch")  # fmt: skip
    docs = [d for r in run.results for d in r["runs"]]
    counts: dict = {}
    for d in docs:
        d["scenario"] = dicts[d["index"]]
        counts[d["status"]] = counts.get(d["status"], 0) + 1
    info = {
        "chunks": len(keys),
        "chunk_size": size,
        "reused": run.reused,
        "computed": run.computed,
        "engine": engine,
    }
    total = sum(d["samples"] for d in docs)
    return BatchResult(docs, counts, time.perf_counter() - t_start, total, None, info)


def _validate(s: Scenario, d: dict, seen: dict, backend: str) -> int:
    """Check a scenario as `_build` would; return its sample count.

    Planar scenarios that differ only in ``q0``/``qd0`` (a random sweep of
    initial states) share one full build; the initial states are checked on
    their own. A URDF robot's start is checked against its joint limits and
    places its path: every URDF scenario is built.
    """
    key = repr({k: v for k, v in d.items() if k not in ("q0", "qd0")})
    if key not in seen or s.robot not in ROBOTS:
        b = _build(s)
        _loop_of(b, backend)
        seen[key] = (b.n_samples, b.controller.model.n_joints, s.q0 is None, s.qd0 is None)
        return b.n_samples
    n_samples, n, q0_default, qd0_default = seen[key]
    for name, v, default in (("q0", s.q0, q0_default), ("qd0", s.qd0, qd0_default)):
        if v is None and default:
            continue
        if v is None:  # the paper's q0, valid by construction
            _build(s)
            continue
        try:
            a = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            raise InputError(name, v, f"{n} finite numbers (rad or rad/s)") from None
        if a.shape != (n,) or not np.all(np.isfinite(a)):
            raise InputError(name, a.tolist(), f"{n} finite numbers (rad or rad/s)")
    return n_samples


def _chunk_input(start: int, dicts: list[dict], settings: dict) -> dict:
    """What a worker gets for the runs ``start ..`` (scenario dicts in short form)."""
    from afstik.distributed.wire import shorten

    return {"start": start, "scenarios": shorten(dicts), "settings": settings}


def _batch_chunk(inp: dict) -> dict:
    """One chunk of a batch (runs on a worker): its run documents, indexed globally."""
    from afstik.distributed.wire import lengthen

    res = run_batch(
        [Scenario.from_dict(d) for d in lengthen(inp["scenarios"])],
        transient=inp["settings"]["transient"],
        settle_tol=inp["settings"]["settle_tol"],
        backend=inp["settings"]["backend"],
    )
    for d in res.runs:
        d["index"] += inp["start"]
        # the client holds the scenarios already: not shipped back, not stored
        # in the chunk file (it puts them back in place, see _run_chunked)
        d["scenario"] = None
    return {"runs": res.runs, "robot_steps": res.robot_steps, "elapsed_s": res.elapsed_s}


def _run_one(i, b: BuiltRun, backend, transient, settle_tol):
    from afstik.sim.simulator import simulate

    # The same call as ``afstik run`` (BuiltRun.simulate_kwargs), with the batch's backend:
    # the plant (kinematic or MuJoCo), joint limits, actuators, delay and noise of the spec.
    kw = b.simulate_kwargs()
    kw.update(backend=backend, check_reach=False)
    res = simulate(b.controller, b.trajectory, b.q0, **kw)
    met = res.metrics(transient=transient, settle_tol=settle_tol)  # of the true error
    measured = None
    if res.e_true is not None:  # measurement noise: the measured error's beside them
        measured = res.measured_metrics(transient=transient, settle_tol=settle_tol)
    sat = None
    if b.actuators is not None:
        sat = np.stack([b.actuators.qd_saturations, b.actuators.qdd_saturations])
    doc = _doc(i, b, res.status, res.reason, res.n_samples, met, res.meta["backend"], sat,
               transient, measured)  # fmt: skip
    if res.torque:  # the MuJoCo plant's torque report: clips and peak |tau| per joint
        doc["torque"] = res.torque
    return doc, res


# -- sweep descriptions -----------------------------------------------------------
_SWEEP_KEYS = ("base", "grid", "random", "runs")


def expand(config: dict) -> list[Scenario]:
    """Scenarios of a sweep description (see the module docstring)."""
    if not isinstance(config, dict):
        raise InputError("config", type(config).__name__, "a JSON object")
    bad = sorted(set(config) - set(_SWEEP_KEYS))
    if bad:
        raise InputError("config", bad[0], "keys among " + ", ".join(_SWEEP_KEYS))
    base = Scenario.from_dict(config.get("base", {}))
    if "runs" in config:
        if not isinstance(config["runs"], list) or not config["runs"]:
            raise InputError("runs", config["runs"], "a non-empty list of objects")
        return [_override(base, r) for r in config["runs"]]
    grid = config.get("grid", {})
    if not isinstance(grid, dict) or any(not isinstance(v, list) or not v for v in grid.values()):
        raise InputError("grid", grid, "an object of non-empty lists")
    points = [dict(zip(grid, combo, strict=True)) for combo in itertools.product(*grid.values())]
    rnd = config.get("random")
    out = []
    rng = None
    if rnd is not None:
        if not isinstance(rnd, dict) or set(rnd) - {"runs", "seed", "uniform"}:
            raise InputError("random", rnd, "an object with runs, seed, uniform")
        n = rnd.get("runs", 1)
        if not isinstance(n, int) or isinstance(n, bool) or not 1 <= n <= 10_000_000:
            raise InputError("random.runs", n, "an integer from 1 to 10000000")
        seed = rnd.get("seed", 0)
        if not isinstance(seed, int) or isinstance(seed, bool):
            raise InputError("random.seed", seed, "an integer")
        rng = np.random.default_rng(seed)
        uniform = rnd.get("uniform", {})
        if not isinstance(uniform, dict):
            raise InputError("random.uniform", uniform, "an object of [low, high] pairs")
        bounds = {}
        for k, v in uniform.items():
            try:
                lo, hi = (np.asarray(x, dtype=float) for x in v)
            except (TypeError, ValueError):
                raise InputError(f"random.uniform.{k}", v, "[low, high]") from None
            if lo.shape != hi.shape or not np.all(np.isfinite(lo) & np.isfinite(hi) & (lo <= hi)):
                raise InputError(f"random.uniform.{k}", v, "finite [low, high] with low <= high")
            bounds[k] = (lo, hi)
    for p in points:
        s = _override(base, p)
        if rng is None:
            out.append(s)
            continue
        for _ in range(n):
            draw = {}
            for k, (lo, hi) in bounds.items():
                v = np.asarray(rng.uniform(lo, hi))  # a scalar bound draws a float
                draw[k] = float(v) if v.ndim == 0 else tuple(v.tolist())
            out.append(_override(s, draw))
    return out


def _override(s: Scenario, d) -> Scenario:
    if not isinstance(d, dict):
        raise InputError("run", d, "an object of scenario fields")
    merged = {**s.to_dict(), **d}
    return Scenario.from_dict(merged) if set(d) else replace(s)


# -- output -------------------------------------------------------------------------
def write_batch(result: BatchResult, out_dir, *, config: dict | None = None) -> Path:
    """Write ``summary.json``, ``runs.json``, ``runs.csv`` (and time series) atomically."""
    out = Path(out_dir)
    summary = result.summary()
    if config is not None:
        summary["config"] = config
    write_json(out / "runs.json", result.runs)
    axes_all = sorted({a for r in result.runs for a in r["metrics"].get("IAE", {})})
    varying = _varying_fields(result.runs)
    header = ["index", "status", "samples"] + varying
    header += [f"{m}_{a}" for m in METRIC_NAMES for a in axes_all]
    header += [f"{m}_{a}" for m in GAIN_METRIC_NAMES for a in axes_all]
    noisy = any("measured_metrics" in r for r in result.runs)
    if noisy:  # the measured error's metrics of the runs with measurement noise
        header += [f"measured_{m}_{a}" for m in METRIC_NAMES for a in axes_all]
    sat = [r.get("actuators", {}).get("qd_saturations", {}) for r in result.runs]
    joints = list(dict.fromkeys(j for counts in sat for j in counts))
    sat_cols = [(kind, j) for kind in ("qd_saturations", "qdd_saturations") for j in joints]
    header += [f"{kind}_{j}" for kind, j in sat_cols]
    lines = [",".join(header)]
    for r in result.runs:
        cells = [str(r["index"]), r["status"], str(r["samples"])]
        cells += [_cell(r["scenario"][k]) for k in varying]
        met = r["metrics"]
        nan = float("nan")
        cells += [f"{met.get(m, {}).get(a, nan):.10g}" for m in METRIC_NAMES for a in axes_all]
        cells += [f"{met.get(m, {}).get(a, nan):.10g}" for m in GAIN_METRIC_NAMES for a in axes_all]
        if noisy:
            mm = r.get("measured_metrics", met)  # without noise: the same error
            cells += [f"{mm.get(m, {}).get(a, nan):.10g}" for m in METRIC_NAMES for a in axes_all]
        act = r.get("actuators", {}) if r["status"] != "unreachable" else {}
        cells += [str(act.get(kind, {}).get(j, "")) for kind, j in sat_cols]
        lines.append(",".join(cells))
    write_text(out / "runs.csv", "\n".join(lines) + "\n")
    if result.results is not None:
        for i, res in enumerate(result.results):
            if res is not None:
                res.save(out / "runs" / f"{i:05d}")
    write_json(out / "summary.json", summary)
    return out


def _varying_fields(runs) -> list[str]:
    if not runs:
        return []
    keys = list(runs[0]["scenario"])
    return [k for k in keys if len({repr(r["scenario"][k]) for r in runs}) > 1]


def _cell(v) -> str:
    if isinstance(v, list | tuple):
        return '"' + " ".join(f"{x:.6g}" if isinstance(x, float) else str(x) for x in v) + '"'
    if isinstance(v, dict):
        return '"' + " ".join(f"{k}={x}" for k, x in v.items()) + '"'
    return f"{v:.10g}" if isinstance(v, float) else str(v)
