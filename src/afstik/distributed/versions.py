"""Every worker must run the client's afstik: checked on connect and in every task.

A worker with another afstik version would compute other numbers, and one
without afstik cannot even load a task. [`check_workers`][afstik.distributed.versions.check_workers]
asks every worker, through ``Client.run``, with a probe that does not itself need afstik
on the worker (it is shipped by value), and raises one
[`VersionMismatchError`][afstik.distributed.versions.VersionMismatchError] naming each worker that
differs. [`call_checked`][afstik.distributed.versions.call_checked] repeats the check inside each
task, so a worker that joins the cluster later cannot slip through.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from afstik import _version
from afstik.distributed.wire import pack, unpack
from afstik.errors import AfstikError

__all__ = ["VersionMismatchError", "check_workers", "call_checked", "worker_info"]

# Defined from source in a module that does not exist on any worker, so that
# cloudpickle ships the function itself rather than a reference into afstik.
_PROBE_SOURCE = """
def afstik_worker_probe():
    import os, sys
    info = {"python": sys.version.split()[0], "pid": os.getpid(), "afstik": None}
    try:
        import afstik._version
    except Exception as exc:
        info["error"] = f"{type(exc).__name__}: {exc}"
        return info
    info["afstik"] = str(afstik._version.__version__)
    return info
"""


class VersionMismatchError(AfstikError):
    """Some worker runs no afstik, or another version than the client."""


def worker_info() -> Callable[[], dict]:
    """The probe function (runs on a worker; needs only the standard library)."""
    ns: dict = {"__name__": "afstik_worker_probe_module"}
    exec(_PROBE_SOURCE, ns)  # noqa: S102 - a fixed string defined above
    return ns["afstik_worker_probe"]


def check_workers(client: Any, expected: str | None = None) -> dict:
    """Ask every worker of ``client`` for its afstik version; raise if any differs.

    Returns ``{worker address: {"afstik": version, "python": ..., "pid": ...}}``.
    Raises [`VersionMismatchError`][afstik.distributed.versions.VersionMismatchError] (one line)
    listing the workers without afstik or with a version other than ``expected`` (default: this
    process's ``afstik.__version__``).
    """
    expected = _version.__version__ if expected is None else expected
    info = client.run(worker_info())
    bad = []
    for addr, doc in sorted(info.items()):
        if doc.get("afstik") is None:
            bad.append(f"{addr} has no afstik ({doc.get('error', 'not importable')})")
        elif doc["afstik"] != expected:
            bad.append(f"{addr} runs afstik {doc['afstik']}")
    if bad:
        raise VersionMismatchError(
            f"workers must run afstik {expected} like this client: "
            + "; ".join(bad)
            + "; install the same afstik on every worker"
            + f' (pip install "afstik[distributed]=={expected}")'
        )
    return info


def call_checked(func: Callable[[Any], Any], expected: str, payload: bytes) -> bytes:
    """On a worker: check its afstik version, then ``pack(func(unpack(payload)))``.

    ``payload`` and the result are [`afstik.distributed.wire.pack`][afstik.distributed.wire.pack]
    bytes.
    """
    if _version.__version__ != expected:
        raise VersionMismatchError(
            f"this worker runs afstik {_version.__version__}, the client {expected}"
        )
    return pack(func(unpack(payload)))
