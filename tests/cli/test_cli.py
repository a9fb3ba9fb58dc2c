import csv
import json
import subprocess
import sys

import numpy as np
import pytest

from afstik.cli import main, parse_number


def run(args, capsys):
    code = main(args)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_run_writes_the_contract_files(tmp_path, capsys):
    code, out, _ = run(
        [
            "run",
            "--robot",
            "planar3",
            "--method",
            "csosm-aik",
            "--duration",
            "0.05",
            "--out",
            str(tmp_path),
        ],
        capsys,
    )
    assert code == 0 and "results in" in out
    rows = list(csv.reader(open(tmp_path / "timeseries.csv")))
    assert rows[0] == [
        "t",
        "q1",
        "q2",
        "q3",
        "qd1",
        "qd2",
        "qd3",
        "xd_x",
        "x_x",
        "e_x",
        "kp_x",
        "kd_x",
        "xd_y",
        "x_y",
        "e_y",
        "kp_y",
        "kd_y",
        "xd_phi",
        "x_phi",
        "e_phi",
        "kp_phi",
        "kd_phi",
    ]
    assert len(rows) == 1 + 51
    assert float(rows[-1][0]) == pytest.approx(0.05)
    met = json.loads((tmp_path / "metrics.json").read_text())
    for key in (
        "robot",
        "trajectory",
        "method",
        "dt",
        "duration",
        "axes",
        "IAE",
        "ISE",
        "ITAE",
        "max_abs_error",
    ):
        assert key in met
    assert met["robot"] == "planar3" and met["trajectory"] == "butterfly"
    assert met["axes"] == ["x", "y", "phi"] and set(met["IAE"]) == {"x", "y", "phi"}


def test_run_defaults_follow_the_paper(tmp_path, capsys):
    code, _, _ = run(
        ["run", "--robot", "planar2", "--duration", "0.01", "--out", str(tmp_path)], capsys
    )
    assert code == 0
    met = json.loads((tmp_path / "metrics.json").read_text())
    assert met["trajectory"] == "figure-eight" and met["method"] == "rrbsi-afstik"
    assert met["dt"] == 0.001
    assert met["settings"]["q0"] == pytest.approx([0.0, 0.9 * np.pi])


def test_cik_gains_and_q0_expressions(tmp_path, capsys):
    code, _, _ = run(
        [
            "run",
            "--robot",
            "planar2",
            "--method",
            "cik",
            "--kp",
            "100",
            "--kd",
            "20",
            "--q0",
            "0.1,0.8*pi",
            "--trajectory",
            "circle",
            "--duration",
            "0.01",
            "--out",
            str(tmp_path),
        ],
        capsys,
    )
    assert code == 0
    rows = list(csv.DictReader(open(tmp_path / "timeseries.csv")))
    assert float(rows[0]["kp_x"]) == 100 and float(rows[0]["kd_y"]) == 20
    assert float(rows[0]["q2"]) == pytest.approx(0.8 * np.pi)


BAD = [
    (["run", "--robot", "puma", "--out", "X"], "puma"),
    (["run", "--robot", "planar2", "--method", "pid", "--out", "X"], "--method"),
    (["run", "--robot", "planar2", "--dt", "0", "--out", "X"], "--dt"),
    (["run", "--robot", "planar2", "--dt", "-1e-3", "--out", "X"], "--dt"),
    (["run", "--robot", "planar2", "--duration", "0", "--out", "X"], "--duration"),
    (["run", "--robot", "planar2", "--duration", "inf", "--out", "X"], "--duration"),
    (["run", "--robot", "planar2", "--q0", "1,2,3", "--out", "X"], "--q0"),
    (["run", "--robot", "planar2", "--q0", "1,nan", "--out", "X"], "--q0"),
    (["run", "--robot", "planar2", "--kp", "-5", "--out", "X"], "--kp"),
    (["run", "--robot", "planar2", "--inverse", "svd", "--out", "X"], "--inverse"),
    (["run", "--robot", "planar2", "--kp-range", "10,5", "--out", "X"], "--kp-range"),
    (["run", "--robot", "planar2", "--kd-range", "1", "--out", "X"], "--kd-range"),
    (["run", "--robot", "planar2", "--tnorm", "max", "--out", "X"], "--tnorm"),
    (["run", "--robot", "planar2", "--trajectory", "spiral", "--out", "X"], "--trajectory"),
    (
        ["run", "--robot", "planar3", "--trajectory", "butterfly-printed", "--out", "X"],
        "leaves the workspace",
    ),
    (
        ["run", "--robot", "planar2", "--trajectory", "butterfly", "--out", "X"],
        "leaves the workspace",
    ),
    (["run", "--robot", "planar2"], "required"),
    (["reproduce", "--out", "X", "--dt", "abc"], "--dt"),
    (["frobnicate"], "invalid choice"),
]


@pytest.mark.parametrize("args,needle", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_input_is_one_line_exit_2(args, needle, tmp_path, capsys):
    args = [str(tmp_path / "o") if a == "X" else a for a in args]
    code, out, err = run(args, capsys)
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("afstik: error:")
    assert needle in err
    assert "Traceback" not in err
    assert not (tmp_path / "o" / "metrics.json").exists()


def test_console_script_exit_code_and_no_traceback(tmp_path):
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "afstik.cli",
            "run",
            "--robot",
            "planar2",
            "--dt",
            "nan",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "Traceback" not in proc.stderr


def test_diverged_run_exits_1_and_keeps_partial(tmp_path, capsys):
    code, _, err = run(
        [
            "run",
            "--robot",
            "planar2",
            "--method",
            "cik",
            "--dt",
            "0.01",
            "--duration",
            "5",
            "--out",
            str(tmp_path),
        ],
        capsys,
    )
    assert code == 1 and "diverged" in err
    met = json.loads((tmp_path / "metrics.json").read_text())
    assert met["status"] == "diverged" and met["reason"].startswith("t = ")


def test_rules_prints_the_three_tables(capsys):
    code, out, _ = run(["rules"], capsys)
    assert code == 0 and out.count("rules)") == 3


@pytest.mark.parametrize(
    "text,value", [("0.9*pi", 0.9 * np.pi), ("-pi/2", -np.pi / 2), ("1e-3", 1e-3), ("2", 2.0)]
)
def test_parse_number(text, value):
    assert parse_number("f", text) == pytest.approx(value)


@pytest.mark.parametrize("text", ["__import__('os')", "pi**2", "1/0", "", "inf", "x"])
def test_parse_number_rejects(text):
    from afstik.errors import InputError

    with pytest.raises(InputError):
        parse_number("f", text)


def test_version_comes_from_the_package_metadata(capsys):
    from importlib.metadata import version

    import afstik

    code, out, err = run(["--version"], capsys)
    assert code == 0 and err == ""
    assert out == f"afstik {version('afstik')}\n"
    assert afstik.__version__ == version("afstik")


@pytest.mark.parametrize("argv", [None, []])
def test_no_arguments_prints_the_help_and_exits_0(argv, capsys, monkeypatch):
    monkeypatch.setattr(sys, "argv", ["afstik"])
    code, out, err = run(argv, capsys)
    assert code == 0 and err == ""
    assert out.startswith("usage: afstik")
    for name in ("run", "batch", "reproduce", "rules", "robustness", "--version"):
        assert name in out


def test_every_subcommand_module_registers_itself():
    import afstik.cli as cli

    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    assert list(sub.choices) == [m.NAME for m in cli.SUBCOMMANDS]
    for m in cli.SUBCOMMANDS:
        assert callable(m.add_parser) and cli.COMMANDS[m.NAME] is m.cmd


def test_rules_export_prints_each_format(capsys, tmp_path):
    from afstik.fuzzy import formats
    from afstik.fuzzy.spec import PAPER_SPECS, example_spec

    for fmt in formats.FORMATS:
        assert main(["rules", "--export", fmt, "--rule-base", "afstik"]) == 0
        text = capsys.readouterr().out
        assert formats.from_text(text, fmt) == PAPER_SPECS["afstik"]
    p = tmp_path / "mine.toml"
    p.write_text(formats.dumps(example_spec(), "toml"))
    assert main(["rules", "--export", "fis", "--rule-base", str(p)]) == 0
    assert formats.from_text(capsys.readouterr().out, "fis") == example_spec()
    assert main(["rules", "--export", "xml"]) == 2
    assert "--export" in capsys.readouterr().err
    assert main(["rules", "--export", "fll", "--rule-base", "nope"]) == 2
    assert "--rule-base" in capsys.readouterr().err


def test_run_supervisor_file_and_config(tmp_path, capsys):
    from afstik.fuzzy import formats
    from afstik.fuzzy.spec import example_spec

    (tmp_path / "sup.toml").write_text(formats.dumps(example_spec(), "toml"))
    args = ["run", "--robot", "planar2", "--method", "afstik", "--duration", "0.2"]
    sup = ["--supervisor", str(tmp_path / "sup.toml")]
    assert main(args + sup + ["--out", str(tmp_path / "a")]) == 0
    meta = json.loads((tmp_path / "a" / "metrics.json").read_text())
    cfg = tmp_path / "exp.toml"
    head = 'robot = "planar2"\nmethod = "afstik"\nduration = 0.2\n'
    cfg.write_text(head + 'supervisor = "sup.toml"\n')
    assert main(["run", "--config", str(cfg), "--out", str(tmp_path / "b")]) == 0
    meta_b = json.loads((tmp_path / "b" / "metrics.json").read_text())
    assert meta_b["IAE"] == meta["IAE"]
    top, *inputs = formats.dumps(example_spec(), "toml").split("\n[[inputs]]")
    inline = head + "[supervisor]\n" + "\n".join(top.splitlines()[1:])
    inline += "".join("\n[[supervisor.inputs]]" + part for part in inputs)
    cfg.write_text(inline)
    assert main(["run", "--config", str(cfg), "--out", str(tmp_path / "c")]) == 0
    assert json.loads((tmp_path / "c" / "metrics.json").read_text())["IAE"] == meta["IAE"]
    capsys.readouterr()
    bad = tmp_path / "bad.toml"
    bad.write_text(formats.dumps(example_spec(), "toml").replace('tnorm = "min"', 'tnorm = "max"'))
    assert main(args + ["--supervisor", str(bad), "--out", str(tmp_path / "d")]) == 2
    err = capsys.readouterr().err
    assert f"{bad}: tnorm: got 'max'; allowed: one of product, min" in err
    assert main(args + sup + ["--tnorm", "min", "--out", str(tmp_path / "e")]) == 2
    assert "--tnorm" in capsys.readouterr().err


def test_filtered_run_writes_its_constants_and_the_gain_metrics(tmp_path, capsys):
    out = tmp_path / "f"
    argv = ["run", "--robot", "planar2", "--duration", "2.5", "--noise-std", "2e-4", "--seed",
            "3", "--tau-in", "0.01", "--tau-gain", "0.02", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert (m["settings"]["tau_in"], m["settings"]["tau_gain"]) == (0.01, 0.02)
    for key in ("kp_sd", "kp_tv_per_s", "kd_sd", "kd_tv_per_s"):
        assert set(m[key]) == {"x", "y"} and all(np.isfinite(v) for v in m[key].values())
        assert key in m["measured"]
    toml = (out / "run.toml").read_text()
    assert "tau-in = 0.01" in toml and "tau-gain = 0.02" in toml
    assert main(["run", "--config", str(out / "run.toml"), "--out", str(tmp_path / "g")]) == 0
    again = json.loads((tmp_path / "g" / "metrics.json").read_text())
    assert again["kp_sd"] == m["kp_sd"] and again["IAE"] == m["IAE"]
    capsys.readouterr()
