"""The compiled step for users' own loops (afstik.fast.user_step.FastStep) vs Controller.step."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pinocchio")

from afstik import planar2  # noqa: E402
from afstik.controllers import make_controller  # noqa: E402
from afstik.controllers.base import Controller  # noqa: E402
from afstik.controllers.nullspace import JointCentring  # noqa: E402
from afstik.errors import InputError  # noqa: E402
from afstik.fast.user_step import FastStep  # noqa: E402
from afstik.kinematics.urdf import load_robot  # noqa: E402

TOL = 1e-9


@pytest.fixture(scope="module")
def robots():
    return {task: load_robot("panda", task=task) for task in ("position", "pose")}


def states(robot, count, seed=0):
    """Random states near the reference posture and targets near its frame."""
    rng = np.random.default_rng(seed)
    m = robot.n_axes
    x0 = robot.fk(robot.q_ref)
    for _ in range(count):
        q = robot.q_ref + 0.3 * rng.standard_normal(robot.n_joints)
        qd = 0.5 * rng.standard_normal(robot.n_joints)
        yield q, qd, x0 + 0.05 * rng.standard_normal(m), rng.standard_normal(m), \
            rng.standard_normal(m)  # fmt: skip


@pytest.mark.parametrize("task", ["position", "pose"])
@pytest.mark.parametrize("method", ["cik", "csosm-aik", "rrbsi-afstik", "afstik"])
def test_fast_step_equals_readable(robots, task, method):
    robot = robots[task]
    slow = make_controller(method, robot)
    fast = make_controller(method, robot, backend="fast")
    assert isinstance(fast, FastStep) and isinstance(slow, Controller)
    for i, (q, qd, x_d, xd_d, xdd_d) in enumerate(states(robot, 25)):
        x = None if i % 3 else robot.fk(q) + 1e-3  # a measured x every third step
        a = fast.step(q, qd, x_d, xd_d, xdd_d, 1e-3, x=x)
        b = slow.step(q, qd, x_d, xd_d, xdd_d, 1e-3, x=x)
        np.testing.assert_allclose(a, b, rtol=0, atol=TOL * max(1.0, np.abs(b).max()))
        for f in ("x", "e", "e_dot", "kp", "kd"):
            np.testing.assert_allclose(getattr(fast, f), getattr(slow, f), rtol=0, atol=TOL)
        assert abs(fast.damping - slow.inverse.damping) <= TOL
    fast.reset()
    slow.reset()
    q, qd, x_d, xd_d, xdd_d = next(states(robot, 1, seed=5))
    a, b = fast.step(q, qd, x_d, xd_d, xdd_d, 2e-3), slow.step(q, qd, x_d, xd_d, xdd_d, 2e-3)
    np.testing.assert_allclose(a, b, rtol=0, atol=TOL * max(1.0, np.abs(b).max()))


def test_fast_step_with_null_space_and_exact_inverse(robots):
    robot = robots["position"]
    slow = make_controller("cik", robot, inverse="exact")
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    slow.secondary = JointCentring(lo, hi, kp=20.0, kd=5.0)
    fast = FastStep(slow)
    for q, qd, x_d, xd_d, xdd_d in states(robot, 10, seed=2):
        a = fast.step(q, qd, x_d, xd_d, xdd_d, 1e-3)
        b = slow.step(q, qd, x_d, xd_d, xdd_d, 1e-3)
        np.testing.assert_allclose(a, b, rtol=0, atol=TOL * max(1.0, np.abs(b).max()))


def test_backends_of_make_controller(robots):
    arm = planar2()
    with pytest.raises(InputError, match="not a URDF robot"):
        make_controller("cik", arm, backend="fast")
    assert isinstance(make_controller("cik", arm, backend="auto"), Controller)
    assert isinstance(make_controller("cik", robots["position"], backend="auto"), FastStep)
    with pytest.raises(InputError, match="backend"):
        make_controller("cik", arm, backend="numba")
    fast = make_controller("cik", robots["position"], backend="fast")
    with pytest.raises(InputError, match="shape"):
        fast.step(np.zeros(6), np.zeros(7), np.zeros(3), np.zeros(3), np.zeros(3), 1e-3)


def test_docstring_example():
    import doctest

    import afstik.fast.user_step as mod

    failures, attempted = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert failures == 0 and attempted > 0
