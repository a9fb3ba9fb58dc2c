"""Kill a study or a run part-way (SIGKILL, SIGINT, SIGTERM): every file left parses.

SIGTERM is handled like Ctrl-C by every long command.

The child process is the real CLI, ``python -m afstik.cli``. We wait until it
has written its first results (polling for a file, not timing it) and then
signal it.
"""

import csv
import json
import os
import signal
import time
from pathlib import Path

import pytest
from cli_process import start, wait_for

from afstik.distributed.store import decode
from afstik.files.lock import LOCK_NAME
from afstik.io import is_temp_file
from afstik.spec.run import RunSpec

pytestmark = pytest.mark.skipif(os.name != "posix", reason="POSIX signals")


_start, _wait_for = start, wait_for


def _cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process, from /proc (Linux)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _wait_for_cpu(proc, seconds: float, guard_s: float = 300.0):
    """Block until the child has used ``seconds`` of CPU time after now."""
    if not Path(f"/proc/{proc.pid}/stat").exists():  # not Linux: best effort
        time.sleep(seconds)
        return
    start = _cpu_seconds(proc.pid)
    end = time.monotonic() + guard_s
    while _cpu_seconds(proc.pid) - start < seconds:
        if proc.poll() is not None or time.monotonic() > end:
            proc.kill()
            pytest.fail("child ended or hung before it had run its loop")
        time.sleep(0.02)


def _check_every_file_parses(out: Path, study: bool = True) -> dict:
    """Parse every final-named file; return {'temps': [...], 'summary': doc or None}."""
    temps, summary = [], None
    for p in sorted(out.rglob("*")):
        if not p.is_file():
            continue
        if is_temp_file(p):
            temps.append(p)
            continue
        data = p.read_bytes()
        assert data, f"empty file {p}"
        if p.parent.name == "chunks":  # afstik.distributed's chunk files and manifest
            if p.suffix == ".npz":
                decode(data, "npz")
            else:
                doc = json.loads(data)
                assert "key" in doc or doc.get("kind"), p
        elif p.suffix == ".json":
            doc = json.loads(data)
            if not study:
                continue
            if p.name == "summary.json":
                summary = doc
                assert doc["finished"] == len(doc["runs"]) == sum(doc["counts"].values())
            else:
                assert doc["status"] in ("ok", "diverged", "interrupted")
        elif p.suffix == ".csv":
            rows = list(csv.reader(data.decode().splitlines()))
            assert len(rows) >= 1 and all(len(r) == len(rows[0]) for r in rows), p
        elif p.suffix == ".png":
            assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[-8:-4] == b"IEND", p
        elif p.suffix == ".md":
            data.decode("utf-8")
        elif p.name == "run.toml":  # afstik run's resolved spec, written before the run
            RunSpec.from_toml(data.decode(), str(p))
        elif p.name == LOCK_NAME:  # the killed writer's lock record; the next command takes over
            assert {"pid", "host", "command", "started"} <= set(json.loads(data)), p
        else:
            pytest.fail(f"unexpected file {p}")
    return {"temps": temps, "summary": summary}


STUDY = ["--scenarios", "p2-exact,p2-mild,p2-severe,p2-tool", "--duration", "3"]


def test_sigkill_mid_study_leaves_only_whole_files(tmp_path):
    out = tmp_path / "study"
    proc = _start(["robustness", "--out", str(out), *STUDY])
    _wait_for(proc, out / "figures" / "p2-exact.png")
    proc.kill()
    proc.wait()
    assert proc.returncode == -signal.SIGKILL
    found = _check_every_file_parses(out)
    assert found["summary"] is not None and found["summary"]["finished"] >= 5
    assert not found["summary"]["complete"]
    # A later study in the same folder clears any temp file the kill left behind.
    stale = out / ".summary.json.dead.tmp"
    stale.write_text("{half")
    proc = _start(["robustness", "--out", str(out), "--scenarios", "p2-exact", "--methods",
                   "cik", "--duration", "0.01", "--no-figures", "--quiet"])  # fmt: skip
    assert proc.wait() == 0
    found = _check_every_file_parses(out)
    assert found["temps"] == [] and found["summary"]["complete"]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_sigint_mid_study_saves_what_was_finished(tmp_path, sig):
    out = tmp_path / "study"
    proc = _start(["robustness", "--out", str(out), *STUDY])
    _wait_for(proc, out / "summary.json")
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 130, err
    last = err.strip().splitlines()[-1]
    assert last.startswith("afstik: interrupted;") and str(out) in last
    found = _check_every_file_parses(out)
    assert found["temps"] == []
    doc = found["summary"]
    assert doc["interrupted"] and not doc["complete"] and doc["finished"] >= 1
    assert (out / "robustness.md").is_file()
    with open(out / "robustness.csv", newline="") as fh:
        assert len(list(csv.DictReader(fh))) == doc["finished"]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_sigint_mid_run_saves_the_partial_run(tmp_path, sig):
    out = tmp_path / "run"
    # A long run; the child creates the output folder just before it simulates.
    proc = _start(
        ["run", "--robot", "planar2", "--backend", "python", "--duration", "600", "--out", str(out)]
    )
    _wait_for(proc, out)
    # The folder appears a few ms before the time loop starts. Wait on the
    # child's own CPU time, not on the wall clock, so that a loaded machine
    # cannot make the signal arrive before the loop.
    _wait_for_cpu(proc, seconds=2.0)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 130, err
    assert err.count("\n") == 1 and "interrupted" in err and str(out) in err
    found = _check_every_file_parses(out)
    assert found["temps"] == []
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["status"] == "interrupted" and doc["samples"] < 600_001


def test_sigkill_mid_reproduce_leaves_a_temp_that_the_next_run_removes(tmp_path):
    """Kill reproduce while it writes a figure; the rerun into the folder clears the leftover."""
    out = tmp_path / "rep"
    args = ["reproduce", "--out", str(out), "--duration", "1", "--quiet"]
    proc = _start(args)
    end = time.monotonic() + 300
    temps: list = []
    while not temps:
        if proc.poll() is not None or time.monotonic() > end:
            proc.kill()
            pytest.fail(f"reproduce ended ({proc.returncode}) before writing a figure")
        if out.is_dir():
            # a figure's temp: savefig takes long enough for the kill to land inside it
            temps = [e.name for e in os.scandir(out) if is_temp_file(e.name)
                     and e.name.endswith(".tmp.png")]  # fmt: skip
        time.sleep(0.001)
    proc.kill()
    proc.wait()
    left = [p for p in out.rglob("*") if is_temp_file(p)]
    assert left, f"the kill landed after {temps} was renamed; no leftover to test"
    rerun = _start(args)
    _, err = rerun.communicate(timeout=300)
    assert rerun.returncode == 0, err
    assert [p for p in out.rglob("*") if is_temp_file(p)] == []
    assert _check_every_file_parses(out, study=False)["temps"] == []
    assert (out / "tables.md").is_file() and (out / "summary.json").is_file()


def test_sigterm_mid_reproduce_keeps_the_finished_files(tmp_path):
    out = tmp_path / "rep"
    proc = _start(["reproduce", "--out", str(out), "--duration", "1", "--quiet"])
    _wait_for(proc, out / "fig08_planar2_desired.png")
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 130, err
    last = err.strip().splitlines()[-1]
    assert last.startswith("afstik: interrupted;") and str(out) in last
    assert "fig08_planar2_desired.png" in last
    assert _check_every_file_parses(out, study=False)["temps"] == []
