"""How many runs go into one task: enough that the per-task overhead stays small.

A task costs an overhead on top of its compute time: a fixed part ``T_o``
(scheduling, the round trip between client, scheduler and worker, the
version check) and a part ``c_s`` per run (packing the run's description and
its results, shipping them; [`afstik.distributed.wire`][afstik.distributed.wire]). With ``r`` runs
of ``s`` robot steps each, a chunk computes for about ``r * c_run`` seconds,
``c_run = c_0 + s / R``, where ``c_0`` is the fixed cost of one run (building
it, its metrics) and ``R`` the robot steps per second of the batch kernel.
The overhead fraction ``overhead / (overhead + compute)`` stays below ``f``
when ``overhead <= f / (1 - f) * compute``.
[`choose_chunk_size`][afstik.distributed.chunking.choose_chunk_size] asks this of ``SAFETY`` times
the measured overhead,

    r >= SAFETY * T_o / (f / (1 - f) * c_run - SAFETY * c_s),

so that the measured fraction comes out near ``f / SAFETY``. The constants
below were measured on the development machine (2 cores) by ``python
benchmarks/distributed_bench.py``; ``c_run`` is the fastest measured, with
both cores on one chunk, which makes the overhead look largest. They are
deliberately fixed numbers, not measured at run time, so that the chunk
boundaries of a study depend only on the study itself and a rerun finds the
same chunks to resume.
"""

from __future__ import annotations

import math

from afstik.errors import InputError

__all__ = [
    "TASK_OVERHEAD_S",
    "SHIP_COST_S",
    "RUN_COST_S",
    "STEPS_PER_S",
    "OVERHEAD_FRACTION",
    "SAFETY",
    "MAX_CHUNK_RUNS",
    "chunk_seconds",
    "overhead_seconds",
    "choose_chunk_size",
    "split",
]

#: Fixed overhead of one task (s): median round trip of a 1-run, 1-step chunk on a
#: 1-worker LocalCluster minus its compute time (benchmarks/distributed_bench.py:
#: 11-14 ms, 2026-12-14, 2 cores).
TASK_OVERHEAD_S = 0.012
#: Overhead per run of a task (s): the slope of that round-trip overhead from
#: 300 to 3,000 runs per chunk (the same benchmark: about 5 us).
SHIP_COST_S = 5e-6
#: Fixed cost of one batch run besides its steps (s): validation, set-up, metrics
#: (a fit of in-process chunk times at 2 to 8,001 steps per run: 0.20 ms).
RUN_COST_S = 0.2e-3
#: Robot steps per second of the batch kernel with both cores (the same fit: 1.5e7).
STEPS_PER_S = 1.5e7
#: The largest overhead fraction a chunk may carry.
OVERHEAD_FRACTION = 0.05
#: The chunk size is chosen for this many times the measured overhead.
SAFETY = 1.5
#: No chunk holds more runs than this (bounds memory, loss on a kill, imbalance).
MAX_CHUNK_RUNS = 20_000


def chunk_seconds(runs: int, steps_per_run: float) -> float:
    """Estimated compute time (s) of a chunk of ``runs`` runs of ``steps_per_run`` steps.

    >>> round(chunk_seconds(1000, 2001), 4)
    0.3334
    """
    return runs * (RUN_COST_S + steps_per_run / STEPS_PER_S)


def overhead_seconds(runs: int) -> float:
    """Estimated overhead (s) of one task of ``runs`` runs.

    >>> round(overhead_seconds(1000), 4)
    0.017
    """
    return TASK_OVERHEAD_S + runs * SHIP_COST_S


def choose_chunk_size(steps_per_run: float, *, fraction: float = OVERHEAD_FRACTION) -> int:
    """Runs per chunk so that ``SAFETY`` times the overhead is under ``fraction`` of a task.

    ``steps_per_run`` is the mean number of robot steps of the study's runs
    (duration / dt + 1). The result is the smallest count ``r`` with
    ``SAFETY * overhead_seconds(r) <= fraction / (1 - fraction) *
    chunk_seconds(r, steps_per_run)``, capped at `MAX_CHUNK_RUNS` (also
    when runs are so short that their shipping alone is too large a share).

    >>> choose_chunk_size(2001)          # 2 s runs at dt = 1 ms
    1792
    >>> choose_chunk_size(80_001)        # the paper's 80 s figure-eight
    64
    """
    if not (steps_per_run > 0 and math.isfinite(steps_per_run)):
        raise InputError("steps_per_run", steps_per_run, "a positive number of robot steps")
    if not 0 < fraction < 1:
        raise InputError("fraction", fraction, "a number between 0 and 1")
    margin = fraction / (1 - fraction) * chunk_seconds(1, steps_per_run) - SAFETY * SHIP_COST_S
    if margin <= 0:
        return MAX_CHUNK_RUNS
    runs = math.ceil(SAFETY * TASK_OVERHEAD_S / margin)
    return max(1, min(MAX_CHUNK_RUNS, runs))


def split(n: int, size: int) -> list[tuple[int, int]]:
    """Half-open index ranges ``[start, stop)`` of ``size`` items covering ``range(n)``.

    >>> split(5, 2)
    [(0, 2), (2, 4), (4, 5)]
    """
    if isinstance(size, bool) or not isinstance(size, int) or size < 1:
        raise InputError("chunk_size", size, "a positive integer (runs per chunk)")
    return [(a, min(a + size, n)) for a in range(0, n, size)]
