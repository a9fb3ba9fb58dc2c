"""The kinematic plant: the exact zero-order hold the simulator has always used."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from afstik import make_controller, planar2
from afstik.paths.planar import FigureEight
from afstik.plants import KinematicPlant, Plant
from afstik.sim.simulator import simulate

finite = st.floats(-10, 10, allow_nan=False)


@given(st.lists(finite, min_size=6, max_size=6), st.floats(1e-5, 0.1))
def test_step_is_the_exact_zero_order_hold(v, dt):
    q, qd, qdd = (np.array(v[i : i + 2]) for i in (0, 2, 4))
    q1, qd1 = KinematicPlant().step(q, qd, qdd, dt)
    # Exact integration of a constant acceleration over dt.
    assert np.allclose(q1, q + qd * dt + qdd * dt**2 / 2, rtol=1e-13, atol=1e-13)
    assert np.allclose(qd1, qd + qdd * dt, rtol=1e-13, atol=1e-13)


def test_explicit_kinematic_plant_is_bit_identical_to_the_default():
    arm, q0 = planar2(), np.array([0.0, 0.9 * np.pi])
    runs = []
    for plant in (None, KinematicPlant(), KinematicPlant(arm)):
        ctrl = make_controller("rrbsi-afstik", arm)
        runs.append(simulate(ctrl, FigureEight(), q0, duration=0.5, plant=plant, backend="python"))
    for r in runs[1:]:
        assert np.array_equal(r.q, runs[0].q) and np.array_equal(r.e, runs[0].e)
        assert r.tau is None and r.torque == {}
    assert "plant" not in runs[0].meta


def test_a_custom_plant_drives_the_loop():
    class Sluggish(Plant):
        """Realises half the commanded acceleration."""

        name = "sluggish"

        def step(self, q, qd, qdd, dt):
            return KinematicPlant().step(q, qd, 0.5 * qdd, dt)

    arm, q0 = planar2(), np.array([0.3, 1.2])
    ref = simulate(make_controller("cik", arm), FigureEight(), q0, duration=0.3)
    slow = simulate(make_controller("cik", arm), FigureEight(), q0, duration=0.3, plant=Sluggish())
    assert slow.meta["backend"] == "python" and slow.meta["plant"] == "sluggish"
    assert np.abs(slow.e[-1]).max() > np.abs(ref.e[-1]).max()
