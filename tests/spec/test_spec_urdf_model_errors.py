"""URDF robots take joint offsets and a Jacobian error, as the planar arms do; bad values refused.

The model: the controller evaluates the robot at ``q - delta`` (the true arm at ``q``
stands where the model puts ``q + delta``, the planar arms' meaning) and scales
``J, Jdot`` by the seeded ``S``; the plant and the measurement are the true robot.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("pinocchio")

from afstik.cli import main  # noqa: E402
from afstik.controllers import make_controller  # noqa: E402
from afstik.errors import InputError  # noqa: E402
from afstik.kinematics import planar2  # noqa: E402
from afstik.paths.planar import FigureEight  # noqa: E402
from afstik.sim.simulator import simulate  # noqa: E402
from afstik.sim.uncertainty import JointOffsetModel, PerturbedJacobian, Uncertainty  # noqa: E402
from afstik.spec.build import build_run  # noqa: E402
from afstik.spec.run import RunSpec  # noqa: E402

OFF = (0.02, -0.015, 0.01, 0.025, -0.02, 0.015, -0.03)


def test_build_puts_the_errors_in_the_model_and_keeps_the_true_robot_as_plant():
    unc = {"joint_offsets": OFF, "jacobian_error": 0.1, "seed": 4}
    spec = RunSpec(robot="panda", method="cik", duration=0.1, uncertainty=unc)
    b = build_run(spec)
    robot, model = b.kinematics, b.controller.model
    assert type(model) is PerturbedJacobian and type(model.base) is JointOffsetModel
    assert b.plant is robot and model.base.base is robot
    # S: the planar definition, drawn from the same seed
    S = Uncertainty(jacobian_error=0.1, seed=4).jacobian_scale(3, 7)
    np.testing.assert_array_equal(model.scale, S)
    q, qd = robot.q_ref + 0.05, np.full(7, 0.1)
    x, J, Jd = model.evaluate(q, qd)
    x0, J0, Jd0 = robot.evaluate(q - np.array(OFF), qd)
    np.testing.assert_allclose(J, S * J0, atol=1e-15)
    np.testing.assert_allclose(Jd, S * Jd0, atol=1e-15)
    np.testing.assert_allclose(x, x0, atol=1e-15)
    assert b.meta["uncertainty"]["joint_offsets"] == list(OFF)
    assert b.meta["uncertainty"]["jacobian_error"] == 0.1
    # a Jacobian error alone leaves the forward kinematics true: no separate plant
    only_j = build_run(RunSpec(robot="ur5", uncertainty={"jacobian_error": 0.1}))
    assert only_j.plant is None and type(only_j.controller.model) is PerturbedJacobian
    # the tool offset stays the plant's, with the model errors on top
    tool = build_run(RunSpec(robot="panda", tool_offset=(0.0, 0.0, 0.03),
                             uncertainty={"joint_offsets": OFF}))  # fmt: skip
    assert tool.plant.frame.endswith("_offset") and type(tool.controller.model) is JointOffsetModel
    # exact: the nominal model itself, and no uncertainty in metrics.json
    exact = build_run(RunSpec(robot="panda", uncertainty={"joint_offsets": (0.0,) * 7}))
    assert exact.controller.model is exact.kinematics and "uncertainty" not in exact.meta


def test_joint_offsets_mean_what_they_mean_on_a_planar_arm():
    """Model at q - delta with the true plant from q0 + delta == the planar plant at q + delta.

    The planar arms put the offsets into the plant (it moves as the model at
    q + delta); in the true arm's angles that is a model evaluated at q - delta.
    Both closed loops are the same, so the errors agree.
    """
    arm, delta = planar2(), np.array([0.03, -0.02])
    traj, q0 = FigureEight(), np.array([0.0, 2.8])
    planar_plant = Uncertainty(joint_offsets=tuple(delta)).plant(arm)
    ref = simulate(make_controller("cik", arm), traj, q0, duration=1.0, plant=planar_plant,
                   backend="python")  # fmt: skip
    urdf_way = simulate(make_controller("cik", JointOffsetModel(arm, delta)), traj, q0 + delta,
                        duration=1.0, plant=arm, backend="python")  # fmt: skip
    np.testing.assert_allclose(urdf_way.e, ref.e, atol=1e-12)
    np.testing.assert_allclose(urdf_way.q, ref.q + delta, atol=1e-12)
    assert np.abs(ref.e).max() > 1e-3  # the offsets matter


@pytest.mark.parametrize(
    "unc, field",
    [
        ({"joint_offsets": (0.01,) * 6}, "joint-offsets"),
        ({"joint_offsets": (0.01,) * 6 + (float("nan"),)}, "joint-offsets"),
        ({"jacobian_error": -0.1}, "jacobian-error"),
        ({"jacobian_error": float("inf")}, "jacobian-error"),
        ({"link_errors": (0.01,) * 7}, "link-errors"),
        ({"tool_extension": 0.1}, "tool-extension"),
        ({"noise_std": 0.001}, "noise-std"),
        ({"seed": 1.5}, "seed"),
    ],
)
def test_bad_values_name_the_field(unc, field):
    names = {k: f"--{k}" for k in ("joint-offsets", "jacobian-error", "link-errors",
                                   "tool-extension", "noise-std", "seed")}  # fmt: skip
    with pytest.raises(InputError) as exc:
        build_run(RunSpec(robot="panda", uncertainty=unc), names)
    assert exc.value.field == f"--{field}"
    assert "\n" not in str(exc.value)


def _one_line(code, err):
    assert code == 2 and err.startswith("afstik: error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err


@pytest.mark.parametrize(
    "flags, needle",
    [
        (["--joint-offsets", "0.01,0.02"], "--joint-offsets"),
        (["--joint-offsets", "0,0,0,0,0,0,nan"], "--joint-offsets"),
        (["--jacobian-error", "-0.2"], "--jacobian-error"),
        (["--link-errors", "0,0,0,0,0,0,0.01"], "only with the planar robots"),
        (["--tool-extension", "0.05"], "--tool-offset"),
        (["--noise-std", "0.001"], "--noise-std"),
    ],
)
def test_cli_bad_model_errors_one_line_exit_2(tmp_path, capsys, flags, needle):
    argv = ["run", "--robot", "panda", "--duration", "0.01", "--out", str(tmp_path / "o")]
    code = main(argv + flags)
    err = capsys.readouterr().err
    _one_line(code, err)
    assert needle in err


def test_cli_run_records_and_repeats_the_model_errors(tmp_path, capsys):
    out = tmp_path / "run"
    offsets = ",".join(map(str, OFF))
    argv = ["run", "--robot", "panda", "--duration", "0.05", "--joint-offsets", offsets,
            "--jacobian-error", "0.1", "--seed", "3", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    capsys.readouterr()
    doc = json.loads((out / "metrics.json").read_text())
    unc = doc["settings"]["uncertainty"]
    assert unc["joint_offsets"] == list(OFF) and unc["jacobian_error"] == 0.1 and unc["seed"] == 3
    assert doc["settings"]["backend"] == "fast"
    again = tmp_path / "again"
    assert main(["run", "--config", str(out / "run.toml"), "--out", str(again)]) == 0
    capsys.readouterr()
    a = np.loadtxt(out / "timeseries.csv", delimiter=",", skiprows=1)
    b = np.loadtxt(again / "timeseries.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(a, b)
