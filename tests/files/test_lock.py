"""One writer per folder: a second command into a locked folder is refused, a dead one's lock
is taken over.

The concurrent cases run the real CLI (``python -m afstik.cli``) twice into one folder. The
first is paused with SIGSTOP once it holds the lock (polling for the lock file, not timing it),
so the second surely meets it; SIGKILL of the holder lets the next command take over.
"""

import json
import os
import signal

import pytest
from cli_process import start as _start
from cli_process import wait_for as _wait_for
from repo_tools import load_tool

from afstik.cli import main
from afstik.errors import InputError
from afstik.files.lock import LOCK_NAME, FolderLock, hold_folder, release_folders

checksums = load_tool("fuzz_readers").checksums  # SHA-256 of every file, hidden ones too
pytestmark = pytest.mark.skipif(os.name != "posix", reason="fcntl.flock and POSIX signals")

TUNE = ["tune", "--quick", "--method", "cik,rrbsi-afstik"]
BATCH = ["batch", "--set", "duration=2", "--grid", "method=cik;rrbsi-afstik", "--runs", "3",
         "--uniform", "q0=-0.1,2.7:0.1,3.0"]  # fmt: skip


def _run(args):
    p = _start(args)
    out, err = p.communicate(timeout=600)
    return p.returncode, out, err


def test_a_second_lock_is_refused_and_names_the_holder(tmp_path):
    first = FolderLock(tmp_path / LOCK_NAME, "--out", str(tmp_path)).acquire()
    try:
        rec = json.loads((tmp_path / LOCK_NAME).read_text())
        assert rec["pid"] == os.getpid() and {"host", "command", "started"} <= set(rec)
        with pytest.raises(InputError, match=rf"pid {os.getpid()} on .* writes it now"):
            FolderLock(tmp_path / LOCK_NAME, "--out", str(tmp_path)).acquire()
    finally:
        first.release()
    assert not (tmp_path / LOCK_NAME).exists()  # a finished folder holds only its results


def test_a_dead_holders_lock_is_taken_over(tmp_path, capsys):
    stale = {"pid": 999999, "host": "h", "command": "afstik tune --out T", "started": "then"}
    (tmp_path / LOCK_NAME).write_text(json.dumps(stale) + "\n")  # no process holds its flock
    lock = hold_folder(tmp_path, "--out")
    try:
        assert lock.took_over == stale
        assert hold_folder(tmp_path, "--out") is lock  # the same process may ask again
    finally:
        release_folders()
    assert "took over the lock of pid 999999" in capsys.readouterr().err


def test_a_refused_command_changes_nothing(tmp_path, capsys):
    """Checksums of the folder (a stale temp file included) before and after the refusal."""
    out = tmp_path / "T"
    assert main([*TUNE[:3], "cik", "--out", str(out)]) == 0
    (out / ".tuning.json.x1y2.json.tmp").write_text("left by a killed run")
    before = checksums(out)
    capsys.readouterr()
    holder = FolderLock(out / LOCK_NAME, "--out", str(out)).acquire()
    try:
        before[LOCK_NAME] = checksums(out)[LOCK_NAME]
        assert main([*TUNE[:3], "cik", "--out", str(out), "--budget", "50"]) == 2
        assert main([*BATCH, "--out", str(out)]) == 2
        assert checksums(out) == before
    finally:
        holder.release()
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all("writes it now" in line for line in err)


@pytest.mark.parametrize("args", [TUNE, BATCH], ids=["tune", "batch"])
def test_two_writers_one_result_one_refusal(tmp_path, args):
    out = tmp_path / "OUT"
    first = _start([*args, "--out", str(out)])
    _wait_for(first, out / LOCK_NAME)
    os.kill(first.pid, signal.SIGSTOP)  # surely still writing when the second arrives
    try:
        code, _, err = _run([*args, "--out", str(out)])
    finally:
        os.kill(first.pid, signal.SIGCONT)
    assert code == 2
    assert err.count("\n") == 1 and f"pid {first.pid}" in err and "writes it now" in err
    assert "Traceback" not in err
    _, err1 = first.communicate(timeout=600)
    assert first.returncode == 0, err1
    assert (out / ("tuning.json" if args is TUNE else "runs.json")).is_file()
    assert not (out / LOCK_NAME).exists()


def test_kill_9_of_the_holder_lets_the_next_run_take_over(tmp_path):
    out = tmp_path / "T"
    first = _start([*TUNE, "--out", str(out)])
    _wait_for(first, out / "state" / "cik.pkl")  # a generation saved
    first.send_signal(signal.SIGKILL)
    first.wait()
    assert (out / LOCK_NAME).exists()  # left behind; its flock died with the process
    code, _, err = _run([*TUNE, "--out", str(out)])
    assert code == 0, err
    assert f"took over the lock of pid {first.pid}" in err and "Traceback" not in err
    doc = json.loads((out / "tuning.json").read_text())
    assert doc and not (out / LOCK_NAME).exists()
