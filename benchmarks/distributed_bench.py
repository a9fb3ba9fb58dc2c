"""Distributed throughput: runs per second in-process and on a LocalCluster, per-task overhead.

    python benchmarks/distributed_bench.py            # ~3 min on 2 cores
    python benchmarks/distributed_bench.py --quick    # a sweep of 2 chunks, not 4

Writes benchmarks/results/distributed.md and distributed.json. Measures, on
this machine, for one sweep of planar2 rrbsi-afstik runs (random q0) of four
chunks at the size ``afstik.distributed.choose_chunk_size`` picks:

* runs/s in-process: plain ``run_batch`` and the chunked path
  (``run_batch(checkpoint=...)``: chunk files, manifest, assembly);
* runs/s on a LocalCluster with 1 and 2 worker processes (1 thread and
  cores / workers numba threads each);
* the per-task overhead (:func:`round_trip`): one chunk at a time through
  Dask, round trip minus the chunk's compute time on the worker, for 1 run,
  300 runs, the chosen size and twice that;
* whole studies on Dask against the same study in-process, in CPU and wall
  seconds per task (:func:`overhead_on`);
* one generation of ``afstik tune`` in-process and on each cluster, and the
  per-task overhead of the tuner's tasks (:func:`tune_round_trips`);
* the scheduler's task rate for trivial tasks (what limits a large cluster).

Timings are of this machine at the time of the run; the lead regenerates
them on a quiet machine. Nothing here is asserted in the tests.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "src"))

from afstik.distributed import chunking, open_engine  # noqa: E402
from afstik.studies.batch import _chunk_input, expand, run_batch, write_batch  # noqa: E402


def sweep(runs: int, duration: float) -> list:
    return expand(
        {
            "base": {"duration": duration},
            "random": {"runs": runs, "seed": 1, "uniform": {"q0": [[-0.1, 2.7], [0.1, 3.0]]}},
        }
    )


def _inc(x):
    return x + 1


def timed(fn):
    t = time.perf_counter()
    out = fn()
    return time.perf_counter() - t, out


def _cpu() -> float:
    """CPU seconds (user + system, all threads) of the calling process."""
    t = os.times()
    return t.user + t.system


def _pid_cpu() -> tuple[int, float]:
    return os.getpid(), _cpu()


def cluster_cpu(client) -> float:
    """CPU seconds used so far by this client process, the scheduler and every worker.

    Each process counts once: a LocalCluster runs its scheduler inside the
    client's process, so the two report the same CPU seconds.
    """
    procs = dict([_pid_cpu(), client.run_on_scheduler(_pid_cpu), *client.run(_pid_cpu).values()])
    return sum(procs.values())


def idle_cpu_per_s(client, seconds: float = 5.0) -> float:
    """CPU seconds per second that client, scheduler and worker use while nothing runs."""
    c0 = cluster_cpu(client)
    time.sleep(seconds)
    return (cluster_cpu(client) - c0) / seconds


def _overhead_once(client, sc, size: int, tmp: Path, idle: float) -> dict:
    t = time.process_time()
    run_batch(sc, chunk_size=size, checkpoint=tmp / "cpu-ref")
    cpu_here = time.process_time() - t
    c0, here0 = cluster_cpu(client), _cpu()
    res_wall, res = timed(lambda: run_batch(sc, client=client, chunk_size=size, checkpoint=tmp))
    cpu_dask, cpu_client = cluster_cpu(client) - c0, _cpu() - here0
    comp = 0.0
    for f in sorted((tmp / "chunks").glob("chunk-*.json")):
        comp += json.loads(f.read_text())["payload"]["elapsed_s"]
    n = res.chunks["chunks"]
    over_cpu = (cpu_dask - idle * res_wall - cpu_here) / n
    return {
        "tasks": n,
        "runs_per_task": size,
        "cpu_in_process_s": cpu_here,
        "cpu_on_dask_s": cpu_dask,
        "client_cpu_per_run_s": cpu_client / len(sc),
        "overhead_cpu_per_task_s": over_cpu,
        "overhead_cpu_fraction": over_cpu * n / cpu_dask,
        "wall_s": res_wall,
        "compute_wall_s": comp,
        "overhead_per_task_s": (res_wall - comp) / n,
        "overhead_fraction": (res_wall - comp) / res_wall,
    }


def overhead_on(client, sc, size: int, tmp: Path, idle: float, repeats: int = 3) -> dict:
    """What a Dask task costs on top of its chunk, on a 1-worker cluster.

    * CPU: (CPU of client + scheduler + worker for the study on Dask) minus
      (CPU of the same chunked study in-process, chunk files included) minus
      (the cluster's idle CPU over the same wall time), per task. CPU
      seconds do not grow when other processes share the cores, so this is
      the figure the chunk size is chosen from.
    * wall: (wall time - the chunks' own compute wall time measured on the
      worker) per task; inflated on a loaded machine.

    The in-process and the Dask study alternate ``repeats`` times (each into a
    fresh folder, so nothing is reused); every figure is the median over the
    repeats, since one pair of CPU readings on a shared machine varies by
    ~10 %. ``repeats_overhead_cpu_fraction`` lists them all.
    """
    reps = [_overhead_once(client, sc, size, tmp / f"rep{k}", idle) for k in range(repeats)]
    out = {key: float(np.median([r[key] for r in reps])) for key in reps[0]}
    out["tasks"], out["runs_per_task"] = reps[0]["tasks"], size
    out["repeats_overhead_cpu_fraction"] = [r["overhead_cpu_fraction"] for r in reps]
    return out


def _timed_chunk(inp: dict) -> dict:
    """The batch's chunk function, with its own wall and CPU time (on the worker)."""
    from afstik.studies.batch import _batch_chunk

    t, c = time.perf_counter(), time.thread_time()
    out = _batch_chunk(inp)
    out["task_s"], out["task_cpu_s"] = time.perf_counter() - t, time.thread_time() - c
    return out


def round_trip(client, sc, size: int, repeats: int = 5) -> dict:
    """One chunk at a time through Dask, as ``run_chunks`` sends it: the per-task overhead.

    For each of ``repeats`` submissions of the same chunk (``size`` runs, one
    task in flight, so nothing overlaps): round trip = submit to result on the
    client (the version check, shipping the chunk's scenarios, scheduling,
    shipping the run documents back), compute = the chunk function's own wall
    time on the worker, overhead = round trip - compute. Medians. The compute
    time is also compared with the same chunk run in this process (median of
    ``repeats``), which is where a worker's own slowdowns (its profiler, its
    event loop) would show.
    """
    settings = {"transient": 2.0, "settle_tol": 1e-3, "backend": "auto"}
    inp = _chunk_input(0, [s.to_dict() for s in sc[:size]], settings)
    row = {"runs_per_task": size, **_trips(client, _timed_chunk, inp, repeats)}
    row["compute_in_process_s"] = float(np.median([_timed_chunk(inp)["task_s"]
                                                   for _ in range(repeats)]))  # fmt: skip
    return row


def _trips(client, func, inp, repeats: int) -> dict:
    """``func(inp)`` submitted ``repeats`` times, one at a time, as ``run_chunks`` sends it.

    ``func`` reports its own wall time as ``task_s``. Medians of the round trip,
    of that compute time and of their difference (the overhead).
    """
    import afstik
    from afstik.distributed.versions import call_checked
    from afstik.distributed.wire import pack, unpack

    trips, comps = [], []
    for _ in range(repeats):
        t = time.perf_counter()
        fut = client.submit(call_checked, func, afstik.__version__, pack(inp), pure=False)
        res = unpack(fut.result())
        trips.append(time.perf_counter() - t)
        comps.append(res["task_s"])
    trip = float(np.median(trips))
    over = float(np.median(np.subtract(trips, comps)))
    return {
        "round_trip_s": trip,
        "compute_on_worker_s": float(np.median(comps)),
        "overhead_per_task_s": over,
        "overhead_fraction": over / trip,
        "repeats_overhead_s": [a - b for a, b in zip(trips, comps, strict=True)],
    }


def _timed_tune(inp: dict) -> dict:
    """The tuner's task function, with its own wall time (on the worker)."""
    from afstik.tuning.objective import evaluate_payload

    t = time.perf_counter()
    out = evaluate_payload(inp)
    out["task_s"] = time.perf_counter() - t
    return out


def tune_setup():
    """One generation of ``afstik tune``: 10 CIK candidates, planar2's default training set."""
    from afstik.tuning.scenarios import scenario_set

    rng = np.random.default_rng(0)
    cands = [{"method": "cik", "kp": float(kp), "kd": float(kd)}
             for kp, kd in 10 ** rng.uniform([2, 1], [3.5, 2.5], size=(10, 2))]  # fmt: skip
    return cands, scenario_set("train", "planar2", seed=0)


def tune_wall(client, cands, train, repeats: int = 5) -> float:
    """Median wall time (s) of ``Objective.evaluate_many`` of the generation (here or on Dask)."""
    from afstik.tuning.objective import Objective

    obj = Objective(train, "iae", client)
    obj.evaluate_many(cands[:2])  # warm
    walls = []
    for _ in range(repeats):
        t = time.perf_counter()
        obj.evaluate_many(cands)
        walls.append(time.perf_counter() - t)
    return float(np.median(walls))


def tune_round_trips(client, cands, train, repeats: int = 5) -> list:
    """Per-task overhead of the tuner's tasks: the whole generation as one task, and half of it.

    What 1 and 2 worker threads get (``Objective.evaluate_many`` sends one task
    per thread). Round trip, the task's compute time on the worker, overhead =
    their difference; medians of ``repeats``.
    """
    from afstik.tuning.objective import Objective

    obj = Objective(train, "iae")
    rows = []
    for k in (len(cands), len(cands) // 2):
        inp = {"scenarios": train, "params": cands[:k], "metric": obj.metric,
               "ref": obj.ref.tolist()}  # fmt: skip
        rows.append({"candidates_per_task": k, **_trips(client, _timed_tune, inp, repeats)})
    return rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="a sweep of 2 chunks instead of 4")
    args = ap.parse_args()
    duration = 2.0
    steps = int(round(duration / 1e-3)) + 1
    size = chunking.choose_chunk_size(steps)
    n_runs = (2 if args.quick else 4) * size
    sc = sweep(n_runs, duration)
    out: dict = {
        "machine": {
            "cpus": os.cpu_count(),
            "python": platform.python_version(),
            "platform": platform.platform(),
            "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
            "load_average": ", ".join(f"{v:.1f}" for v in os.getloadavg()),
        },
        "sweep": {"runs": n_runs, "duration_s": duration, "steps_per_run": steps},
        "chunk_size": size,
        "constants": {n: getattr(chunking, n) for n in chunking.__all__ if n.isupper()},
        "predicted_overhead_fraction": chunking.overhead_seconds(size)
        / (chunking.overhead_seconds(size) + chunking.chunk_seconds(size, steps)),
    }
    run_batch(sc[:20])  # load the compiled kernels
    tmp = Path(tempfile.mkdtemp(prefix="afstik-bench-"))
    rows = []
    wall, res = timed(lambda: run_batch(sc))
    rows.append(("in-process, one run_batch call", wall, res))
    ref = tmp / "ref"
    t = time.process_time()
    write_batch(res, ref)
    out["write_batch_cpu_per_run_s"] = (time.process_time() - t) / n_runs
    out["runs_json_bytes_per_run"] = (ref / "runs.json").stat().st_size / n_runs
    wall, res = timed(lambda: run_batch(sc, checkpoint=tmp / "inproc"))
    rows.append((f"in-process, chunked ({size} runs/chunk, chunk files)", wall, res))
    per_run = wall / n_runs
    tune = tune_setup()
    out["tune"] = {"candidates": len(tune[0]), "scenarios": len(tune[1]), "round_trip": [],
                   "wall": {"in-process": tune_wall(None, *tune)}}  # fmt: skip
    for w in (1, 2):
        with open_engine(workers=w) as eng:
            run_batch(sc[: 2 * w], client=eng.client, chunk_size=1)  # warm the workers
            folder = tmp / f"lc{w}"
            wall, res = timed(lambda: run_batch(sc, client=eng.client, checkpoint=folder))  # noqa: B023
            write_batch(res, tmp / f"lc{w}")
            same = (tmp / f"lc{w}" / "runs.csv").read_bytes() == (ref / "runs.csv").read_bytes()
            rows.append((f"LocalCluster, {w} worker{'s' * (w > 1)} (runs.csv identical: {same})",
                         wall, res))  # fmt: skip
            out["tune"]["wall"][f"LocalCluster, {w} worker{'s' * (w > 1)}"] = tune_wall(
                eng.client, *tune
            )
            if w == 1:
                out["tune"]["round_trip"] = tune_round_trips(eng.client, *tune)
                sizes = sorted({1, 300, size, 2 * size})
                out["round_trip"] = [round_trip(eng.client, sc, k) for k in sizes]
                tiny = sweep(300, 0.001)
                idle = out["idle_cpu_per_s"] = idle_cpu_per_s(eng.client)
                out["overhead_tiny"] = overhead_on(eng.client, tiny, 1, tmp / "tiny", idle)
                out["overhead_chosen"] = overhead_on(eng.client, sc, size, tmp / "chosen", idle)
                # the scheduler's rate for trivial tasks
                n = 2000
                t = time.perf_counter()
                futs = eng.client.map(_inc, range(n), pure=False)
                eng.client.gather(futs)
                out["scheduler_tasks_per_s"] = n / (time.perf_counter() - t)
                del futs
    out["throughput"] = [
        {"case": name, "wall_s": wall, "runs_per_s": n_runs / wall,
         "robot_steps_per_s": r.robot_steps / wall} for name, wall, r in rows
    ]  # fmt: skip
    out["in_process_s_per_run"] = per_run
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / "distributed.json").write_text(json.dumps(out, indent=2) + "\n")
    md = render(out)
    (HERE / "results" / "distributed.md").write_text(md)
    print(md)


def _trip_row(first, o: dict, extra: str = "") -> str:
    return (
        f"| {first} | {1e3 * o['round_trip_s']:.1f} ms | {1e3 * o['compute_on_worker_s']:.1f} ms "
        f"| {1e3 * o['overhead_per_task_s']:.1f} ms | {100 * o['overhead_fraction']:.1f} % |{extra}"
    )


def render(out: dict) -> str:
    sw = out["sweep"]
    lines = [
        f"From `python benchmarks/distributed_bench.py`, {out['machine']['date']}, "
        f"{out['machine']['cpus']} CPUs, Python {out['machine']['python']}; load average at "
        f"the start {out['machine']['load_average']}.",
        "",
        f"Sweep: {sw['runs']} planar2 rrbsi-afstik runs of {sw['duration_s']:g} s "
        f"({sw['steps_per_run']} steps each), random q0; chunk size "
        f"{out['chunk_size']} runs (choose_chunk_size, predicted overhead "
        f"{100 * out['predicted_overhead_fraction']:.1f} %).",
        "",
        "| case | wall | runs/s | robot-steps/s |",
        "|---|---|---|---|",
    ]
    for r in out["throughput"]:
        lines.append(
            f"| {r['case']} | {r['wall_s']:.2f} s | {r['runs_per_s']:,.0f} | "
            f"{r['robot_steps_per_s']:.3g} |"
        )
    lines += ["", "**Per-task overhead** on a 1-worker LocalCluster: one chunk at a time, as "
              "`run_chunks` sends it (packed), 5 times each. Round trip: submit to result on "
              "the client; compute: the chunk function's own time on the worker; overhead = "
              "round trip - compute; medians. The last column is the same chunk's compute "
              "time in this process.",
              "", "| runs/task | round trip | compute on worker | overhead | overhead fraction "
              "| compute in-process |", "|---|---|---|---|---|---|"]  # fmt: skip
    for o in out["round_trip"]:
        here = f" {1e3 * o['compute_in_process_s']:.1f} ms |"
        lines.append(_trip_row(o["runs_per_task"], o, here))
    tu = out["tune"]
    lines += ["", f"**afstik tune on Dask**: one generation ({tu['candidates']} CIK candidates, "
              f"planar2's {tu['scenarios']} training scenarios). `Objective.evaluate_many` "
              "sends one task per worker thread; its wall time, median of 5: "
              + ", ".join(f"{k} {1e3 * v:.0f} ms" for k, v in tu["wall"].items())
              + ". Per-task overhead of those tasks on the 1-worker cluster (as above):",
              "", "| candidates/task | round trip | compute on worker | overhead | overhead "
              "fraction |", "|---|---|---|---|---|"]  # fmt: skip
    for o in tu["round_trip"]:
        lines.append(_trip_row(o["candidates_per_task"], o))
    lines += ["", "Whole studies on a 1-worker LocalCluster. CPU: (CPU seconds of client, "
              "scheduler and worker on Dask - their idle CPU over the same time - CPU seconds "
              "of the same chunked study in-process) / tasks. Wall: (wall time - chunk "
              "compute time measured on the worker) / tasks, which also counts the client's "
              "work that does not overlap a chunk (validating the study before the first "
              "task, storing the last chunk, assembling). Medians of 3 alternating "
              "in-process / Dask repeats; the CPU fractions of the repeats are in the last "
              "column: one pair of CPU readings on a shared machine varies by ~10 %, so "
              "this table bounds the overhead only coarsely.",
              "", "| chunks | runs/chunk | tasks | CPU overhead per task | CPU overhead fraction "
              "| wall overhead per task | wall overhead fraction | repeats |",
              "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for name, key in (("1 run of 1 step", "overhead_tiny"), ("chosen size", "overhead_chosen")):
        o = out[key]
        lines.append(
            f"| {name} | {o['runs_per_task']} | {o['tasks']} | "
            f"{1e3 * o['overhead_cpu_per_task_s']:.1f} ms | "
            f"{100 * o['overhead_cpu_fraction']:.1f} % | "
            f"{1e3 * o['overhead_per_task_s']:.1f} ms | {100 * o['overhead_fraction']:.1f} % | "
            + ", ".join(f"{100 * v:.1f} %" for v in o["repeats_overhead_cpu_fraction"])
            + " |"
        )
    lines += [
        "",
        "Client CPU per run (validation, receiving, chunk file written and read back, "
        f"assembly; chosen size): {1e6 * out['overhead_chosen']['client_cpu_per_run_s']:.0f} us. "
        f"write_batch CPU per run: {1e6 * out['write_batch_cpu_per_run_s']:.0f} us "
        f"(runs.json {out['runs_json_bytes_per_run']:,.0f} bytes per run). "
        f"Idle CPU of client + scheduler + worker: {out['idle_cpu_per_s']:.3f} s/s. "
        f"Scheduler rate for trivial tasks (client.map of 2000): "
        f"{out['scheduler_tasks_per_s']:,.0f} tasks/s.",
        "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    main()
