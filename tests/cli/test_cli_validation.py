"""Every bad input ends with one line on stderr and exit code 2; fuzzed in-process."""

import json

import pytest
from hypothesis import given
from hypothesis import strategies as st

from afstik.cli import main


def _run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def _one_line_error(code, err):
    assert code == 2
    assert err.startswith("afstik: error: ")
    assert err.count("\n") == 1, err
    assert "Traceback" not in err


BAD_RUN_FLAGS = [
    (["--robot", "puma"], "--robot"),
    (["--method", "pid"], "--method"),
    (["--dt", "0"], "--dt"),
    (["--dt", "nan"], "--dt"),
    (["--dt", "1e999"], "--dt"),
    (["--duration", "-1"], "--duration"),
    (["--duration", "1e-9"], "duration"),
    (["--q0", "0"], "--q0"),
    (["--q0", "0,inf"], "--q0"),
    (["--q0", "0,,1"], "--q0"),
    (["--kp", "-450"], "--kp"),
    (["--inverse", "pinv"], "--inverse"),
    (["--dls-eps", "0"], "--dls-eps"),
    (["--tnorm", "max"], "--tnorm"),
    (["--kd-mode", "fast"], "--kd-mode"),
    (["--tau-in", "-0.01"], "--tau-in"),
    (["--tau-in", "inf"], "--tau-in"),
    (["--tau-gain", "nan"], "--tau-gain"),
    (["--tau-gain", "fast"], "--tau-gain"),
    (["--error-bound", "nan"], "--error-bound"),
    (["--link-errors", "0.1"], "--link-errors"),
    (["--link-errors", "-1,0"], "--flag=-0.1"),
    (["--link-errors=-1,0"], "true link lengths"),
    (["--tool-extension=-1"], "longer than 0 m"),
    (["--tool-extension", "inf"], "--tool-extension"),
    (["--joint-offsets", "0,nan"], "--joint-offsets"),
    (["--jacobian-error", "-0.1"], "--jacobian-error"),
    (["--noise-std", "-1"], "--noise-std"),
    (["--noise-std", "1e400"], "--noise-std"),
    (["--seed", "-1"], "--seed"),
    (["--seed", "1.5"], "--seed"),
    (["--config", "exp.yaml"], "--config"),
    (["--config", "missing.toml"], "missing.toml"),
    (["--trajectory", "butterfly-printed"], "leaves the workspace"),
    (["--trajectory", "spiral"], "--trajectory"),
    (["--bogus"], "unrecognized"),
]


@pytest.mark.parametrize("flags, needle", BAD_RUN_FLAGS)
def test_bad_run_flags(tmp_path, capsys, flags, needle):
    argv = ["run", "--robot", "planar2", "--duration", "0.01", "--out", str(tmp_path / "o")]
    if flags[0] == "--trajectory" and flags[1] == "butterfly-printed":
        argv[2], argv[4] = "planar3", "38"
    code, _, err = _run(argv + flags, capsys)
    _one_line_error(code, err)
    assert needle in err


def test_unreachable_reports_the_first_point_and_the_true_robot(tmp_path, capsys):
    code, _, err = _run(
        ["run", "--robot", "planar2", "--tool-extension", "0.1", "--out", str(tmp_path)], capsys
    )
    _one_line_error(code, err)
    assert "figure-eight" in err and "t = 0 s" in err and "x_d = (0, 0)" in err
    assert "true robot" in err and "1.1" in err


def test_out_is_a_file(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    code, _, err = _run(
        ["run", "--robot", "planar2", "--duration", "0.01", "--out", str(f)], capsys
    )
    _one_line_error(code, err)
    assert "--out" in err


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["fly"], "invalid choice"),
        (["robustness"], "--out is required"),
        (["robustness", "--out", "x", "--scenarios", "p2-moon"], "--scenarios"),
        (["robustness", "--out", "x", "--scenarios", "p2-exact,,p3-exact"], "--scenarios"),
        (["robustness", "--out", "x", "--methods", "cik,cik"], "each name once"),
        (["robustness", "--out", "x", "--duration", "0"], "--duration"),
        (["robustness", "--out", "x", "--duration", "1e-7"], "duration"),
        (["robustness", "--out", "x", "--dt", "-pi"], "--dt"),
        (["reproduce", "--out", "x", "--dt", "nan"], "--dt"),
    ],
)
def test_bad_commands(tmp_path, capsys, monkeypatch, argv, needle):
    monkeypatch.chdir(tmp_path)
    code, _, err = _run(argv, capsys)
    _one_line_error(code, err)
    assert needle in err


def test_diverging_run_writes_partial_result(tmp_path, capsys):
    code, _, err = _run(
        ["run", "--robot", "planar2", "--method", "cik", "--q0", "0,pi", "--inverse", "exact",
         "--duration", "1", "--out", str(tmp_path)],
        capsys,
    )  # fmt: skip
    assert code == 1
    assert "diverged" in err and str(tmp_path) in err
    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert doc["status"] == "diverged"
    assert doc["reason"].startswith("t = ") and " s: " in doc["reason"]
    assert any(q in doc["reason"] for q in ("qdd", "|e_", "singular", "not finite"))
    rows = (tmp_path / "timeseries.csv").read_text().strip().splitlines()
    assert len(rows) - 1 == doc["samples"] < 1001


# -- fuzzing -----------------------------------------------------------------
NASTY = [
    "0",
    "-0",
    "1",
    "-1",
    "0.5",
    "pi",
    "-pi/2",
    "0.9*pi",
    "1e308",
    "-1e308",
    "1e-308",
    "1e999",
    "nan",
    "inf",
    "-inf",
    "",
    " ",
    ",",
    "1,",
    ",1",
    "0,0",
    "0,0,0",
    "1,2,3,4",
    "x",
    "pi*pi*pi",
    "1/0",
    "((((1))))",
    "2**10",
    "__import__('os')",
    "0x10",
    "1_000",
    "\x00",
    "é",
    "1e5,1e5",
]
RUN_FLAGS = {
    "--robot": ["planar2", "planar3", "ur5", ""],
    "--trajectory": ["figure-eight", "butterfly", "circle", "butterfly-printed", "nope"],
    "--method": ["cik", "csosm-aik", "afstik", "rrb-afstik", "rrbsi-afstik", "x"],
    "--inverse": ["dls", "exact", "pinv"],
    "--tnorm": ["product", "min", "max"],
    "--kd-mode": ["paper", "critical", "x"],
    "--kp": NASTY, "--kd": NASTY, "--q0": NASTY, "--phi": NASTY, "--dls-eps": NASTY,
    "--dls-lambda-max": NASTY, "--error-bound": NASTY, "--link-errors": NASTY,
    "--tool-extension": NASTY, "--joint-offsets": NASTY, "--jacobian-error": NASTY,
    "--noise-std": NASTY, "--seed": NASTY + ["7", "99999999999999999999"],
    "--config": ["a.toml", "b.json", "c.txt", "", "\x00.toml"],
}  # fmt: skip
_value = st.sampled_from(NASTY) | st.text(max_size=8)


@st.composite
def run_argv(draw):
    flags = draw(st.lists(st.sampled_from(sorted(RUN_FLAGS)), max_size=6, unique=True))
    argv = ["run"]
    for f in flags:
        argv += [f, draw(st.sampled_from(RUN_FLAGS[f]) | _value)]
    # tiny, safe runs: these come last and win
    argv += ["--dt", "0.001", "--duration", draw(st.sampled_from(["0.002", "0.01", "1e-9"]))]
    return argv


def _check_no_crash(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:  # --help and friends only
        assert exc.code == 0
        return
    _, err = capsys.readouterr()
    assert code in (0, 1, 2), (argv, err)
    if code == 2:
        assert err.count("\n") == 1 and "Traceback" not in err, (argv, err)


@given(run_argv())
def test_fuzz_run_flags(tmp_path_factory, capsys, argv):
    tmp = tmp_path_factory.mktemp("fuzz")
    _check_no_crash(argv + ["--out", str(tmp / "o")], capsys)


_tokens = st.sampled_from(
    ["run", "rules", "robustness", "--out", "--list", "--help", "--robot", "planar2",
     "--scenarios", "p2-exact", "--methods", "cik", "--no-figures", "--quiet", "-x", "--",
     "--dt", "--duration"] + NASTY
) | st.text(max_size=6)  # fmt: skip


@given(st.lists(_tokens, max_size=8))
def test_fuzz_any_argv(tmp_path_factory, capsys, monkeypatch, tokens):
    tmp = tmp_path_factory.mktemp("fuzz")
    monkeypatch.chdir(tmp)  # any --out lands here
    argv = list(tokens)
    if argv and argv[0] in ("run", "robustness"):
        # keep every study and run tiny; later flags win
        argv += ["--dt", "0.001", "--duration", "0.003"]
        if argv[0] == "robustness":
            argv += ["--scenarios", "p2-exact,p2-figure8-tool", "--methods", "cik,afstik"]
            argv += ["--no-figures"]
    _check_no_crash(argv, capsys)
