"""run_chunks in-process: chunk order, reuse, callbacks (cluster runs: test_cluster.py)."""

import pytest

from afstik.distributed import ChunkStore, open_engine, run_chunks
from afstik.errors import InputError


def _double(x):
    return {"y": 2 * x}


def test_results_in_order_and_a_rerun_reuses_them(tmp_path):
    keys = ["a", "b", "c"]
    seen = []
    run = run_chunks(_double, [1, 2, 3], store=ChunkStore(tmp_path, "t", keys),
                     on_result=lambda i, p, reused: seen.append((i, p["y"], reused)))  # fmt: skip
    assert [r["y"] for r in run.results] == [2, 4, 6]
    assert (run.reused, run.computed) == (0, 3)
    assert seen == [(0, 2, False), (1, 4, False), (2, 6, False)]

    def boom(x):
        raise AssertionError("a reused chunk was recomputed")

    again = run_chunks(boom, [1, 2, 3], store=ChunkStore(tmp_path, "t", keys))
    assert [r["y"] for r in again.results] == [2, 4, 6]
    assert (again.reused, again.computed) == (3, 0)


def test_before_store_shapes_what_is_stored():
    st = ChunkStore(None, "t", ["a"])
    run = run_chunks(_double, [5], store=st, before_store=lambda i, raw: {"z": raw["y"] + i})
    assert run.results == [{"z": 10}]


def test_a_failing_chunk_keeps_the_ones_before_it(tmp_path):
    def f(x):
        if x == 2:
            raise RuntimeError("chunk 2 failed")
        return {"y": x}

    with pytest.raises(RuntimeError, match="chunk 2"):
        run_chunks(f, [1, 2, 3], store=ChunkStore(tmp_path, "t", ["a", "b", "c"]))
    assert ChunkStore(tmp_path, "t", ["a", "b", "c"]).done() == [0]


def test_one_key_per_input():
    with pytest.raises(ValueError, match="one key per chunk"):
        run_chunks(_double, [1, 2], store=ChunkStore(None, "t", ["a"]))


def test_no_scheduler_and_no_workers_means_in_process():
    with open_engine() as eng:
        assert eng.client is None and eng.n_threads == 1 and eng.description == "in-process"


@pytest.mark.parametrize("workers", [0, -2, 1.5, True])
def test_bad_worker_counts_are_refused(workers):
    with pytest.raises(InputError, match="workers"), open_engine(workers=workers):
        pass


def test_at_most_one_way_to_find_a_cluster():
    with pytest.raises(InputError, match="scheduler and workers"), open_engine("tcp://x:1", 2):
        pass
