"""afstik.files.study: the tuning study's committed files are read checked, damage refused."""

import gzip
import json

import pytest
from refusal import refused  # the test folder's helper module
from repo_tools import load_tool

from afstik.files.study import read_study_curves, read_study_heldout, read_study_settings

HEAD = "seed,set,scenario,method,tuned,status,IAE,ISE,ITAE,rms_after_transient\n"
ROW = "0,test,test-delay-00,cik,yes,diverged,0.1,0.2,0.3,nan\n"


def _gz(path, text):
    path.write_bytes(gzip.compress(text.encode(), mtime=0))
    return path


def test_a_whole_heldout_file_is_read_nan_and_all(tmp_path):
    rows = read_study_heldout(_gz(tmp_path / "heldout.csv.gz", HEAD + ROW))
    assert rows == [dict(zip(HEAD.strip().split(","), ROW.strip().split(","), strict=True))]


@pytest.mark.parametrize(
    "text, says",
    [
        (HEAD + ROW[:-1], "cut short"),
        (HEAD.replace("ISE,", "") + ROW, "the header"),
        (HEAD + ROW.replace("0.2", "abc"), "line 2, column ISE"),
        (HEAD + ROW.replace(",yes,", ",maybe,"), "yes, no or frozen"),
        (HEAD + ROW + ROW, "a line repeated"),
        (HEAD + ROW.replace("0.1,", ""), "10 cells"),
        (HEAD, "0 rows"),
    ],
)
def test_a_damaged_heldout_csv_is_refused_in_one_line(tmp_path, text, says):
    assert says in refused(read_study_heldout, _gz(tmp_path / "heldout.csv.gz", text))


@pytest.mark.parametrize("cut", [0, 5, -3])
def test_gzip_damage_is_refused_in_one_line(tmp_path, cut):
    data = gzip.compress((HEAD + ROW).encode(), mtime=0)
    path = tmp_path / "heldout.csv.gz"
    path.write_bytes(data[:cut] if cut else b"not gzip at all")
    refused(read_study_heldout, path)


def test_curves_must_number_each_runs_evaluations_in_order(tmp_path):
    head = "arm,seed,evaluation,objective\n"
    ok = head + "cik,0,0,3\ncik,0,1,2\ncik,1,0,4\n"
    assert len(read_study_curves(_gz(tmp_path / "c.csv.gz", ok))) == 3
    dropped = head + "cik,0,0,3\ncik,0,2,2\n"
    assert "in order from 0" in refused(read_study_curves, _gz(tmp_path / "d.csv.gz", dropped))
    inf = head + "cik,0,0,inf\n"
    assert "a finite number" in refused(read_study_curves, _gz(tmp_path / "e.csv.gz", inf))


def test_settings_keys_and_types_are_checked(tmp_path):
    doc = {"robot": "planar2", "metric": "IAE", "seeds": [0, 1], "budget": 3, "objective": "iae"}
    path = tmp_path / "settings.json"
    path.write_text(json.dumps(doc))
    assert read_study_settings(path) == doc
    path.write_text(json.dumps({**doc, "seeds": [0, 0]}))
    assert "key seeds" in refused(read_study_settings, path)
    path.write_text(json.dumps({**doc, "zzz": 1}))
    assert "key zzz" in refused(read_study_settings, path)


def test_tuning_stats_check_prints_one_line_and_exits_2_on_a_damaged_study(tmp_path, capsys):
    tool = load_tool("tuning_stats")
    d = tmp_path / "study" / "planar2"
    d.mkdir(parents=True)
    (d / "settings.json").write_text("{")
    (tmp_path / "doc.md").write_text("")
    assert tool.main(["check", str(tmp_path / "study"), "--doc", str(tmp_path / "doc.md")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("tuning_stats: ") and "settings.json" in err and "\n" not in err
