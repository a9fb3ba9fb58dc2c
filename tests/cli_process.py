"""Start the real CLI (``python -m afstik.cli``) as a child process, and wait on what it writes."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"


def start(args):
    """The child ``python -m afstik.cli ARGS`` with this checkout's ``src`` first on its path."""
    env = {**os.environ, "PYTHONPATH": str(SRC) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.Popen(
        [sys.executable, "-m", "afstik.cli", *args],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # a CI shell may start us with SIGINT ignored; the child must see Ctrl-C
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


def wait_for(proc, path: Path, guard_s: float = 300.0):
    """Block until ``path`` exists (the guard only protects against a hang)."""
    end = time.monotonic() + guard_s
    while not path.exists():
        if proc.poll() is not None:
            out, err = proc.communicate()
            pytest.fail(f"child ended early ({proc.returncode}) before {path}: {err[-2000:]}")
        if time.monotonic() > end:
            proc.kill()
            pytest.fail(f"{path} never appeared")
        time.sleep(0.01)
