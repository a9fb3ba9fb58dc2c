"""Where the chunks run: in this process, on a LocalCluster afstik starts, or on a scheduler.

[`open_engine`][afstik.distributed.engine.open_engine] gives an
[`Engine`][afstik.distributed.engine.Engine]: no Dask at all (in-process), a ``LocalCluster`` of
``workers`` processes that afstik starts and stops, or a ``Client`` of an existing scheduler (``dask
scheduler`` / ``dask worker``). On connect it checks that every worker runs this afstik
([`check_workers`][afstik.distributed.versions.check_workers]).

[`run_chunks`][afstik.distributed.engine.run_chunks] runs a function over chunk inputs through a
[`ChunkStore`][afstik.distributed.store.ChunkStore]: chunks the store already holds
are reused, the others are computed (in order in-process; as Dask tasks, at
most a few per worker thread in flight, otherwise), each result is written
to the store as soon as it arrives, and the results come back in chunk order,
read from the store. A worker lost mid-task is Dask's to handle: the
scheduler reruns its tasks elsewhere, and since a chunk's result depends only
on its inputs the study's numbers do not change.

Example (in-process; with ``client=`` the same call runs on a cluster):

    >>> from afstik.distributed import ChunkStore, run_chunks
    >>> st = ChunkStore(None, "demo", ["a", "b", "c"])
    >>> run_chunks(lambda x: {"y": 2 * x}, [1, 2, 3], store=st).results
    [{'y': 2}, {'y': 4}, {'y': 6}]
"""

from __future__ import annotations

import contextlib
import os
import time
import uuid
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

from afstik import _version
from afstik._extras import require_extra
from afstik.distributed.store import ChunkStore
from afstik.distributed.versions import call_checked, check_workers
from afstik.distributed.wire import pack, unpack
from afstik.errors import AfstikError, InputError

__all__ = ["Engine", "ChunkRun", "open_engine", "run_chunks", "CONNECT_TIMEOUT_S"]

#: Seconds to wait for a scheduler before giving up (the CLI then exits 2).
CONNECT_TIMEOUT_S = 3.0
#: Seconds to wait for the first worker of a scheduler.
WORKER_WAIT_S = 30.0


@dataclass
class Engine:
    """A Dask client (or none, for in-process) and how it came about."""

    client: Any = None
    description: str = "in-process"
    dashboard: str | None = None
    workers: dict = field(default_factory=dict)

    @property
    def n_threads(self) -> int:
        """Worker threads of the cluster (1 in-process)."""
        if self.client is None:
            return 1
        return max(1, sum(self.client.nthreads().values()))


def _import_distributed():
    return require_extra(
        "distributed",
        "distributed",
        "--scheduler, --workers and client= need Dask",
        "dask[distributed]",
    )


@contextlib.contextmanager
def open_engine(
    scheduler: str | None = None,
    workers: int | None = None,
    *,
    client: Any = None,
    timeout: float = CONNECT_TIMEOUT_S,
    threads_per_worker: int = 1,
) -> Iterator[Engine]:
    """An [`Engine`][afstik.distributed.engine.Engine] for a study; closes whatever it started on
    exit.

    Parameters
    ----------
    scheduler : str, optional
        Address of a running Dask scheduler, e.g. ``tcp://10.0.0.5:8786``.
    workers : int, optional
        Start a ``LocalCluster`` with this many worker processes (each with
        ``threads_per_worker`` threads and the numba threads shared out over
        the machine's cores), stopped again on exit.
    client : dask.distributed.Client, optional
        Use this client as is (it is not closed).

    Notes
    -----
    At most one of the three may be given; none means in-process. Raises
    [`InputError`][afstik.errors.InputError] for a scheduler that cannot be reached
    within ``timeout`` s, and
    [`VersionMismatchError`][afstik.distributed.versions.VersionMismatchError] when a worker
    runs no afstik or another version.
    """
    given = [n for n, v in (("scheduler", scheduler), ("workers", workers), ("client", client))
             if v is not None]  # fmt: skip
    if len(given) > 1:
        raise InputError(" and ".join(given), "both", "at most one of them")
    if client is not None:
        engine = Engine(client, f"client of {client.scheduler.address}", _dashboard(client))
        engine.workers = check_workers(client)
        yield engine
        return
    if scheduler is None and workers is None:
        yield Engine()
        return
    distributed = _import_distributed()
    cluster = None
    if workers is not None:
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise InputError("workers", workers, "a positive integer")
        numba_threads = max(1, (os.cpu_count() or 1) // (workers * threads_per_worker))
        import dask

        # Dask's statistical profiler samples every task thread each 10 ms and
        # merges the stacks on the worker's event loop: CPU taken from afstik's
        # long tasks on a machine whose cores are all busy. The nannies hand
        # this config to the workers they start.
        with dask.config.set({"distributed.worker.profile.enabled": False}):
            cluster = distributed.LocalCluster(
                n_workers=workers,
                threads_per_worker=threads_per_worker,
                processes=True,
                silence_logs=40,  # logging.ERROR
                env={"NUMBA_NUM_THREADS": str(numba_threads)},
            )
        client = distributed.Client(cluster)
        desc = f"LocalCluster of {workers} worker{'s' * (workers > 1)}"
    else:
        try:
            client = distributed.Client(scheduler, timeout=f"{timeout}s")
        except (OSError, TimeoutError, ValueError) as exc:
            msg = " ".join(str(exc).split()) or type(exc).__name__
            raise InputError(
                "--scheduler", scheduler, f"the address of a running Dask scheduler ({msg[:120]})"
            ) from None
        desc = f"scheduler {client.scheduler.address}"
    try:
        if cluster is None:
            try:
                client.wait_for_workers(1, timeout=WORKER_WAIT_S)
            except TimeoutError:
                raise AfstikError(
                    f"the scheduler {scheduler} has no workers after {WORKER_WAIT_S:g} s "
                    "(start some with: dask worker ADDRESS)"
                ) from None
        engine = Engine(client, desc, _dashboard(client))
        engine.workers = check_workers(client)
        yield engine
    finally:
        with contextlib.suppress(Exception):
            client.close()
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close()


def _dashboard(client) -> str | None:
    try:
        return client.dashboard_link or None
    except Exception:  # no dashboard (dask worker/scheduler started with --no-dashboard)
        return None


@dataclass
class ChunkRun:
    """Results of [`run_chunks`][afstik.distributed.engine.run_chunks], in chunk order, and where
    they came from."""

    results: list
    reused: int
    computed: int
    elapsed_s: float


def run_chunks(
    func: Callable[[Any], dict],
    inputs: list,
    *,
    store: ChunkStore,
    client: Any = None,
    on_result: Callable[[int, dict, bool], None] | None = None,
    before_store: Callable[[int, dict], dict] | None = None,
    name: str = "afstik-chunk",
) -> ChunkRun:
    """Run ``func`` on every chunk input not yet in ``store``; results in chunk order.

    ``func`` must be a module-level function (Dask ships it by reference) that
    returns a payload [`ChunkStore.write`][afstik.distributed.store.ChunkStore.write] accepts.
    ``before_store(i, raw)`` may save side files from a raw result and return the payload to
    store; ``on_result(i, payload, reused)`` is called for every chunk as its
    stored result becomes available (reused chunks first). On an exception or
    Ctrl-C the remaining tasks are cancelled and the exception propagates;
    the chunks stored so far stay.
    """
    if len(inputs) != len(store.keys):
        raise ValueError("one key per chunk input")
    t0 = time.perf_counter()
    results: list = [None] * len(inputs)
    reused = store.done()
    for i in reused:
        results[i] = store.read(i)
        if on_result:
            on_result(i, results[i], True)
    todo = [i for i in range(len(inputs)) if results[i] is None]

    def finish(i: int, raw: dict) -> None:
        payload = before_store(i, raw) if before_store else raw
        store.write(i, payload)
        results[i] = store.read(i)
        if on_result:
            on_result(i, results[i], False)

    if client is None:
        for i in todo:
            finish(i, func(inputs[i]))
    else:
        _run_on_dask(client, func, inputs, todo, finish, name)
    return ChunkRun(results, len(reused), len(todo), time.perf_counter() - t0)


def _run_on_dask(client, func, inputs, todo, finish, name) -> None:
    distributed = _import_distributed()
    token = uuid.uuid4().hex[:8]
    window = max(4, 2 * sum(client.nthreads().values()))
    pending = list(reversed(todo))
    index: dict = {}

    def submit():
        i = pending.pop()
        fut = client.submit(
            call_checked,
            func,
            _version.__version__,
            pack(inputs[i]),
            key=f"{name}-{i:06d}-{token}",
            pure=False,
        )
        index[fut.key] = i
        return fut

    first = [submit() for _ in range(min(window, len(pending)))]
    ac = distributed.as_completed(first)
    live = set(first)
    try:
        for fut in ac:
            live.discard(fut)
            raw = unpack(fut.result())  # fut.result() re-raises a task's exception
            i = index.pop(fut.key)
            fut.release()
            if pending:
                new = submit()
                live.add(new)
                ac.add(new)
            finish(i, raw)
    except BaseException:
        with contextlib.suppress(Exception):
            client.cancel(list(live))
        raise
