"""How a chunk travels between client and worker: one opaque pickle, records in short form.

Dask walks the nested lists and dicts of a task's arguments (looking for
futures, building its task spec) and of its result. For a chunk of a
thousand run descriptions that cost ~20 ms per task, twice what the same
data cost as one ``bytes`` object (benchmarks/distributed_bench.py), so
[`pack`][afstik.distributed.wire.pack] turns a chunk's input and result into one pickle and Dask
ships it untouched. The bytes on the wire cost too (~6 ms per MB each way on one
machine), so a chunk's records, which mostly differ in a field or two (a
sweep over ``q0``), go as [`shorten`][afstik.distributed.wire.shorten]: the first record whole, then
for each record only the fields that differ from it.

Client and workers trust each other as Dask's own protocol does: it ships
pickles too.

>>> recs = [{"a": 1, "q0": [0.1]}, {"a": 1, "q0": [0.2]}]
>>> short = shorten(recs)
>>> short["diffs"]
[{}, {'q0': [0.2]}]
>>> lengthen(unpack(pack(short))) == recs
True
"""

from __future__ import annotations

import pickle
from typing import Any

__all__ = ["pack", "unpack", "shorten", "lengthen"]


def pack(obj: Any) -> bytes:
    """``obj`` as one pickle (protocol 5)."""
    return pickle.dumps(obj, protocol=5)


def unpack(data: bytes) -> Any:
    """The object [`pack`][afstik.distributed.wire.pack] made ``data`` from."""
    return pickle.loads(data)  # noqa: S301 - from our own client or worker


def shorten(records: list[dict]) -> dict:
    """``{"base": records[0], "diffs": [the fields of each record that differ from it]}``."""
    if not records:
        return {"base": {}, "diffs": []}
    base = records[0]
    diffs = []
    for r in records:
        if r.keys() != base.keys():
            raise ValueError("records must share their fields")
        diffs.append({k: v for k, v in r.items() if v is not base[k] and v != base[k]})
    return {"base": base, "diffs": diffs}


def lengthen(short: dict) -> list[dict]:
    """The records of [`shorten`][afstik.distributed.wire.shorten] (fields in the order of the first
    record)."""
    base = short["base"]
    return [{**base, **d} for d in short["diffs"]]
