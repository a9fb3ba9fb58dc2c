import numpy as np
import pytest

from afstik.errors import InputError
from afstik.kinematics import planar2
from afstik.uncertainty import Uncertainty


def test_plant_lengths_offsets_and_tool():
    u = Uncertainty(link_errors=(0.05, -0.1), tool_extension=0.2, joint_offsets=(0.01, 0.02))
    p = u.plant(planar2())
    assert p.a.tolist() == pytest.approx([1.05, 1.1])
    q = np.array([0.3, 0.4])
    assert np.allclose(p.fk(q), planar2(1.05, 1.1).fk(q + [0.01, 0.02]))


def test_exact_by_default():
    u = Uncertainty()
    arm = planar2()
    assert u.is_exact and u.model(arm) is arm and u.noise(10, 2) is None


def test_perturbed_jacobian_is_seeded():
    arm = planar2()
    a = Uncertainty(jacobian_error=0.1, seed=1).model(arm)
    b = Uncertainty(jacobian_error=0.1, seed=1).model(arm)
    q = np.array([0.3, 1.0])
    assert np.array_equal(a.jacobian(q), b.jacobian(q))
    assert not np.allclose(a.jacobian(q), arm.jacobian(q))
    assert np.array_equal(a.fk(q), arm.fk(q))


def test_noise_is_seeded_and_scaled():
    n1 = Uncertainty(noise_std=1e-3, seed=4).noise(20000, 2)
    n2 = Uncertainty(noise_std=1e-3, seed=4).noise(20000, 2)
    assert np.array_equal(n1, n2)
    assert n1.std() == pytest.approx(1e-3, rel=0.05)


@pytest.mark.parametrize(
    "kwargs,field",
    [
        ({"link_errors": (0.1,)}, "link_errors"),
        ({"link_errors": (-2.0, 0.0)}, "link_errors"),
        ({"joint_offsets": (np.nan, 0.0)}, "joint_offsets"),
    ],
)
def test_bad_plants(kwargs, field):
    with pytest.raises(InputError, match=field):
        Uncertainty(**kwargs).plant(planar2())


@pytest.mark.parametrize(
    "kwargs,field",
    [
        ({"noise_std": -1.0}, "noise_std"),
        ({"jacobian_error": np.inf}, "jacobian_error"),
        ({"seed": 1.5}, "seed"),
    ],
)
def test_bad_settings(kwargs, field):
    with pytest.raises(InputError, match=field):
        Uncertainty(**kwargs)
