"""benchmarks/peer_loop.py: its four measurements run, on a few control steps (no timing)."""

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytest.importorskip("pink")
pytest.importorskip("mink")
pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def bench():
    path = ROOT / "benchmarks" / "peer_loop.py"
    spec = importlib.util.spec_from_file_location("bench_peer_loop", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["bench_peer_loop"] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("peer", ["pink", "mink"])
def test_the_table_has_every_row(bench, peer):
    r = bench.measure(peer, 0, 0.02, 1)  # checks the lean loop's states against the readable
    assert r["steps"] == 21 and r["scenario"] == "train-nominal-00"
    assert all(r[k] > 0 for k in ("readable", "lean", "solve", "raw"))
    text = bench.table(peer, r)
    assert text.count("| (") == 4 and "lean / (solve + raw) =" in text
