"""The run spec: round trips, flags > --config > defaults, one-line errors, run.toml."""

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from afstik import Scenario
from afstik.cli import main
from afstik.errors import InputError
from afstik.spec.build import build_run
from afstik.spec.defaults import DEFAULTS
from afstik.spec.run import RunSpec
from afstik.studies import batch

_pos = st.floats(min_value=1e-6, max_value=1e6, allow_nan=False)
_fin = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)
_vec = st.lists(_fin, min_size=1, max_size=4).map(tuple)
_gains = _pos | st.lists(_pos, min_size=2, max_size=3).map(tuple)
_range = st.tuples(_pos, _pos).filter(lambda r: r[0] < r[1])

_specs = st.builds(
    RunSpec,
    robot=st.sampled_from(["planar2", "planar3", "panda", "ur5"]),
    method=st.sampled_from(["cik", "csosm-aik", "afstik", "rrb-afstik", "rrbsi-afstik"]),
    q0=st.none() | _vec,
    qd0=st.none() | _vec,
    trajectory=st.none() | st.sampled_from(["circle", "figure-eight", "butterfly", "line"]),
    trajectory_params=st.dictionaries(st.sampled_from(["r", "cx", "w"]), _fin, max_size=2),
    phi=_fin,
    dt=_pos,
    duration=st.none() | _pos,
    inverse=st.sampled_from(["dls", "exact"]),
    kp=st.none() | _gains,
    kd=st.none() | _gains,
    ki=st.none() | _gains,
    tnorm=st.sampled_from(["product", "min"]),
    kp_range=_range,
    input_range=_pos,
    uncertainty=st.none()
    | st.fixed_dictionaries(
        {"tool_extension": _fin, "seed": st.integers(0, 2**63 - 1)},
        optional={"link_errors": _vec, "noise_std": _pos},
    ),
    qd_max=st.none() | _pos | st.lists(_pos, min_size=2, max_size=3).map(tuple),
    delay_steps=st.integers(0, 1000),
    backend=st.sampled_from(["auto", "fast", "python"]),
    plant=st.sampled_from(["kinematic", "mujoco"]),
    torque_limits=st.none() | st.sampled_from(["urdf", "off"]) | st.tuples(_pos, _pos),
    substeps=st.none() | st.integers(1, 10),
    frame=st.none() | st.sampled_from(["tool0", "panda_hand_tcp"]),
    plane_rpy=st.none() | st.tuples(_fin, _fin, _fin),
    limits=st.none() | st.sampled_from(["enforce", "avoid", "off"]),
)


@settings(max_examples=60, deadline=None)
@given(_specs)
def test_round_trips(spec):
    assert RunSpec.from_dict(spec.to_dict()) == spec
    assert RunSpec.from_dict(json.loads(json.dumps(spec.to_dict()))) == spec
    assert RunSpec.from_toml(spec.to_toml()) == spec


def test_scenario_is_the_run_spec():
    import afstik

    assert afstik.Scenario is batch.Scenario is RunSpec is Scenario
    s = Scenario.from_dict({"robot": "planar3", "q0": [0.1, 0.2, 0.3], "kp_range": [1, 500]})
    assert s.q0 == (0.1, 0.2, 0.3) and s.kp_range == (1, 500)
    with pytest.raises(InputError, match="scenario: got 'bogus'"):
        Scenario.from_dict({"bogus": 1})


def test_defaults_come_from_the_table():
    s = RunSpec()
    assert s.dt == DEFAULTS["run.dt"] and s.input_range == DEFAULTS["fuzzy.input_range"]
    c = build_run(RunSpec(method="cik", duration=0.01)).controller
    assert c.kp_fixed.tolist() == [DEFAULTS["cik.kp"]] * 2


def _spec_of(out):
    return RunSpec.from_toml((out / "run.toml").read_text())


def test_precedence_flags_over_config_over_defaults(tmp_path):
    cfg = tmp_path / "exp.toml"
    cfg.write_text('robot = "planar2"\nmethod = "cik"\nduration = 0.02\nkp = 100\nseed = 5\n')
    assert main(["run", "--config", str(cfg), "--kp", "200", "--out", str(tmp_path / "a")]) == 0
    s = _spec_of(tmp_path / "a")
    assert s.kp == 200.0  # flag over file
    assert s.method == "cik" and s.duration == 0.02 and s.uncertainty == {"seed": 5}  # file
    assert s.dt == DEFAULTS["run.dt"] and s.kd is None  # defaults


BAD_FIELDS = [
    ("--dt", "0", "--dt: got '0'; allowed: a finite number > 0 (s)"),  # positive number
    ("--method", "pid", "--method: got 'pid'; allowed: one of cik"),  # choice
    ("--q0", "1,2,3", "--q0: got [1.0, 2.0, 3.0]; allowed: 2 numbers"),  # joint vector
    ("--kp-range", "5,1", "--kp-range: got '5,1'; allowed: two numbers"),  # range
    ("--qd-max", "0", "--qd-max: got '0'; allowed: a number > 0"),  # limits
    ("--delay-steps", "1.5", "--delay-steps: got '1.5'; allowed: an integer"),  # count
    ("--seed", "x", "--seed: got 'x'; allowed: an integer"),  # seed
    ("--robot", "puma", "--robot: got 'puma'; allowed: planar2, planar3, panda"),  # robot
    ("--frame", "tool0", "--frame: got 'tool0'; allowed: only with URDF robots"),  # URDF only
    ("--payload", "1", "--payload: got 1.0; allowed: only with --plant mujoco"),  # plant only
    ("--ki", "10", "--ki: got 10.0; allowed: only with method csosm-aik"),  # method only
]


@pytest.mark.parametrize("flag, value, message", BAD_FIELDS)
def test_one_bad_value_per_field_class(tmp_path, capsys, flag, value, message):
    argv = ["run", "--robot", "planar2", "--duration", "0.01", flag, value]
    assert main(argv + ["--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err


def test_bad_file_value_names_the_file_key(tmp_path, capsys):
    cfg = tmp_path / "exp.toml"
    cfg.write_text('robot = "planar2"\nmethod = "cik"\nki = 3\n')
    assert main(["run", "--config", str(cfg), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert f"{cfg}: ki: got 3.0; allowed: only with method csosm-aik" in err


def _repeat(tmp_path, argv):
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["run", *argv, "--out", str(a)]) == 0
    assert main(["run", "--config", str(a / "run.toml"), "--out", str(b)]) == 0
    assert (a / "timeseries.csv").read_bytes() == (b / "timeseries.csv").read_bytes()
    assert (a / "run.toml").read_text() == (b / "run.toml").read_text()
    return a


def test_run_toml_repeats_a_planar_run(tmp_path):
    _repeat(tmp_path, ["--robot", "planar2", "--method", "cik", "--duration", "0.2",
                       "--noise-std", "0.001", "--seed", "3", "--qdd-max", "50"])  # fmt: skip


def test_run_toml_repeats_a_planar3_fuzzy_run_with_options(tmp_path):
    a = _repeat(tmp_path, ["--robot", "planar3", "--method", "afstik", "--trajectory", "circle",
                           "--duration", "0.3", "--tnorm", "min", "--kp-range", "10,800",
                           "--input-range", "0.05", "--output", "increment", "--kp", "300",
                           "--phi", "0.1", "--tool-extension", "0.01"])  # fmt: skip
    s = _spec_of(a)
    assert s.tnorm == "min" and s.kp_range == (10.0, 800.0) and s.output == "increment"


def test_run_toml_repeats_a_panda_run(tmp_path):
    pytest.importorskip("pinocchio")
    _repeat(tmp_path, ["--robot", "panda", "--method", "cik", "--duration", "0.1",
                       "--task", "pose", "--nullspace", "centring"])  # fmt: skip


def test_run_toml_repeats_a_mujoco_run(tmp_path):
    pytest.importorskip("mujoco")
    pytest.importorskip("pinocchio")
    _repeat(tmp_path, ["--robot", "panda", "--plant", "mujoco", "--method", "cik",
                       "--duration", "0.05", "--payload", "0.5"])  # fmt: skip
