"""Output folders the report tests share (made once per session, small and fast)."""

import numpy as np
import pytest


@pytest.fixture(scope="session")
def planar_run(tmp_path_factory):
    """A 1.5 s planar2 run folder (readable loop)."""
    import afstik

    out = tmp_path_factory.mktemp("planar_run")
    ctrl = afstik.make_controller("rrbsi-afstik", afstik.planar2())
    res = afstik.simulate(
        ctrl, afstik.FigureEight(), [0.0, 0.9 * np.pi], duration=1.5, backend="python"
    )
    res.save(out)
    return out


@pytest.fixture(scope="session")
def reproduce_dir(tmp_path_factory):
    """``afstik reproduce --duration 2 --report`` (readable loop: no compile wait)."""
    from afstik.cli import main

    out = tmp_path_factory.mktemp("reproduce")
    argv = ["reproduce", "--out", str(out), "--duration", "2", "--backend", "python"]
    assert main(argv + ["--quiet", "--report"]) == 0
    return out


@pytest.fixture(scope="session")
def panda_dir(tmp_path_factory):
    """``afstik run --robot panda --duration 0.5`` and its report."""
    from afstik.cli import main

    out = tmp_path_factory.mktemp("panda")
    assert main(["run", "--robot", "panda", "--duration", "0.5", "--out", str(out)]) == 0
    assert main(["report", str(out)]) == 0
    return out


@pytest.fixture(scope="session")
def panda_eight(tmp_path_factory):
    """A whole figure-eight on the Panda (10 s at dt = 5 ms) and its report."""
    from afstik.cli import main

    out = tmp_path_factory.mktemp("panda_eight")
    argv = ["run", "--robot", "panda", "--dt", "0.005", "--duration", "10", "--backend", "python"]
    argv += ["--out", str(out)]
    assert main(argv) == 0
    assert main(["report", str(out)]) == 0
    return out
