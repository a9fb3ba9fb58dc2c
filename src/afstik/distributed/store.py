"""Chunk files and the manifest: finished work on disk, and what a rerun may reuse.

Layout inside a study's output folder:

    chunks/manifest.json        the plan: every chunk's id, item range and key
    chunks/chunk-000000.json    one finished chunk (or .npz when it holds arrays)
    chunks/chunk-000001.json
    ...

Each chunk file is written atomically (afstik.io), once its chunk has
finished, and records the chunk's *key*: a SHA-256 of the afstik version,
the study's settings and the chunk's inputs, and the SHA-256 of its payload
(so a damaged file is recognised and computed again, never reused). When the same study runs again
into the same folder, a chunk file whose key matches is reused instead of
recomputed; any other file there (another study, other settings, another
afstik) is ignored and overwritten. The manifest is documentation and a
quick check; the chunk files are the truth.

Payloads are plain JSON values (``NaN`` kept, so metrics of a diverged run
survive the round trip); a payload with an ``"arrays"`` entry (a dict of
NumPy arrays) is stored as ``.npz``. [`ChunkStore.read`][afstik.distributed.store.ChunkStore.read]
gives back the same values whether the chunk was computed now or in an earlier run, which is
what makes the assembled tables byte-identical either way.

>>> import tempfile
>>> st = ChunkStore(tempfile.mkdtemp(), "demo", ["k0", "k1"])
>>> st.write(1, {"x": [1.5, float("nan")]})
>>> st.done(), st.read(1)["x"][0]
([1], 1.5)
"""

from __future__ import annotations

import hashlib
import io
import json
from pathlib import Path
from typing import Any

import numpy as np

from afstik import _version
from afstik.io import atomic_path, clean_stale_temps, write_json

__all__ = ["ChunkStore", "chunk_key", "encode", "decode", "FORMAT"]

#: Version of the chunk file layout (2: with the payload's SHA-256, so damage is seen).
FORMAT = 2


def _default(obj: Any) -> Any:
    """JSON for what ``json`` does not know: NumPy arrays and scalars (NaN is kept)."""
    if isinstance(obj, np.ndarray | np.generic):
        return obj.tolist()
    raise TypeError(f"not JSON serializable: {type(obj).__name__}")


def _dumps(obj: Any, **kw: Any) -> str:
    return json.dumps(obj, default=_default, **kw)


def chunk_key(kind: str, settings: Any, inputs: Any) -> str:
    """SHA-256 (hex) of the afstik version, the study kind, its settings and a chunk's inputs."""
    doc = {"afstik": _version.__version__, "kind": kind, "settings": settings, "inputs": inputs}
    text = _dumps(doc, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _digest(payload: Any, arrays: dict | None) -> str:
    """SHA-256 of a payload as JSON (sorted keys) and of its arrays (names, types, bytes)."""
    h = hashlib.sha256(_dumps(payload, sort_keys=True).encode())
    for name in sorted(arrays or {}):
        a = np.ascontiguousarray(arrays[name])  # type: ignore[index]
        h.update(f"{name}:{a.dtype.str}:{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def encode(key: str, payload: dict) -> tuple[bytes, str]:
    """The bytes of a chunk file and its extension (``json`` or ``npz``)."""
    payload = dict(payload)
    arrays = payload.pop("arrays", None)
    named = None if arrays is None else {k: np.asarray(v) for k, v in arrays.items()}
    digest = _digest(json.loads(_dumps(payload)), named)  # of what decode will see
    meta = _dumps({"format": FORMAT, "key": key, "sha256": digest, "payload": payload})
    if arrays is None:
        return (meta + "\n").encode(), "json"
    buf = io.BytesIO()
    named = {f"a_{k}": v for k, v in (named or {}).items()}
    # numpy's stub types **kwds as if they could hit allow_pickle: a stub limitation
    np.savez_compressed(buf, __meta__=np.frombuffer(meta.encode(), dtype=np.uint8), **named)  # type: ignore[arg-type]
    return buf.getvalue(), "npz"


def decode(data: bytes, ext: str) -> tuple[str, dict]:
    """``(key, payload)`` of a chunk file's bytes.

    Raises ``ValueError`` for a file that is not a whole chunk of this `FORMAT` (its
    payload's SHA-256 differs from the one recorded: a damaged file).
    """
    arrays = None
    if ext == "json":
        doc = json.loads(data)
    else:
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            doc = json.loads(z["__meta__"].tobytes().decode())
            arrays = {k[2:]: z[k] for k in z.files if k.startswith("a_")}
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise ValueError("not a chunk file of this format")
    payload = doc["payload"]
    if not isinstance(payload, dict) or doc.get("sha256") != _digest(payload, arrays):
        raise ValueError("the chunk's payload does not match its SHA-256 (a damaged file)")
    if arrays is not None:
        payload["arrays"] = arrays
    return doc["key"], payload


class ChunkStore:
    """The chunk files of one study (on disk under ``folder/chunks``, or in memory).

    Parameters
    ----------
    folder : path or None
        The study's output folder; ``None`` keeps the encoded chunks in
        memory (same round trip, nothing resumable).
    kind : str
        Name of the study (``"batch"``, ``"robustness"``, ...), in the manifest.
    keys : list of str
        Every chunk's key ([`chunk_key`][afstik.distributed.store.chunk_key]), in chunk order.
    manifest : dict, optional
        Extra fields for ``manifest.json`` (chunk ranges, settings).
    """

    def __init__(self, folder, kind: str, keys: list[str], manifest: dict | None = None):
        self.kind = kind
        self.keys = list(keys)
        self.folder = None if folder is None else Path(folder) / "chunks"
        self._memory: dict[int, tuple[bytes, str]] = {}
        self._done: set[int] = set()
        self.reused = 0
        if self.folder is None:
            return
        self.folder.mkdir(parents=True, exist_ok=True)
        clean_stale_temps(self.folder)
        for p in sorted(self.folder.glob("chunk-*")):
            i = self._id(p)
            if i is None or i >= len(self.keys) or not self._matches(p, self.keys[i]):
                p.unlink(missing_ok=True)  # another study's, or a stale format
            else:
                self._done.add(i)
        self.reused = len(self._done)
        doc = {
            "format": FORMAT,
            "kind": kind,
            "afstik": _version.__version__,
            "chunks": len(self.keys),
            "keys": self.keys,
            **(manifest or {}),
        }
        write_json(self.folder / "manifest.json", doc)

    @staticmethod
    def _id(p: Path) -> int | None:
        stem, _, ext = p.name.partition(".")
        try:
            return int(stem.removeprefix("chunk-")) if ext in ("json", "npz") else None
        except ValueError:
            return None

    @staticmethod
    def _matches(p: Path, key: str) -> bool:
        try:
            got, _ = decode(p.read_bytes(), p.suffix[1:])
        except Exception:  # noqa: BLE001 - any damage: not a chunk to reuse (it is recomputed)
            return False
        return got == key

    def path(self, i: int, ext: str) -> Path:
        """File of chunk ``i`` (on-disk stores only)."""
        assert self.folder is not None
        return self.folder / f"chunk-{i:06d}.{ext}"

    def done(self) -> list[int]:
        """Ids of the chunks that have a result, in order."""
        return sorted(self._done)

    def write(self, i: int, payload: dict) -> None:
        """Store chunk ``i``'s result (atomically, when on disk)."""
        data, ext = encode(self.keys[i], payload)
        if self.folder is None:
            self._memory[i] = (data, ext)
        else:
            with atomic_path(self.path(i, ext), suffix=f".tmp.{ext}") as tmp:
                tmp.write_bytes(data)
        self._done.add(i)

    def read(self, i: int) -> dict:
        """Chunk ``i``'s result, decoded from its stored bytes."""
        if self.folder is None:
            data, ext = self._memory[i]
        else:
            p = next(self.folder.glob(f"chunk-{i:06d}.*"))
            data, ext = p.read_bytes(), p.suffix[1:]
        key, payload = decode(data, ext)
        if key != self.keys[i]:
            raise ValueError(f"chunk {i} holds key {key[:12]}, expected {self.keys[i][:12]}")
        return payload
