"""``afstik reproduce`` through the command line, in-process: outputs and Ctrl-C."""

import json

import pytest

import afstik.studies.experiments
from afstik.cli import main
from afstik.cli.common import EXIT_INTERRUPTED, EXIT_OK
from afstik.io import write_text


def test_short_reproduce_writes_the_tables(tmp_path, capsys):
    out = tmp_path / "results"
    assert main(["reproduce", "--duration", "0.3", "--out", str(out), "--quiet"]) == EXIT_OK
    assert f"written to {out}" in capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["experiments"]) == {"planar2", "planar3"}
    for name in ("table4.csv", "table5.csv", "tables.md", "rule_bases.json"):
        assert (out / name).is_file(), name
    # 0.3 s is shorter than the crossing window (38-42 s): no crossing study
    assert not (out / "crossing.json").exists()


def test_ctrl_c_reports_the_finished_files_and_clears_temp_files(tmp_path, capsys, monkeypatch):
    out = tmp_path / "results"

    def interrupted(out_dir, **kw):
        write_text(out_dir / "table4.csv", "method\n")
        (out_dir / ".table5.csv.x.tmp").write_text("half")  # a write cut short
        raise KeyboardInterrupt

    monkeypatch.setattr(afstik.studies.experiments, "reproduce", interrupted)
    assert main(["reproduce", "--out", str(out), "--quiet"]) == EXIT_INTERRUPTED
    err = capsys.readouterr().err
    assert err == f"afstik: interrupted; 1 finished files are in {out} (table4.csv)\n"
    assert sorted(p.name for p in out.iterdir()) == ["table4.csv"]


@pytest.mark.parametrize("value", ["0", "-1", "abc"])
def test_bad_duration_is_one_line_exit_2(tmp_path, capsys, value):
    assert main(["reproduce", "--duration", value, "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("afstik: error:") and "--duration" in err and err.count("\n") == 1
