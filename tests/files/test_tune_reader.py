"""afstik.files.tune: a tune folder's heldout.csv and tuning.json are read checked."""

import json

import pytest
from refusal import refused  # the test folder's helper module

from afstik.files.tune import read_tune_heldout, read_tuning_json

HEAD = "set,scenario,method,tuned,status,IAE,ISE,ITAE,rms_after_transient\n"
ROW = "test,test-delay-00,cik,yes,diverged,0.1,0.2,0.3,nan\n"
DOC = {
    "settings": {"robot": "planar2", "seed": 0, "metric": "IAE", "budget": 2, "objective": "iae"},
    "best": {"cik": {"method": "cik", "kp": 450.0, "kd": 450.0}},
    "methods": {"cik": {"evaluations": [{"index": 0, "objective": 1.0, "u": [0.5]},
                                        {"index": 1, "objective": 0.9, "u": [0.4]}],
                        "count": 2}},
}  # fmt: skip


def test_a_whole_heldout_csv_is_read_crlf_too(tmp_path):
    p = tmp_path / "heldout.csv"
    p.write_text(HEAD + ROW)
    assert read_tune_heldout(p)[0]["rms_after_transient"] == "nan"
    p.write_bytes((HEAD + ROW).replace("\n", "\r\n").encode())
    assert len(read_tune_heldout(p)) == 1


@pytest.mark.parametrize(
    "text, says",
    [
        (HEAD + ROW[:-1], "cut short"),
        (HEAD + ROW + ROW, "a line repeated"),
        (HEAD + ROW.replace("0.3", "abc"), "line 2, column ITAE"),
        (HEAD + ROW.replace("diverged", "fine"), "column status"),
    ],
)
def test_a_damaged_heldout_csv_is_refused_in_one_line(tmp_path, text, says):
    p = tmp_path / "heldout.csv"
    p.write_text(text)
    assert says in refused(read_tune_heldout, p)


def test_a_whole_tuning_json_is_read(tmp_path):
    p = tmp_path / "tuning.json"
    p.write_text(json.dumps(DOC))
    assert read_tuning_json(p) == DOC


@pytest.mark.parametrize(
    "change, says",
    [
        (lambda d: d["settings"].pop("seed"), "key seed"),
        (lambda d: d["settings"].update(budget="x"), "key budget"),
        (lambda d: d["best"].update(cik=[1]), "key best.cik"),
        (lambda d: d["methods"]["cik"]["evaluations"].pop(0), "in order from 0"),
        (lambda d: d["methods"]["cik"].update(count=3), "key count"),
        (lambda d: d["methods"]["cik"]["evaluations"][1].update(objective="x"), "key objective"),
        (lambda d: d.update(zzz=1), "key zzz"),
    ],
)
def test_a_damaged_tuning_json_is_refused_in_one_line(tmp_path, change, says):
    doc = json.loads(json.dumps(DOC))
    change(doc)
    p = tmp_path / "tuning.json"
    p.write_text(json.dumps(doc))
    assert says in refused(read_tuning_json, p)


def test_a_key_the_caller_needs_is_refused_when_missing(tmp_path):
    p = tmp_path / "tuning.json"
    p.write_text(json.dumps({"settings": DOC["settings"], "best": DOC["best"]}))
    assert read_tuning_json(p, need=("best",))["best"] == DOC["best"]
    assert "key methods" in refused(lambda q: read_tuning_json(q, need=("methods",)), p)
