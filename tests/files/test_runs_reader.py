"""afstik.files.batch: a batch's runs.csv, as afstik report shows it, is read checked."""

import pytest

from afstik.errors import InputError
from afstik.files.batch import read_runs_csv
from afstik.report.page import _check_csv

TEXT = (
    "index,status,samples,method,goal,IAE_x\n"
    '0,ok,101,cik,"0.4 0.1",0.25\n'
    '1,diverged,50,cik,"0.5 0.1",nan\n'
)


def test_a_whole_runs_csv_is_read(tmp_path):
    p = tmp_path / "runs.csv"
    p.write_text(TEXT)
    rows = read_runs_csv(p)
    assert rows[0][:3] == ["index", "status", "samples"] and rows[1][4] == "0.4 0.1"


@pytest.mark.parametrize(
    "text, says",
    [
        (TEXT[:-1], "cut short"),
        (TEXT.replace("index,", "", 1), "index,status,samples first"),
        (TEXT.replace(",101,", ",x,"), "line 2, column samples"),
        (TEXT.replace(",cik,", ",", 1), "5 cells"),
        (TEXT.replace("IAE_x", "method"), "not used twice"),
        (TEXT + '2,ok,1,cik,"' + "x" * 200_000 + '",1\n', "not CSV"),
    ],
)
def test_a_damaged_runs_csv_is_refused_in_one_line(tmp_path, text, says):
    p = tmp_path / "runs.csv"
    p.write_text(text)
    with pytest.raises(InputError) as exc:
        _check_csv(p)  # as afstik report checks it before showing it
    msg = str(exc.value)
    assert says in msg and str(p) in msg and "\n" not in msg


def test_another_csv_the_report_shows_is_refused_when_it_does_not_parse(tmp_path):
    p = tmp_path / "table4.csv"
    p.write_text('a,b\n"' + "x" * 200_000 + "\n")
    with pytest.raises(InputError, match="not CSV"):
        _check_csv(p)
