"""afstik studies on a real Dask cluster (scheduler + 2 workers on 127.0.0.1).

The same seeded sweep of 2,000 short runs is computed in-process once (the
reference) and then on the cluster, with faults; every runs.csv must equal
the reference byte for byte.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import threading
import time

import pytest
from dask_cluster import child_env, free_port

from afstik.distributed import VersionMismatchError, open_engine
from afstik.distributed.engine import CONNECT_TIMEOUT_S
from afstik.errors import InputError
from afstik.studies.batch import expand, run_batch, write_batch

SWEEP = {
    "base": {"duration": 0.5},
    "grid": {"method": ["cik", "rrbsi-afstik"]},
    "random": {"runs": 1000, "seed": 7, "uniform": {"q0": [[-0.1, 2.7], [0.1, 3.0]]}},
}
CHUNK = 50  # 40 chunks: small enough that a fault lands part-way
#: A smaller sweep for the LocalCluster and SIGTERM checks (400 runs).
SMALL = {**SWEEP, "random": {**SWEEP["random"], "runs": 200}}


@pytest.fixture(scope="module")
def scenarios():
    sc = expand(SWEEP)
    assert len(sc) == 2000
    return sc


@pytest.fixture(scope="module")
def reference(scenarios, tmp_path_factory):
    """runs.csv and runs.json of the in-process study (default chunk size)."""
    out = tmp_path_factory.mktemp("reference")
    write_batch(run_batch(scenarios, checkpoint=out), out)
    return {name: (out / name).read_bytes() for name in ("runs.csv", "runs.json")}


def _same(out, reference) -> None:
    for name, data in reference.items():
        assert (out / name).read_bytes() == data, name


def test_external_cluster_gives_the_same_bytes(cluster, scenarios, reference, tmp_path):
    with cluster.client() as client:
        with open_engine(client=client) as engine:
            assert len(engine.workers) == 2
            assert all(w["afstik"] for w in engine.workers.values())
        res = run_batch(scenarios, client=client, checkpoint=tmp_path, chunk_size=CHUNK)
    assert res.chunks["computed"] == 40 and res.chunks["reused"] == 0
    write_batch(res, tmp_path)
    _same(tmp_path, reference)
    assert len(list((tmp_path / "chunks").glob("chunk-*.json"))) == 40


def _on_one_worker(client, code: str) -> str:
    addr = sorted(client.scheduler_info()["workers"])[0]
    client.run(exec, code, {}, workers=[addr])
    return addr


def test_a_worker_with_another_afstik_or_none_is_refused(cluster):
    with cluster.client() as client:
        addr = _on_one_worker(client, "import afstik; afstik._v = afstik._version.__version__; "
                                      "afstik._version.__version__ = '0.0.0+other'")  # fmt: skip
        try:
            with pytest.raises(VersionMismatchError) as err, open_engine(client=client):
                pass
            msg = str(err.value)
            assert "\n" not in msg and addr in msg and "0.0.0+other" in msg
        finally:
            _on_one_worker(client, "import afstik; afstik._version.__version__ = afstik._v")
        _on_one_worker(client, "import sys; sys.modules['_afstik'] = sys.modules['afstik']; "
                               "sys.modules['afstik'] = None")  # fmt: skip
        try:
            with pytest.raises(VersionMismatchError, match="has no afstik"):
                with open_engine(client=client):
                    pass
        finally:
            _on_one_worker(client, "import sys; sys.modules['afstik'] = sys.modules['_afstik']")
        with open_engine(client=client) as engine:  # healthy again
            assert len(engine.workers) == 2


def test_unreachable_scheduler_is_one_clear_error():
    address = f"tcp://127.0.0.1:{free_port()}"
    with pytest.raises(InputError) as err, open_engine(scheduler=address):
        pass
    assert err.value.field == "--scheduler" and address in str(err.value)


# -- the command line -----------------------------------------------------------------


def _cli(args, **kw) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "afstik.cli", *args],
        env=child_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **kw,
    )


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("sweep") / "sweep.json"
    p.write_text(json.dumps(SWEEP))
    return p


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """The small sweep's file and its in-process reference (plain run_batch, no chunks)."""
    d = tmp_path_factory.mktemp("small")
    (d / "sweep.json").write_text(json.dumps(SMALL))
    write_batch(run_batch(expand(SMALL)), d)
    return d / "sweep.json", {n: (d / n).read_bytes() for n in ("runs.csv", "runs.json")}


def test_cli_unreachable_scheduler_exits_2_after_its_connect_timeout(sweep_file, tmp_path):
    """One line, exit 2, and afstik gave up after its own connect timeout (3 s < 10 s).

    Wall time is not asserted (shared CI cores); the timeout below only guards a hang.
    """
    address = f"tcp://127.0.0.1:{free_port()}"
    proc = _cli(["batch", "--config", str(sweep_file), "--scheduler", address,
                 "--out", str(tmp_path)])  # fmt: skip
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 2
    assert err.count("\n") == 1 and err.startswith("afstik: error: --scheduler") and address in err
    assert f"after {CONNECT_TIMEOUT_S:g} s" in err and CONNECT_TIMEOUT_S <= 5


def test_cli_local_cluster_gives_the_same_bytes(small, tmp_path):
    sweep_file, reference = small
    proc = _cli(["batch", "--config", str(sweep_file), "--workers", "2", "--chunk-size", "100",
                 "--out", str(tmp_path)])  # fmt: skip
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    assert "LocalCluster of 2 workers" in err and "Dask dashboard: http" in err
    assert "(0 reused, 4 computed)" in out
    _same(tmp_path, reference)


def test_cli_client_killed_mid_study_resumes(cluster, sweep_file, reference, tmp_path):
    args = ["batch", "--config", str(sweep_file), "--scheduler", cluster.address,
            "--chunk-size", str(CHUNK), "--out", str(tmp_path)]  # fmt: skip
    proc = _cli(args)
    chunks = tmp_path / "chunks"
    end = time.monotonic() + 300
    while len(list(chunks.glob("chunk-*.json"))) < 3:
        assert proc.poll() is None, proc.communicate()[1][-2000:]
        assert time.monotonic() < end, "no chunk files appeared"
        time.sleep(0.01)
    proc.kill()
    proc.wait()
    kept = len(list(chunks.glob("chunk-*.json")))
    assert 3 <= kept < 40, kept
    assert not (tmp_path / "runs.csv").exists()
    again = _cli(args)
    out, err = again.communicate(timeout=600)
    assert again.returncode == 0, err
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["chunks"]["reused"] == kept and summary["chunks"]["computed"] == 40 - kept
    assert f"({kept} reused, {40 - kept} computed)" in out
    assert f"Dask dashboard: http://127.0.0.1:{cluster.dashboard_port}" in err
    _same(tmp_path, reference)


def test_cli_sigterm_keeps_finished_chunks_and_the_rerun_resumes(small, tmp_path):
    sweep_file, reference = small
    args = ["batch", "--config", str(sweep_file), "--chunk-size", "20", "--out", str(tmp_path)]
    proc = _cli(args)
    chunks = tmp_path / "chunks"
    while len(list(chunks.glob("chunk-*.json"))) < 2:
        assert proc.poll() is None, proc.communicate()[1][-2000:]
        time.sleep(0.01)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 130, err
    last = err.strip().splitlines()[-1]
    assert last.startswith("afstik: interrupted;") and str(chunks) in last
    kept = len(list(chunks.glob("chunk-*.json")))
    again = _cli(args)
    out, err = again.communicate(timeout=600)
    assert again.returncode == 0, err
    assert 2 <= kept < 20 and f"20 chunks ({kept} reused, {20 - kept} computed)" in out
    _same(tmp_path, reference)


def test_robustness_study_on_the_cluster_gives_the_same_table(cluster, tmp_path):
    from afstik.studies.robustness import run_study

    kw = {"scenarios": ["p2-exact", "p2-figure8-tool", "p3-exact"],
          "methods": ["cik", "csosm-aik"], "duration": 0.2, "figures": False}  # fmt: skip
    here = run_study(tmp_path / "here", **kw)
    with cluster.client() as client:
        there = run_study(tmp_path / "there", client=client, **kw)
    assert there["chunks"]["engine"].startswith("dask ") and there["counts"] == here["counts"]
    for name in ("robustness.csv", "robustness.md"):
        assert (tmp_path / "there" / name).read_bytes() == (tmp_path / "here" / name).read_bytes()
    run = tmp_path / "there" / "runs" / "p3-exact" / "csosm-aik-dls" / "timeseries.csv"
    twin = tmp_path / "here" / run.relative_to(tmp_path / "there")
    assert run.read_bytes() == twin.read_bytes()


def test_a_worker_killed_mid_study_changes_nothing(cluster, scenarios, reference, tmp_path):
    """SIGKILL one of the two workers once a few chunks are done: same bytes, study complete."""
    box: dict = {}

    def study():
        try:
            with cluster.client() as client:
                box["res"] = run_batch(
                    scenarios, client=client, checkpoint=tmp_path, chunk_size=CHUNK
                )
        except BaseException as exc:  # reported by the test below
            box["error"] = exc

    th = threading.Thread(target=study)
    th.start()
    chunks = tmp_path / "chunks"
    while th.is_alive() and len(list(chunks.glob("chunk-*.json"))) < 3:
        time.sleep(0.01)
    victim = cluster.workers[-1]
    victim.kill()
    victim.wait()
    done_at_kill = len(list(chunks.glob("chunk-*.json")))
    th.join(timeout=300)
    assert not th.is_alive() and "error" not in box, box.get("error")
    assert done_at_kill < 40, "the study ended before the kill; nothing was tested"
    res = box["res"]
    assert res.chunks["computed"] == 40 and res.counts == {"ok": 2000}
    write_batch(res, tmp_path)
    _same(tmp_path, reference)


def test_a_local_cluster_runs_its_workers_without_the_dask_profiler():
    import dask

    def profiling():
        return dask.config.get("distributed.worker.profile.enabled")

    with open_engine(workers=1) as engine:
        assert list(engine.client.run(profiling).values()) == [False]
    assert dask.config.get("distributed.worker.profile.enabled")  # this process untouched
