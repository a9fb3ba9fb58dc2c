"""The named robustness scenarios: the set's groups, reachability, singular paths, planar IK."""

import numpy as np
import pytest

from afstik.paths.planar import check_reachable
from afstik.sim.simulator import sample_times
from afstik.studies.scenarios import SCENARIOS, describe_scenarios, planar_ik


def test_scenario_set_covers_every_group():
    groups = {sc.group for sc in SCENARIOS.values()}
    assert {"uncertainty", "noise", "tool", "singular", "refused", "saturation", "delay"} <= groups
    limited = [sc for sc in SCENARIOS.values() if sc.group in ("saturation", "delay")]
    assert {sc.robot for sc in limited} == {"planar2", "planar3"}
    assert all((sc.actuator_limits() is not None) == (sc.group == "saturation") for sc in limited)
    assert all((sc.delay_steps > 0) == (sc.group == "delay") for sc in limited)
    assert {sc.robot for sc in SCENARIOS.values()} == {"planar2", "planar3"}
    singular = [sc for sc in SCENARIOS.values() if sc.group == "singular"]
    assert all(sc.inverses == ("dls", "exact") for sc in singular)
    assert any("through" in sc.name for sc in singular) and any(
        "near" in sc.name for sc in singular
    )
    assert len(describe_scenarios().splitlines()) == len(SCENARIOS)


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_scenarios_reachable_on_the_true_robot_unless_refused(name):
    sc = SCENARIOS[name]
    plant = sc.uncertainty.plant(sc.model())
    t = sample_times(1e-3, sc.duration)
    if sc.group == "refused":
        with pytest.raises(Exception, match="leaves the workspace"):
            check_reachable(plant, sc.path, t)
    else:
        check_reachable(plant, sc.path, t)
        q0, qd0 = sc.initial_state()
        x0, v0, _ = sc.path.evaluate(np.array([0.0]))
        if sc.q0 is None:  # starts on the nominal path, moving with it
            arm = sc.model()
            assert np.allclose(arm.fk(q0), x0[0], atol=1e-9)
            assert np.allclose(arm.jacobian(q0) @ qd0, v0[0], atol=1e-9)


def test_singular_paths_are_singular():
    """The 'through' paths reach sigma_min(J) ~ 0 on the nominal arm; 'near' ones get close."""
    for name, lo, hi in [
        ("p2-through-base", 0, 1e-6),
        ("p3-through-wrist", 0, 1e-6),
        ("p2-near-base", 1e-3, 0.05),
        ("p2-near-reach", 1e-3, 0.05),
        ("p3-near-wrist", 1e-3, 0.05),
    ]:
        sc = SCENARIOS[name]
        arm = sc.model()
        t = sample_times(1e-3, sc.duration)
        x = sc.path.evaluate(t)[0]
        elbow = -1 if name == "p2-through-base" else 1
        smin = min(
            np.linalg.svd(arm.jacobian(planar_ik(arm, xk, elbow)), compute_uv=False)[-1]
            for xk in x[::10]
        )
        assert lo <= smin <= hi, (name, smin)


def test_planar_ik_round_trip():
    sc = SCENARIOS["p3-exact"]
    arm = sc.model()
    for x in sc.path.evaluate(np.linspace(0, 10, 7))[0]:
        for elbow in (1, -1):
            assert np.allclose(arm.fk(planar_ik(arm, x, elbow)), x)
