"""Chunk sizes: the overhead model's inequality holds at the chosen size and not one run below."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from afstik.distributed import chunking
from afstik.distributed.chunking import choose_chunk_size, chunk_seconds, overhead_seconds, split
from afstik.errors import InputError


def _meets(runs: int, steps: float, fraction: float) -> bool:
    return chunking.SAFETY * overhead_seconds(runs) <= (
        fraction / (1 - fraction) * chunk_seconds(runs, steps) * (1 + 1e-12)
    )


@given(
    steps=st.floats(1, 1e7, allow_nan=False),
    fraction=st.floats(0.001, 0.5, allow_nan=False),
)
def test_chosen_size_is_the_smallest_that_meets_the_target(steps, fraction):
    r = choose_chunk_size(steps, fraction=fraction)
    assert 1 <= r <= chunking.MAX_CHUNK_RUNS
    if r < chunking.MAX_CHUNK_RUNS:
        assert _meets(r, steps, fraction)
        assert r == 1 or not _meets(r - 1, steps, fraction)


def test_predicted_overhead_at_the_chosen_size_is_target_over_safety():
    # with the safety factor, the model's own fraction lands near 5 % / 1.5
    for steps in (1001, 2001, 8001, 80_001):
        r = choose_chunk_size(steps)
        o, c = overhead_seconds(r), chunk_seconds(r, steps)
        frac = o / (o + c)
        assert frac <= chunking.OVERHEAD_FRACTION / chunking.SAFETY + 1e-3
        assert frac > 0.8 * chunking.OVERHEAD_FRACTION / chunking.SAFETY


def test_runs_too_short_to_ever_pay_get_the_largest_chunk():
    # so short that shipping a run alone costs more than 5 % of computing it
    steps = 1.0
    assert chunk_seconds(1, steps) * 0.05 / 0.95 > chunking.SAFETY * chunking.SHIP_COST_S
    assert choose_chunk_size(steps, fraction=0.001) == chunking.MAX_CHUNK_RUNS


def test_longer_runs_need_fewer_per_chunk():
    sizes = [choose_chunk_size(s) for s in (101, 1001, 10_001, 100_001)]
    assert sizes == sorted(sizes, reverse=True)
    assert sizes[0] > sizes[-1]


@pytest.mark.parametrize("steps", [0, -5, math.inf, math.nan])
def test_bad_step_counts_are_refused(steps):
    with pytest.raises(InputError, match="steps_per_run"):
        choose_chunk_size(steps)


@pytest.mark.parametrize("fraction", [0, 1, -0.1, 2])
def test_bad_fractions_are_refused(fraction):
    with pytest.raises(InputError, match="fraction"):
        choose_chunk_size(1001, fraction=fraction)


@given(n=st.integers(0, 500), size=st.integers(1, 80))
def test_split_covers_every_item_once_in_order(n, size):
    ranges = split(n, size)
    assert [i for a, b in ranges for i in range(a, b)] == list(range(n))
    assert all(0 < b - a <= size for a, b in ranges)
    assert all(b - a == size for a, b in ranges[:-1])


@pytest.mark.parametrize("size", [0, -1, 2.5, True, "3"])
def test_split_refuses_bad_sizes(size):
    with pytest.raises(InputError, match="chunk_size"):
        split(10, size)
