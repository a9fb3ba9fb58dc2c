import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from afstik.controllers.inverse import DampedLeastSquares, ExactInverse, make_inverse
from afstik.errors import InputError
from afstik.kinematics import planar2


def test_dls_is_exact_away_from_singularities(rng):
    J = planar2().jacobian([0.3, 1.4])
    b = rng.normal(size=2)
    dls = DampedLeastSquares(eps=0.05, lambda_max=0.05)
    assert np.allclose(dls.solve(J, b), np.linalg.solve(J, b))
    assert dls.damping == 0.0


@given(st.floats(0.0, 0.2))
def test_variable_damping_law(smin):
    dls = DampedLeastSquares(eps=0.1, lambda_max=0.3)
    expected = (1 - (smin / 0.1) ** 2) * 0.09 if smin < 0.1 else 0.0
    assert dls.damping_for(smin) == pytest.approx(expected)


def test_dls_bounded_at_singularity():
    J = planar2().jacobian([0.2, np.pi])
    b = np.array([1.0, 1.0])
    qdd = DampedLeastSquares(eps=0.05, lambda_max=0.05).solve(J, b)
    assert np.all(np.isfinite(qdd)) and np.linalg.norm(qdd) < 1e3
    with pytest.raises(np.linalg.LinAlgError):
        ExactInverse().solve(np.array([[1.0, 1.0], [1.0, 1.0]]), b)


def test_redundant_and_tall_jacobians(rng):
    J = rng.normal(size=(2, 4))
    b = rng.normal(size=2)
    for inv in (ExactInverse(), DampedLeastSquares()):
        x = inv.solve(J, b)
        assert np.allclose(J @ x, b)
        assert np.allclose(x, np.linalg.pinv(J) @ b)
    T = rng.normal(size=(4, 2))
    x = DampedLeastSquares().solve(T, b := rng.normal(size=4))
    assert np.allclose(x, np.linalg.lstsq(T, b, rcond=None)[0])


def test_make_inverse_errors():
    with pytest.raises(InputError, match="inverse"):
        make_inverse("svd")
    with pytest.raises(InputError, match="dls_eps"):
        make_inverse("dls", eps=0.0)
