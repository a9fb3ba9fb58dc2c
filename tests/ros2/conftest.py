"""Run folders and bags the ROS 2 tests share (made once per session, short)."""

import pytest


def _run(out, *args):
    from afstik.cli import main

    argv = ["run", *args, "--backend", "python", "--out", str(out)]
    assert main(argv) == 0
    return out


@pytest.fixture(scope="session")
def planar_run(tmp_path_factory):
    """planar3 (task x, y, phi), kinematic plant, 0.4 s."""
    return _run(
        tmp_path_factory.mktemp("planar3") / "run", "--robot", "planar3", "--duration", "0.4"
    )


@pytest.fixture(scope="session")
def panda_run(tmp_path_factory):
    """Panda, pose task, MuJoCo plant, 0.2 s."""
    out = tmp_path_factory.mktemp("panda") / "run"
    return _run(out, "--robot", "panda", "--task", "pose", "--plant", "mujoco", "--duration", "0.2")


@pytest.fixture(scope="session")
def panda_position_run(tmp_path_factory):
    """Panda, position task, MuJoCo plant, 0.1 s (the target's orientation is free)."""
    out = tmp_path_factory.mktemp("panda_pos") / "run"
    return _run(out, "--robot", "panda", "--plant", "mujoco", "--duration", "0.1")
