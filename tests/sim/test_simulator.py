import numpy as np
import pytest

from afstik.controllers import Controller, make_controller
from afstik.errors import InputError
from afstik.kinematics import planar2
from afstik.paths.planar import Circle, FigureEight
from afstik.sim.simulator import sample_times, simulate


class ConstantAcceleration(Controller):
    """Test double: ignores the error and commands qdd = c."""

    method = "constant"

    def __init__(self, model, c):
        self.c = np.asarray(c, dtype=float)
        super().__init__(model, "exact")

    def feedback(self, e, e_dot, dt):
        return np.zeros_like(e)

    def step(self, q, qd, x_d, xd_d, xdd_d, dt, x=None):
        super().step(q, qd, x_d, xd_d, xdd_d, dt, x)
        return self.c


def test_zero_order_hold_is_exact_for_constant_acceleration():
    arm = planar2()
    c = np.array([0.5, -0.25])
    res = simulate(
        ConstantAcceleration(arm, c),
        Circle(),
        [0.3, 1.2],
        qd0=[0.1, 0.0],
        dt=0.01,
        duration=1.0,
        check_reach=False,
    )
    t = res.t[:, None]
    assert np.allclose(res.q, [0.3, 1.2] + np.array([0.1, 0.0]) * t + 0.5 * c * t**2, atol=1e-12)
    assert np.allclose(res.qd, [0.1, 0.0] + c * t, atol=1e-12)


def test_samples_and_columns():
    res = simulate(
        make_controller("cik", planar2()), FigureEight(), [0, 0.9 * np.pi], dt=0.001, duration=0.05
    )
    assert res.n_samples == 51 and res.t[-1] == pytest.approx(0.05)
    header, data = res.columns()
    assert header == [
        "t",
        "q1",
        "q2",
        "qd1",
        "qd2",
        "xd_x",
        "x_x",
        "e_x",
        "kp_x",
        "kd_x",
        "xd_y",
        "x_y",
        "e_y",
        "kp_y",
        "kd_y",
    ]
    assert data.shape == (51, 15)
    assert np.allclose(res.e, res.x_d - res.x)


def test_divergence_stops_and_keeps_partial_result():
    arm = planar2()
    res = simulate(
        ConstantAcceleration(arm, [1e6, 0.0]),
        Circle(),
        [0.3, 1.2],
        dt=0.01,
        duration=5.0,
        error_bound=1.0,
    )
    assert res.status == "diverged"
    assert "exceeds the error bound" in res.reason and "t = " in res.reason
    assert 1 < res.n_samples < 501
    assert len(res.q) == len(res.t) == len(res.kp)


def test_too_large_a_step_diverges_cleanly():
    """Kd dt > 2 makes the explicit loop unstable: reported, not raised."""
    res = simulate(
        make_controller("cik", planar2()), FigureEight(), [0, 0.9 * np.pi], dt=0.01, duration=5.0
    )
    assert res.status == "diverged" and res.n_samples < 501


def test_non_finite_command_is_divergence():
    arm = planar2()
    res = simulate(
        ConstantAcceleration(arm, [np.inf, 0.0]), Circle(), [0.3, 1.2], dt=0.01, duration=1.0
    )
    assert res.status == "diverged" and "qdd is not finite" in res.reason
    assert res.n_samples == 1


def test_singular_start_exact_vs_dls():
    """Folded arm at the base, where the figure-eight starts: J is singular."""
    arm = planar2()
    q0 = [np.pi / 2, np.pi]
    dls = simulate(make_controller("cik", arm, "dls"), FigureEight(), q0, duration=1.0)
    assert dls.status == "ok" and dls.damping[0] > 0
    assert np.abs(dls.e[-100:]).max() < 0.05
    exact = simulate(make_controller("cik", arm, "exact"), FigureEight(), q0, duration=1.0)
    assert exact.status == "diverged"
    assert "singular" in exact.reason or "not finite" in exact.reason or "bound" in exact.reason


@pytest.mark.parametrize(
    "kwargs,field",
    [
        ({"dt": 0.0}, "dt"),
        ({"dt": np.nan}, "dt"),
        ({"duration": -1.0}, "duration"),
        ({"q0": [1.0]}, "q0"),
        ({"q0": [np.inf, 0.0]}, "q0"),
        ({"error_bound": 0}, "error_bound"),
        ({"duration": 1e-5}, "duration"),
    ],
)
def test_bad_arguments(kwargs, field):
    args = {"q0": [0.0, 0.9 * np.pi], "dt": 1e-3, "duration": 0.1} | kwargs
    q0 = args.pop("q0")
    with pytest.raises(InputError, match=field):
        simulate(make_controller("cik", planar2()), FigureEight(), q0, **args)


def test_sample_times():
    t = sample_times(1e-3, 12 * np.pi)
    assert len(t) == round(12 * np.pi / 1e-3) + 1 and t[1] == 1e-3
