"""Run the worked examples in the docstrings (modern_robotics style)."""

import doctest
import importlib

import pytest

MODULES = [
    "afstik",
    "afstik.kinematics.planar",
    "afstik.paths.planar",
    "afstik.controllers.fuzzy",
    "afstik.fuzzy.membership",
    "afstik.fuzzy.supervisor",
    "afstik.fuzzy.spec",
    "afstik.fuzzy.spec_toml",
    "afstik.fuzzy.fll",
    "afstik.fuzzy.fis",
    "afstik.fuzzy.formats",
    "afstik.controllers.inverse",
    "afstik.controllers.base",
    "afstik.sim.metrics",
    "afstik.sim.uncertainty",
    "afstik.plants.base",
    "afstik.plants.kinematic",
    "afstik.sim.actuators",
    "afstik.progress",
    "afstik.files.text",
    "afstik.files.table",
    "afstik.files.jsondoc",
    "afstik.files.run",
    "afstik.report.decimate",
    "afstik.report.arm",
    "afstik.report.tables",
    "afstik.report.animation",
    "afstik.report.movie",
    "afstik.ros2.messages",
    "afstik.ros2.frames",
    "afstik.report.summary",
    "afstik.report.timeplots",
    "afstik.plants.video",
    "afstik.tuning.spaces",
    "afstik.tuning.scenarios",
    "afstik.tuning.objective",
    "afstik.tuning.optimizer",
    "afstik.tuning.report",
    "afstik.tuning.result",
    "afstik.tuning.ablation",
    "afstik.tuning.supervisor_space",
    "afstik.tuning.peer_runs",
    "afstik.peers.base",
    "afstik.fast.jit",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    failures, _ = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert failures == 0
