"""Studies in chunks: in-process, on a local Dask cluster, or on any Dask scheduler.

A study (a batch sweep, the robustness study, a tuner's evaluations) is a list
of independent items. afstik cuts it into chunks ([`.chunking`][afstik.distributed.chunking]), runs
each chunk as one task ([`.engine`][afstik.distributed.engine]; in-process when there is no Dask
client), writes each chunk's result atomically as one file beside a manifest
([`.store`][afstik.distributed.store]) and assembles the final tables from those files in chunk
order, whatever order the chunks finished in. Rerunning the same study into
the same folder reuses every finished chunk file. A worker must run the same
afstik version as the client ([`.versions`][afstik.distributed.versions]).

Dask is an optional dependency (``pip install "afstik[distributed]"``); only
[`open_engine`][afstik.distributed.engine.open_engine] with a scheduler or a worker count
and [`run_chunks`][afstik.distributed.engine.run_chunks] with a client import it.
"""

from afstik.distributed.chunking import choose_chunk_size, split
from afstik.distributed.engine import Engine, open_engine, run_chunks
from afstik.distributed.store import ChunkStore
from afstik.distributed.versions import VersionMismatchError, check_workers

__all__ = [
    "choose_chunk_size",
    "split",
    "Engine",
    "open_engine",
    "run_chunks",
    "ChunkStore",
    "VersionMismatchError",
    "check_workers",
]
