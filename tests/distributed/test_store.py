"""Chunk files: atomic, keyed, read back the same whether computed now or reused."""

import json
import math

import numpy as np

from afstik.distributed.store import ChunkStore, chunk_key, decode, encode


def test_keys_depend_on_kind_settings_and_inputs():
    k = chunk_key("batch", {"a": 1}, [1, 2])
    assert k == chunk_key("batch", {"a": 1}, [1, 2])
    assert len({k, chunk_key("robustness", {"a": 1}, [1, 2]), chunk_key("batch", {"a": 2}, [1, 2]),
                chunk_key("batch", {"a": 1}, [1, 3])}) == 4  # fmt: skip


def test_json_and_npz_round_trips_keep_nan():
    data, ext = encode("k", {"x": [1.5, float("nan")]})
    assert ext == "json"
    key, payload = decode(data, ext)
    assert key == "k" and payload["x"][0] == 1.5 and math.isnan(payload["x"][1])
    data, ext = encode("k", {"n": 3, "arrays": {"a": np.array([[1.0, np.nan]])}})
    assert ext == "npz"
    key, payload = decode(data, ext)
    assert payload["n"] == 3
    np.testing.assert_array_equal(payload["arrays"]["a"], [[1.0, np.nan]])


def test_a_rerun_reuses_matching_chunks_and_drops_the_others(tmp_path):
    st = ChunkStore(tmp_path, "demo", ["k0", "k1", "k2"], {"note": "x"})
    st.write(0, {"v": 0})
    st.write(2, {"v": 2})
    manifest = json.loads((tmp_path / "chunks" / "manifest.json").read_text())
    assert manifest["kind"] == "demo" and manifest["chunks"] == 3 and manifest["note"] == "x"
    (tmp_path / "chunks" / "chunk-000001.json.tmp.json").write_text("half written")
    again = ChunkStore(tmp_path, "demo", ["k0", "k1", "other"])
    assert again.done() == [0] and again.reused == 1
    assert again.read(0) == {"v": 0}
    assert not (tmp_path / "chunks" / "chunk-000002.json").exists()  # another study's
    assert sorted(p.name for p in (tmp_path / "chunks").iterdir()) == [
        "chunk-000000.json",
        "manifest.json",
    ]


def test_a_corrupt_chunk_file_is_recomputed_not_trusted(tmp_path):
    st = ChunkStore(tmp_path, "demo", ["k0"])
    st.write(0, {"v": 0})
    (tmp_path / "chunks" / "chunk-000000.json").write_text("{not json")
    assert ChunkStore(tmp_path, "demo", ["k0"]).done() == []


def test_in_memory_store_gives_the_same_values():
    st = ChunkStore(None, "demo", ["k0"])
    st.write(0, {"v": [1.0, float("inf")]})
    assert st.done() == [0] and st.read(0) == {"v": [1.0, float("inf")]}
