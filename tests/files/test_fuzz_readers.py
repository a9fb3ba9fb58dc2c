"""Every reader, fed damaged copies of a valid file of its kind, refuses them with one line.

The damage and the readers are those of ``tools/fuzz_readers.py`` (its long run's table is
in docs/robustness.md); here hypothesis draws a few cases per reader. A case ends in
``InputError`` (the folder unchanged), a documented recovery (a damaged chunk is dropped and
computed again) or, where the damage left a file the reader accepts as whole, a clean read;
never another exception.
"""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from repo_tools import load_tool

FUZZ = load_tool("fuzz_readers")
#: Readers of files only afstik writes and reads back whole: any damage must be refused.
STRICT = ("timeseries.csv",)


@pytest.fixture(scope="module")
def valid(tmp_path_factory):
    return FUZZ.build(tmp_path_factory.mktemp("valid"))


@pytest.mark.parametrize("name", FUZZ.NAMES)
@settings(max_examples=25)
@given(data=st.data())
def test_damaged_files_end_in_one_line(valid, tmp_path_factory, name, data):
    reader = next(x for x in valid if x.name == name)
    mutation = data.draw(st.sampled_from(FUZZ.applicable(reader.fmt)), label="mutation")
    r = data.draw(st.randoms(use_true_random=False), label="random")
    outcome, detail = FUZZ.run_case(reader, mutation, r, valid, tmp_path_factory.mktemp("case"))
    assert outcome != "other", detail
    if name in STRICT:
        assert outcome == "InputError"
    if outcome == "InputError":
        assert "\n" not in detail and "Traceback" not in detail


def test_every_mutation_applies_somewhere():
    used = {
        m
        for fmt in ("csv", "csv.gz", "json", "toml", "lines", "binary")
        for m in FUZZ.applicable(fmt)
    }
    assert used == set(FUZZ.MUTATIONS)


def test_the_long_run_prints_a_table(capsys):
    assert FUZZ.main(["--cases", "24"]) == 0
    out = capsys.readouterr().out
    assert "| timeseries.csv | 2 | 2 |" in out and "Traceback" not in out


def test_a_state_pickle_missing_an_attribute_is_refused(tmp_path):
    """Flipped bytes can rename an attribute of the pickled MethodRun: one line, no
    AttributeError (found by the fuzz test above)."""
    import pickle

    from afstik.errors import InputError
    from afstik.tuning.optimizer import MethodRun, load_state

    run = MethodRun.__new__(MethodRun)
    run.__dict__.update(method="cik", generation=0)  # no evaluations
    (tmp_path / "cik.pkl").write_bytes(pickle.dumps(run))
    with pytest.raises(InputError, match="delete the file"):
        load_state(tmp_path, "cik")
