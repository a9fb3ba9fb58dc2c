"""The default path of arms afstik does not name: inside the joint limits, or refused.

Every URDF of example-robot-data with 5 to 7 movable joints, all revolute or
continuous, runs its default path (compiled backend, 3 s) with no joint-limit
clamp and a bounded error after the 2 s transient.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pinocchio")
pytest.importorskip("scipy")

from afstik.cli import main  # noqa: E402
from afstik.kinematics.urdf import example_arms, example_robot_data_root, load_robot  # noqa: E402
from afstik.paths.spatial import PathLimitError, fit_default_path, follow_path  # noqa: E402
from afstik.spec.build import build_run  # noqa: E402
from afstik.spec.run import RunSpec  # noqa: E402

ROOT = example_robot_data_root()


ARMS = [str(p.relative_to(ROOT)) for p in example_arms()]


def test_the_arms_are_found():
    # the UR arms, Kinova (continuous joints), xArm7, Z1, SO-100/101, TALOS's arm at least
    assert len(ARMS) >= 10
    assert "kinova_description/robots/kinova.urdf" in ARMS


@pytest.mark.parametrize("rel", ARMS)
def test_default_path_needs_no_clamp(rel):
    run = build_run(RunSpec(robot=str(ROOT / rel), duration=3.0, backend="fast"))
    res = run.simulate()
    assert res.meta["backend"] == "fast"
    assert res.status == "ok", res.reason
    assert res.joint_limits["clamps"] == 0, res.joint_limits["first_clamps"][:3]
    assert res.joint_limits["max_position_violation"] == 0.0
    size = run.meta["path_options"]["size"]
    assert 0 < size <= run.controller.model.reach / 6 + 1e-12
    after = res.t >= 2.0
    assert np.abs(res.e[after]).max() < 2e-3  # m


def _stiff_arm(tmp_path, lower="-0.002", upper="0.002"):
    """Three joints whose ranges are a few degrees: no default path fits."""
    parts = ['<?xml version="1.0"?>', '<robot name="stiff">', '  <link name="base"/>']
    parent = "base"
    for i, (xyz, axis) in enumerate(
        (("0 0 0.1", "0 0 1"), ("0 0 0.1", "0 1 0"), ("0.3 0 0", "0 1 0")), start=1
    ):
        parts += [
            f'  <joint name="j{i}" type="revolute"><parent link="{parent}"/>'
            f'<child link="l{i}"/><origin xyz="{xyz}"/><axis xyz="{axis}"/>'
            f'<limit lower="{lower}" upper="{upper}" effort="1" velocity="100"/></joint>',
            f'  <link name="l{i}"/>',
        ]
        parent = f"l{i}"
    parts += [
        '  <joint name="tip_joint" type="fixed"><parent link="l3"/><child link="tip"/>'
        '<origin xyz="0.3 0 0"/></joint>',
        '  <link name="tip"/>',
        "</robot>",
    ]
    path = tmp_path / "stiff.urdf"
    path.write_text("\n".join(parts) + "\n")
    return path


def test_follow_path_names_the_joint_and_time(tmp_path):
    from afstik.paths.spatial import make_path3d

    robot = load_robot(str(_stiff_arm(tmp_path)))
    q0 = np.array([0.0, 0.0, 0.0015])
    path = make_path3d("line", robot.fk(q0), size=0.1, period=2.0)
    hit = follow_path(robot, q0, path, np.arange(0.0, 2.0, 4e-3))
    assert hit is not None and hit.kind in ("lower", "upper") and hit.joint.startswith("j")
    assert 0.0 < hit.t < 1.0
    roomy = load_robot(str(_stiff_arm(tmp_path, "-2", "2")))
    q1 = np.array([0.0, -0.5, 1.0])  # bent: far from the limits and the singularity
    path = make_path3d("line", roomy.fk(q1), size=0.1, period=2.0)
    assert follow_path(roomy, q1, path, np.arange(0.0, 2.0, 4e-3)) is None


def test_no_fitting_path_is_refused_in_one_line(tmp_path, capsys):
    path = _stiff_arm(tmp_path)
    robot = load_robot(str(path))
    with pytest.raises(PathLimitError) as info:
        fit_default_path(robot, robot.q_ref)
    text = str(info.value)
    assert "\n" not in text and "joint j" in text and "t = " in text
    assert main(["run", "--robot", str(path), "--duration", "1", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no default figure-eight path fits" in err[0]


def test_named_arms_and_given_sizes_keep_their_paths():
    ur5 = build_run(RunSpec(robot="ur5", duration=0.1))
    assert "size" not in ur5.meta["path_options"]
    assert np.array_equal(ur5.q0, ur5.controller.model.q_ref)
    given = build_run(RunSpec(robot=str(ROOT / ARMS[0]), duration=0.1, size=0.01))
    assert given.meta["path_options"]["size"] == 0.01
