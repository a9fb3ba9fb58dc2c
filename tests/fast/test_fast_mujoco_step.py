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


def test_filtered_supervisor_stays_readable_in_a_user_loop(robots):
    """The user step packs one dt; a filtered supervisor's factors depend on it."""
    robot = robots["position"]
    with pytest.raises(InputError, match="filtered fuzzy supervisor"):
        make_controller("rrbsi-afstik", robot, tau_in=0.01, backend="fast")
    auto = make_controller("rrbsi-afstik", robot, tau_gain=0.01, backend="auto")
    assert isinstance(auto, Controller)


def test_docstring_example():
    import doctest

    import afstik.fast.user_step as mod

    failures, attempted = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert failures == 0 and attempted > 0


def test_out_receives_the_command_and_is_checked(robots):
    robot = robots["position"]
    fast = make_controller("rrbsi-afstik", robot, backend="fast")
    q, qd, x_d, xd_d, xdd_d = next(states(robot, 1, seed=3))
    new = fast.step(q, qd, x_d, xd_d, xdd_d, 1e-3)
    fast.reset()
    out = np.full(robot.n_joints, np.nan)
    got = fast.step(q, qd, x_d, xd_d, xdd_d, 1e-3, out=out)
    assert got is out
    np.testing.assert_array_equal(out, new)
    for bad in (np.zeros(6), np.zeros(7, dtype=np.float32), [0.0] * 7):
        with pytest.raises(InputError, match="^out: "):
            fast.step(q, qd, x_d, xd_d, xdd_d, 1e-3, out=bad)


CHILD = """
import numpy as np
from numba.core.runtime import rtsys
from afstik.controllers import make_controller
from afstik.kinematics.urdf import load_robot

from afstik.constraints import ConstrainedStep
from afstik.constraints.binding import run_limits
from afstik.sim.limits import JointLimits

robot = load_robot("panda")
out = np.zeros(7)
limits = run_limits(7, joint_limits=JointLimits.from_robot(robot, "enforce"))
for method in ("cik", "rrbsi-afstik", "qp"):
    if method == "qp":
        step = make_controller("cik", robot, ConstrainedStep(limits), backend="fast")
    else:
        step = make_controller(method, robot, backend="fast")
    q, qd, x_d, z = robot.q_ref.copy(), np.zeros(7), robot.fk(robot.q_ref) + 0.01, np.zeros(3)
    step.step(q, qd, x_d, z, z, 1e-3, out=out)
    before = rtsys.get_allocation_stats()
    for _ in range(200):
        step.step(q, qd, x_d, z, z, 1e-3, out=out)
        step.step(q, qd, x_d, z, z, 1e-3, x=None if method == "qp" else x_d, out=out)
    after = rtsys.get_allocation_stats()
    print(method, after.alloc - before.alloc, after.free - before.free)
"""


@pytest.mark.compiler
def test_the_compiled_call_allocates_nothing():
    """numba's runtime statistics (only on at start-up, hence a child) count no allocation."""
    import os
    import subprocess
    import sys

    env = dict(os.environ, NUMBA_NRT_STATS="1")
    done = subprocess.run(
        [sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split("\n")[:3] == ["cik 0 0", "rrbsi-afstik 0 0", "qp 0 0"], done.stdout


def test_fast_step_with_the_constrained_step(robots):
    from afstik.constraints import ConstrainedStep
    from afstik.constraints.binding import run_limits
    from afstik.sim.limits import JointLimits

    robot = robots["position"]
    limits = lambda: run_limits(7, joint_limits=JointLimits.from_robot(robot, "enforce"))  # noqa: E731
    slow = make_controller("rrbsi-afstik", robot, inverse=ConstrainedStep(limits()))
    fast = make_controller("rrbsi-afstik", robot, inverse=ConstrainedStep(limits()), backend="fast")
    assert isinstance(fast, FastStep)
    for q, qd, x_d, xd_d, xdd_d in states(robot, 40, seed=7):
        a = fast.step(q, qd, x_d, xd_d, xdd_d, 1e-3)
        b = slow.step(q, qd, x_d, xd_d, xdd_d, 1e-3)
        np.testing.assert_allclose(a, b, rtol=0, atol=TOL * max(1.0, np.abs(b).max()))
    # the limits bound: the comparison covers active rows, not only delta = 0
    assert sum(slow.inverse.report()["active_rows"].values()) > 0
    with pytest.raises(InputError, match="^x: "):
        fast.step(q, qd, x_d, xd_d, xdd_d, 1e-3, x=x_d)
    with pytest.raises(InputError, match="ConstrainedStep\\(limits\\)"):
        make_controller("cik", robot, inverse="qp", backend="fast")
