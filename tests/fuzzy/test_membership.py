import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from afstik.errors import InputError
from afstik.fuzzy import INPUT_LABELS, TriangularPartition

P = TriangularPartition.uniform(-0.1, 0.1, INPUT_LABELS)


def test_paper_peaks():
    assert np.allclose(P.peaks, np.arange(-3, 4) / 30)


@given(st.floats(-1.0, 1.0))
def test_memberships_sum_to_one_and_at_most_two_fire(x):
    mu = P.membership(np.array(x))
    assert mu.sum() == pytest.approx(1.0)
    assert np.count_nonzero(mu > 1e-15) <= 2
    assert np.all(mu >= 0)


def test_clipping_outside_the_universe():
    assert np.array_equal(P.membership(np.array(5.0)), P.membership(np.array(0.1)))
    assert P.membership(np.array(-5.0))[0] == 1.0


def test_against_scikit_fuzzy_trimf():
    skfuzzy = pytest.importorskip("skfuzzy")
    x = np.linspace(-0.1, 0.1, 1001)
    mu = P.membership(x)
    p = np.asarray(P.peaks)
    for k in range(P.size):
        left = p[k - 1] if k > 0 else p[0]
        right = p[k + 1] if k < P.size - 1 else p[-1]
        ref = skfuzzy.trimf(x, [left, p[k], right])
        assert np.allclose(mu[:, k], ref, atol=1e-12)


def test_non_uniform_partition_and_locate():
    Q = TriangularPartition((0.0, 1.0, 3.0), ("a", "b", "c"))
    assert np.allclose(Q.membership(np.array(2.0)), [0.0, 0.5, 0.5])
    k, f = Q.locate(np.array([0.5, 2.0, 3.0]))
    assert k.tolist() == [0, 1, 1] and np.allclose(f, [0.5, 0.5, 1.0])


def test_batch_shapes():
    assert P.membership(np.zeros((4, 3))).shape == (4, 3, 7)


@pytest.mark.parametrize("peaks", [(0.0,), (1.0, 0.0), (0.0, np.nan)])
def test_bad_peaks(peaks):
    with pytest.raises(InputError, match="peaks"):
        TriangularPartition(peaks, tuple("abcdefg"[: len(peaks)]))
