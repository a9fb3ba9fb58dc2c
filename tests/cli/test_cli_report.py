"""afstik report: one line and exit 2 on bad input; the page path on success."""

import pytest

from afstik.cli import main


def test_report_of_a_run(planar_run_dir, capsys):
    assert main(["report", str(planar_run_dir), "--max-points", "200", "--frames", "20"]) == 0
    out = capsys.readouterr().out
    assert "run report of 1 runs written to" in out
    assert (planar_run_dir / "report.html").is_file()


@pytest.mark.parametrize(
    "extra, field",
    [
        (["--max-runs", "0"], "--max-runs"),
        (["--max-points", "x"], "--max-points"),
        (["--frames", "1.5"], "--frames"),
    ],
)
def test_bad_numbers(planar_run_dir, extra, field, capsys):
    assert main(["report", str(planar_run_dir), *extra]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and field in err


def test_not_an_output_folder(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "DIR" in err and "Traceback" not in err


def test_help_lists_report_and_animate(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert "report" in out and "animate" in out


@pytest.fixture
def planar_run_dir(tmp_path):
    assert (
        main(
            [
                "run",
                "--robot",
                "planar2",
                "--duration",
                "0.5",
                "--backend",
                "python",
                "--out",
                str(tmp_path / "r"),
            ]
        )
        == 0
    )
    return tmp_path / "r"
