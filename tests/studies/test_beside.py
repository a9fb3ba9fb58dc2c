"""Work beside the main one: forked children that write files, and a failure raised in one line."""

import doctest
import os
import sys

import pytest

from afstik.errors import AfstikError
from afstik.studies import beside as beside_mod
from afstik.studies.beside import Beside

FORK = Beside().serial is False


def test_docstring_examples():
    failures, attempted = doctest.testmod(beside_mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert failures == 0 and attempted > 0


def _write(path, text):
    path.write_text(f"{text} {os.getpid()}")


def _fail():
    raise ValueError("no")


@pytest.mark.skipif(not FORK, reason="fork is this platform's only way to run beside")
def test_children_write_their_files_in_other_processes(tmp_path):
    with Beside() as beside:
        for i in range(3):
            beside.run(_write, tmp_path / f"{i}.txt", i)
    texts = [(tmp_path / f"{i}.txt").read_text().split() for i in range(3)]
    assert [t[0] for t in texts] == ["0", "1", "2"]
    assert all(int(t[1]) != os.getpid() for t in texts)


def test_serial_runs_here_at_once(tmp_path, monkeypatch):
    monkeypatch.setenv("AFSTIK_SERIAL", "1")
    beside = Beside()
    assert beside.serial
    beside.run(_write, tmp_path / "a.txt", "a")
    assert (tmp_path / "a.txt").read_text() == f"a {os.getpid()}"  # before any join


@pytest.mark.skipif(not FORK, reason="fork is this platform's only way to run beside")
def test_a_failed_child_is_one_line_at_the_join(capfd):
    with Beside() as beside:
        beside.run(_fail)
    assert beside.failed == ["_fail (exit code 1)"]  # recorded, not raised, at the join
    with pytest.raises(AfstikError, match=r"^work beside the run failed: _fail \(exit code 1\)"):
        beside.check()
    assert "ValueError: no" in capfd.readouterr().err  # the child's traceback


@pytest.mark.skipif(not FORK, reason="fork is this platform's only way to run beside")
def test_a_child_that_hangs_is_stopped(monkeypatch):
    import time

    monkeypatch.setattr(beside_mod, "TIMEOUT", 0.5)
    with Beside() as beside:
        beside.run(time.sleep, 30)
    assert beside.failed == ["sleep (not done in 0.5 s)"]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="prctl(PR_SET_PDEATHSIG)")
def test_a_child_dies_with_its_parent_killed_outright():
    import signal
    import subprocess
    import time

    code = (
        "import time\nfrom afstik.studies.beside import Beside\nb = Beside(serial=False)\n"
        "b.run(time.sleep, 60)\nprint(b._children[0][1].pid, flush=True)\ntime.sleep(60)\n"
    )
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    child = int(parent.stdout.readline())
    os.kill(child, 0)  # alive
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    end = time.monotonic() + 10
    while time.monotonic() < end:
        try:
            os.kill(child, 0)
        except ProcessLookupError:
            return
        time.sleep(0.05)
    os.kill(child, signal.SIGKILL)
    pytest.fail("the child outlived its parent")
