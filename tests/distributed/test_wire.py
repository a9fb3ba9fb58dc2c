"""The wire form of a chunk: records shortened and packed come back the same."""

import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from afstik.distributed.wire import lengthen, pack, shorten, unpack
from afstik.studies.batch import Scenario

_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=True) | st.text(max_size=5),
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=3), inner, max_size=3)
    ),
    max_leaves=6,
)


@st.composite
def _records(draw):
    keys = draw(st.lists(st.text(max_size=4), unique=True, max_size=6))
    base = {k: draw(_values) for k in keys}
    out = []
    for _ in range(draw(st.integers(0, 6))):
        r = dict(base)
        for k in keys:
            if draw(st.booleans()):
                r[k] = draw(_values)
        out.append(r)
    return out


def _same(a, b) -> bool:
    # NaN != NaN: compare the JSON text, in the records' own key order
    return json.dumps(a) == json.dumps(b)


@given(_records())
def test_shorten_then_lengthen_gives_the_records_back(records):
    short = shorten(records)
    assert _same(lengthen(unpack(pack(short))), records)


@given(_records())
def test_a_diff_holds_only_fields_that_differ(records):
    short = shorten(records)
    for r, d in zip(records, short["diffs"], strict=True):
        for k, v in d.items():
            assert not _same(v, short["base"][k]) or v != v
        for k in r.keys() - d.keys():
            assert _same(r[k], short["base"][k])


def test_a_sweep_over_one_field_ships_only_that_field():
    recs = [Scenario(q0=(0.01 * i, 2.9)).to_dict() for i in range(100)]
    short = shorten(recs)
    assert all(set(d) <= {"q0"} for d in short["diffs"])
    assert len(pack(short)) < len(pack(recs)) / 3


def test_records_with_other_fields_are_refused():
    with pytest.raises(ValueError, match="share their fields"):
        shorten([{"a": 1}, {"b": 1}])


def test_pack_keeps_arrays_and_nan():
    obj = {"x": np.array([1.0, np.nan]), "y": [float("nan")]}
    back = unpack(pack(obj))
    np.testing.assert_array_equal(back["x"], obj["x"])
    assert back["y"][0] != back["y"][0]
