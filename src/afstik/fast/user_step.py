"""The compiled controller step for your own loop: `FastStep`.

``make_controller(method, robot, backend="fast")`` (or ``FastStep(controller)``)
gives an object whose [`step`][afstik.fast.user_step.FastStep.step] has the
signature and the result of [`Controller.step`][afstik.controllers.base.Controller.step]:

    qdd = step(q, qd, x_d, xd_d, xdd_d, dt, x=None)        # rad/s^2, eq. (11)

for a URDF robot (Panda, UR5, any URDF), at the cost of one Pinocchio call,
``computeJointJacobiansTimeVariation(model, data, q, qd)`` into the object's own
data, and one compiled call: the same helpers as the compiled URDF run
([`afstik.fast.urdf_step`][afstik.fast.urdf_step]), so the same control law,
inverse and null-space task, equal to the readable step to 1e-9 (tested).
After each step ``x, e, e_dot, kp, kd`` and ``damping`` hold that step's task
coordinates, error, error rate, gains and DLS damping, as the readable
controller's attributes do (``controller.inverse.damping`` for the last).
The CSOSM-AIK integrator persists between steps; `FastStep.reset` clears it.

What compiles is what ``simulate(..., backend="fast")`` compiles for URDF
robots ([`unsupported_reason`][afstik.fast.urdf_loop.unsupported_reason]);
``make_controller(..., backend="fast")`` refuses anything else with one line,
``backend="auto"`` then returns the readable controller.

Example
-------
>>> import numpy as np
>>> from afstik.controllers import make_controller
>>> from afstik.kinematics.urdf import load_robot
>>> robot = load_robot("panda")
>>> step = make_controller("rrbsi-afstik", robot, backend="fast")
>>> q, qd = robot.q_ref.copy(), np.zeros(7)
>>> x_d = robot.fk(q) + [0.01, 0.0, 0.0]
>>> qdd = step.step(q, qd, x_d, np.zeros(3), np.zeros(3), 1e-3)
>>> qdd.shape, bool(abs(step.e[0] - 0.01) < 1e-12)
((7,), True)
"""

from __future__ import annotations

import numpy as np
from numba import njit

from afstik.errors import InputError
from afstik.fast.mujoco_loop import config_reason
from afstik.fast.records import JIT
from afstik.fast.urdf_loop import unsupported_reason
from afstik.fast.urdf_step import (
    _entry_point,
    _measured_x,
    _model_kinematics,
    constrained,
    control_law,
    model_angles,
    prepare_run,
)

__all__ = ["FastStep", "user_step"]


@njit(**JIT)
def user_step(recs, q, qd, x_d, xd_d, xdd_d, dt, x):
    """One controller step on ``recs = (rob, ctl, run)``, Pinocchio's views filled at ``q, qd``.

    ``x``: the measured task coordinates, or an empty array for the model's.
    The command lands in the run's ``qdd``; row 0 of its recording holds
    ``x, e, e_dot, kp, kd`` and the damping.
    """
    rob, ctl, run = recs
    n = q.size
    m = rob.rows.size
    for j in range(n):
        run.q[j] = q[j]
        run.qd[j] = qd[j]
    for i in range(m):
        run.XD[0, i] = x_d[i]
        run.VD[0, i] = xd_d[i]
        run.AD[0, i] = xdd_d[i]
    run.dt = dt
    _model_kinematics(rob, run, n, m)
    if x.size > 0:
        for i in range(m):
            run.x[i] = x[i]
    else:
        _measured_x(rob, run, 0, m)
    return control_law(0, rob, ctl, run)


def _recorded_row(row: int, doc: str) -> property:
    """A read-only property: row ``row`` (x, e, e_dot, kp, kd) of the last step's record."""

    def get(self) -> np.ndarray:
        return self._XE[row, 0].copy()

    return property(get, doc=doc)


class FastStep:
    """A controller's step, compiled: ``qdd = FastStep(ctrl).step(q, qd, x_d, xd_d, xdd_d, dt)``.

    Parameters
    ----------
    controller : Controller
        A controller on a URDF robot that the compiled URDF step supports (see
        the module docstring); its settings are read once, here.

    Attributes
    ----------
    controller : the readable controller it was built from
    model, method : the controller's
    """

    def __init__(self, controller):
        why = unsupported_reason(controller) or config_reason(controller.model)
        if constrained(controller):
            why = "the constrained step (qp) takes its limits from a run: simulate runs it compiled"
        if why:
            raise InputError("backend", "fast", f"auto or python for this controller: {why}")
        self.controller = controller
        self.model = controller.model
        self.method = controller.method
        n, m = self.model.n_joints, self.model.n_axes
        self._n, self._m = n, m
        path = (np.zeros((1, m)), np.zeros((1, m)), np.zeros((1, m)))  # one row each, not shared
        z = path[0]
        q0 = np.zeros(n)
        cr = prepare_run(controller, None, q0, q0, path, None, 1e-3, np.inf, None)
        self._pin = cr.pin
        self._jjtv = cr.pin.computeJointJacobiansTimeVariation
        self._pmodel, self._data = cr.robot.model, cr.data
        self._off, self._qm = cr.offsets, np.empty(n)  # a model with joint offsets: q - delta
        self._recs = (cr.rob, cr.ctl, cr.run)
        self._qdd, self._w = cr.state["qdd"], cr.state["w_int"]
        self._XE, self._LAM = cr.rec.XE, cr.rec.LAM
        self._none = np.zeros(0)
        self._call = _entry_point(user_step, (self._recs, q0, q0, z[0], z[0], z[0], 1e-3, z[0]))
        self.reset()

    def reset(self) -> None:
        """Clear the integrator state (CSOSM-AIK's ``w``) before a new run."""
        self._w[:] = 0.0
        self._XE[:] = 0.0
        self._LAM[:] = 0.0

    def step(self, q, qd, x_d, xd_d, xdd_d, dt, x=None) -> np.ndarray:
        """One control step: the joint acceleration ``qdd`` (rad/s^2, a new array).

        ``q, qd`` (n,): rad, rad/s; ``x_d, xd_d, xdd_d`` (m,): the desired task
        position (m, rad), velocity and acceleration; ``dt`` (s); ``x`` (m,),
        optional: the measured task coordinates (default the model's ``k(q)``).
        """
        f = np.ascontiguousarray
        n, m = self._n, self._m
        q, qd = f(q, dtype=float), f(qd, dtype=float)
        x_d, xd_d, xdd_d = f(x_d, dtype=float), f(xd_d, dtype=float), f(xdd_d, dtype=float)
        x = self._none if x is None else f(x, dtype=float)
        if q.shape != (n,) or qd.shape != (n,):
            raise InputError("q, qd", (q.shape, qd.shape), f"arrays of shape ({n},)")
        if x_d.shape != (m,) or xd_d.shape != (m,) or xdd_d.shape != (m,) or x.size not in (0, m):
            raise InputError("x_d, xd_d, xdd_d, x", x_d.shape, f"arrays of shape ({m},)")
        self._jjtv(self._pmodel, self._data, model_angles(self._off, q, self._qm), qd)
        self._call(self._recs, q, qd, x_d, xd_d, xdd_d, float(dt), x)
        return self._qdd.copy()

    x = _recorded_row(0, "Task coordinates the last step used (m, rad).")
    e = _recorded_row(1, "Task error of the last step (eq. 7; m, rad).")
    e_dot = _recorded_row(2, "Task error rate of the last step (eq. 8; per s).")
    kp = _recorded_row(3, "Proportional gains of the last step (1/s^2).")
    kd = _recorded_row(4, "Derivative gains of the last step (1/s).")

    @property
    def damping(self) -> float:
        """DLS damping of the last step (0 with the exact inverse)."""
        return float(self._LAM[0])

    def __repr__(self) -> str:
        return f"FastStep({self.controller.describe()})"
