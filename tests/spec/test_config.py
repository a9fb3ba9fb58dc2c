"""Experiment files: schema, errors naming file/key/value/allowed, flags override."""

import json
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from afstik.cli import main
from afstik.errors import AfstikError, InputError
from afstik.spec.config import RUN_SCHEMA, ConfigError, load_config, parse_config

GOOD = """
robot = "planar2"
trajectory = "circle"
method = "cik"
dt = 0.001
duration = 0.05
q0 = [0.3, "0.6*pi"]
tool-extension = 0.1
link_errors = [0.01, -0.01]
joint-offsets = "0.01, 0"
jacobian-error = 0.05
noise-std = 0.001
seed = 7
"""


def test_good_toml(tmp_path):
    f = tmp_path / "exp.toml"
    f.write_text(GOOD)
    cfg = load_config(f)
    assert cfg["robot"] == "planar2"
    assert cfg["q0"] == pytest.approx((0.3, 0.6 * math.pi))
    assert cfg["link-errors"] == (0.01, -0.01)
    assert cfg["joint-offsets"] == (0.01, 0.0)
    assert cfg["seed"] == 7 and isinstance(cfg["seed"], int)


def test_good_json(tmp_path):
    f = tmp_path / "exp.json"
    f.write_text(json.dumps({"robot": "planar3", "kd_mode": "critical", "phi": "pi/4"}))
    assert load_config(f) == {"robot": "planar3", "kd-mode": "critical", "phi": math.pi / 4}


@pytest.mark.parametrize(
    "text, key, value, allowed",
    [
        ("dt = -1", "dt", "-1", "> 0"),
        ("dt = nan", "dt", "nan", "finite"),
        ("dt = inf", "dt", "inf", "finite"),
        ("dt = true", "dt", "True", "finite"),
        ('dt = "abc"', "dt", "'abc'", "finite"),
        ("robot = 'puma'", "robot", "'puma'", "planar2"),
        ("noise-std = -0.1", "noise-std", "-0.1", ">= 0"),
        ("seed = -3", "seed", "-3", "integer"),
        ("seed = 1.5", "seed", "1.5", "integer"),
        ("q0 = [1, 'x']", "q0", "[1, 'x']", "finite numbers"),
        ("q0 = []", "q0", "[]", "finite numbers"),
        ("q0 = [[1, 2]]", "q0", "[[1, 2]]", "finite numbers"),
        ("out = ''", "out", "''", "non-empty"),
        ("duration = 1e400", "duration", "inf", "finite"),
        ("kp = 1" + "0" * 400, "kp", "1000", "finite"),
        ("[run]\ndt = 1", "run", "{'dt': 1}", "keys robot"),
        ("bogus = 1", "bogus", "1", "keys robot"),
    ],
)
def test_errors_name_file_key_value_allowed(tmp_path, text, key, value, allowed):
    f = tmp_path / "bad.toml"
    f.write_text(text + "\n")
    with pytest.raises(InputError) as info:
        load_config(f)
    msg = str(info.value)
    assert msg.startswith(str(f) + ": ")
    assert key in msg and value in msg and allowed in msg
    assert "\n" not in msg


def test_duplicate_key_spellings(tmp_path):
    f = tmp_path / "dup.json"
    f.write_text('{"noise-std": 0.1, "noise_std": 0.2}')
    with pytest.raises(InputError, match="each key once"):
        load_config(f)


@pytest.mark.parametrize(
    "name, content, match",
    [
        ("x.toml", b'robot = "planar2', "not valid TOML"),
        ("x.json", b"{robot: 1}", "not valid JSON"),
        ("x.json", b"[1, 2]", "top level"),
        ("x.toml", b"\xff\xfe\x00", "not UTF-8"),
        ("x.yaml", b"robot: planar2", ".toml or .json"),
    ],
)
def test_unreadable_files(tmp_path, name, content, match):
    f = tmp_path / name
    f.write_bytes(content)
    with pytest.raises(AfstikError, match=match):
        load_config(f)


def test_missing_file_and_folder(tmp_path):
    with pytest.raises(ConfigError, match="no such file"):
        load_config(tmp_path / "nope.toml")
    d = tmp_path / "dir.toml"
    d.mkdir()
    with pytest.raises(ConfigError, match="no such file"):
        load_config(d)


def _run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_flags_override_the_file(tmp_path, capsys):
    f = tmp_path / "exp.toml"
    f.write_text(GOOD + f'out = "{(tmp_path / "from_file").as_posix()}"\n')
    code, out, err = _run(["run", "--config", str(f)], capsys)
    assert code == 0, err
    doc = json.loads((tmp_path / "from_file" / "metrics.json").read_text())
    assert doc["method"] == "cik" and doc["duration"] == pytest.approx(0.05)
    assert doc["settings"]["uncertainty"]["tool_extension"] == 0.1
    assert doc["settings"]["uncertainty"]["seed"] == 7
    code, out, err = _run(
        ["run", "--config", str(f), "--method", "afstik", "--duration", "0.02", "--seed", "3",
         "--out", str(tmp_path / "flags")],
        capsys,
    )  # fmt: skip
    assert code == 0, err
    doc = json.loads((tmp_path / "flags" / "metrics.json").read_text())
    assert doc["method"] == "afstik" and doc["duration"] == pytest.approx(0.02)
    assert doc["settings"]["uncertainty"]["seed"] == 3
    assert doc["settings"]["uncertainty"]["noise_std"] == 0.001  # still from the file


def test_vector_length_checked_against_the_robot(tmp_path, capsys):
    f = tmp_path / "exp.toml"
    f.write_text('robot = "planar3"\nlink-errors = [0.1, 0.1]\n')
    code, _, err = _run(["run", "--config", str(f), "--out", str(tmp_path / "o")], capsys)
    assert code == 2
    assert err.count("\n") == 1
    assert f"{f}: link-errors" in err and "3 numbers" in err


def test_required_flags_may_come_from_the_file(tmp_path, capsys):
    f = tmp_path / "exp.toml"
    f.write_text('robot = "planar2"\nduration = 0.01\n')
    code, _, err = _run(["run", "--config", str(f)], capsys)
    assert code == 2 and "--out is required" in err
    f.write_text(f'robot = "planar2"\nduration = 0.01\nout = "{(tmp_path / "o").as_posix()}"\n')
    code, _, err = _run(["run", "--config", str(f)], capsys)
    assert code == 0, err
    assert (tmp_path / "o" / "metrics.json").is_file()


# -- fuzzing -----------------------------------------------------------------
_scalars = (
    st.none()
    | st.booleans()
    | st.integers()
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=20)
)
_values = st.recursive(
    _scalars,
    lambda c: st.lists(c, max_size=4) | st.dictionaries(st.text(max_size=5), c, max_size=3),
    max_leaves=8,
)
_keys = st.sampled_from(sorted(RUN_SCHEMA) + ["kd_mode", "noise_std", "config", "x"]) | st.text(
    max_size=10
)


@given(st.dictionaries(_keys, _values, max_size=6))
def test_fuzz_json_documents(doc):
    text = json.dumps(doc)
    try:
        parse_config(text, "f.json", "json")
    except AfstikError as exc:
        assert "\n" not in str(exc)


@given(st.text(max_size=200))
def test_fuzz_raw_text(text):
    for fmt in ("toml", "json"):
        try:
            parse_config(text, "f." + fmt, fmt)
        except AfstikError:
            pass


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | float):
        if isinstance(v, float) and math.isnan(v):
            return "nan"
        if isinstance(v, float) and math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    return "[" + ", ".join(_toml_value(x) for x in v) + "]"


_toml_scalars = st.booleans() | st.integers() | st.floats() | st.text(max_size=12)


@given(
    st.dictionaries(
        st.sampled_from(sorted(RUN_SCHEMA)),
        _toml_scalars | st.lists(_toml_scalars, max_size=4),
        max_size=8,
    )
)
def test_fuzz_toml_through_the_cli(tmp_path_factory, doc):
    """Whatever a TOML file holds, ``afstik run --config`` ends with 0, 1 or 2."""
    tmp = tmp_path_factory.mktemp("fuzz")
    f = tmp / "exp.toml"
    f.write_text("".join(f'"{k}" = {_toml_value(v)}\n' for k, v in doc.items()))
    # keep every run tiny and inside tmp: the flags override the file
    argv = ["run", "--config", str(f), "--dt", "0.001", "--duration", "0.005"]
    argv += ["--out", str(tmp / "o"), "--robot", "planar2"]
    assert main(argv) in (0, 1, 2)


def test_actuator_keys():
    from afstik.spec.config import check_lengths

    got = parse_config('qd-max = 2\nqdd_max = [10, "2*pi"]\ndelay-steps = 5\n', "a.toml")
    assert got == {"qd-max": 2.0, "qdd-max": (10.0, 2 * math.pi), "delay-steps": 5}
    assert parse_config('{"qdd-max": [3.0]}', "a.json", "json") == {"qdd-max": 3.0}
    bad = [("qd-max = 0", "qd-max"), ("qdd-max = [1, -1]", "qdd-max"),
           ("delay-steps = -1", "delay-steps"), ("delay-steps = 1.5", "delay-steps"),
           ('qd-max = "fast"', "qd-max"), ("delay-steps = true", "delay-steps")]  # fmt: skip
    for text, key in bad:
        with pytest.raises(InputError, match=f"^a.toml: {key}: got .*allowed: an? "):
            parse_config(text, "a.toml")
    check_lengths({"qd-max": (1.0, 2.0)}, {}, 2)
    with pytest.raises(InputError, match="^f: qd-max: got .*one per joint"):
        check_lengths({"qd-max": (1.0, 2.0)}, {"qd-max": "f: qd-max"}, 3)


def test_bad_supervisor_file_in_the_config_key(tmp_path, capsys):
    """The ``supervisor`` key names a missing or invalid spec file: exit 2, one line naming it."""
    cfg = tmp_path / "exp.toml"
    head = 'robot = "planar2"\nmethod = "afstik"\nduration = 0.1\n'
    cfg.write_text(head + 'supervisor = "missing.toml"\n')
    assert main(["run", "--config", str(cfg), "--out", str(tmp_path / "a")]) == 2
    err = capsys.readouterr().err
    assert "supervisor" in err and "an existing .toml, .fll or .fis file" in err
    assert len(err.strip().splitlines()) == 1
    (tmp_path / "bad.fll").write_text("Engine: x\nInputVariable: e\n  range: 1 0\n")
    cfg.write_text(head + 'supervisor = "bad.fll"\n')
    assert main(["run", "--config", str(cfg), "--out", str(tmp_path / "b")]) == 2
    err = capsys.readouterr().err
    assert "bad.fll" in err and len(err.strip().splitlines()) == 1
