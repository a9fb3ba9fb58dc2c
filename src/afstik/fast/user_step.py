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

With the constrained step (``inverse=ConstrainedStep(limits)``, the limits
given, since there is no run to take them from) the call is the compiled
QP step of [`afstik.fast.qp_step`][afstik.fast.qp_step] on one sample, DAQP
included and warm-started from the previous call; the task coordinates are
then the model's (``x`` must be None).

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

from afstik.errors import InputError
from afstik.fast.jit import JIT, compiled
from afstik.fast.mujoco_loop import config_reason
from afstik.fast.qp_step import QPRun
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

__all__ = ["FastStep", "set_dt", "user_step"]


@compiled(JIT)
def user_step(recs, dt, measured):
    """One controller step on ``recs = (rob, ctl, run)``, Pinocchio's views filled at ``q, qd``.

    The inputs are already in the run's own arrays (``q``, ``qd``, row 0 of the
    path, and ``x`` when ``measured``; otherwise the model's ``x`` is used), so
    that the call passes no array: numba wraps every array argument from Python
    in a record it allocates, and this call allocates nothing. The command
    lands in the run's ``qdd``; row 0 of its recording holds ``x, e, e_dot,
    kp, kd`` and the damping.
    """
    rob, ctl, run = recs
    n = run.q.size
    m = rob.rows.size
    run.dt = dt
    _model_kinematics(rob, run, n, m)
    if not measured:
        _measured_x(rob, run, 0, m)
    return control_law(0, rob, ctl, run)


@compiled(JIT)
def set_dt(run, dt):
    """The period (s) of the next step of ``run`` (the constrained step reads it from the run)."""
    run.dt = dt


def _recorded_row(row: int, doc: str) -> property:
    """A read-only property: row ``row`` (x, e, e_dot, kp, kd) of the last step's record."""

    def get(self) -> np.ndarray:
        return self._XE[row, 0].copy()

    return property(get, doc=doc)


def filtered_reason(controller) -> str:
    """Why `FastStep` refuses ``controller``: a filtered fuzzy supervisor, or ``""``.

    The compiled step packs the filters' factors ``1 - exp(-dt / tau)`` for one
    period, and a user's loop may change ``dt`` from call to call; the readable
    controller computes them at every step.
    """
    spec = getattr(getattr(controller, "supervisor", None), "spec", None)
    if spec is not None and spec.filtered:
        return "a filtered fuzzy supervisor (tau_in, tau_gain) has no compiled user step"
    return ""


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
        why = why or filtered_reason(controller)
        qp = controller.inverse if constrained(controller) else None
        if qp is not None and qp.from_run:
            why = (
                "a constrained step (qp) built without limits takes a run's; for your own "
                "loop build it with its limits, ConstrainedStep(limits)"
            )
        if why:
            raise InputError("backend", "fast", f"auto or python for this controller: {why}")
        self.controller = controller
        self.model = controller.model
        self.method = controller.method
        n, m = self.model.n_joints, self.model.n_axes
        self._n, self._m = n, m
        path = (np.zeros((1, m)), np.zeros((1, m)), np.zeros((1, m)))  # one row each, not shared
        q0 = np.zeros(n)
        cr = prepare_run(controller, None, q0, q0, path, None, 1e-3, np.inf, None)
        # the inputs of a step are copied into the run's own arrays (one row of the path)
        self._q, self._qd, self._x = cr.state["q"], cr.state["qd"], cr.state["x"]
        self._xd, self._vd, self._ad = (a[0] for a in path)
        self._pin = cr.pin
        self._jjtv = cr.pin.computeJointJacobiansTimeVariation
        self._pmodel, self._data = cr.robot.model, cr.data
        self._off, self._qm = cr.offsets, np.empty(n)  # a model with joint offsets: q - delta
        self._recs = (cr.rob, cr.ctl, cr.run)
        self._qdd, self._w = cr.state["qdd"], cr.state["w_int"]
        self._XE, self._LAM = cr.rec.XE, cr.rec.LAM
        self._call = _entry_point(user_step, (self._recs, 1e-3, False))
        self._qp = None
        if qp is not None:  # the compiled constrained step, one sample's records
            self._qp = QPRun(qp, cr, 1, integrate=False)
            self._qp_call = self._qp.command(cr)
            self._set_dt = _entry_point(set_dt, (cr.run, 1e-3))
        self.reset()

    def reset(self) -> None:
        """Clear the integrator state (CSOSM-AIK's ``w``, the QP's warm start) before a new run."""
        self._w[:] = 0.0
        self._XE[:] = 0.0
        self._LAM[:] = 0.0
        if self._qp is not None:
            self._qp.arrays["warm"][0] = 0

    def step(self, q, qd, x_d, xd_d, xdd_d, dt, x=None, out=None) -> np.ndarray:
        """One control step: the joint acceleration ``qdd`` (rad/s^2).

        ``q, qd`` (n,): rad, rad/s; ``x_d, xd_d, xdd_d`` (m,): the desired task
        position (m, rad), velocity and acceleration; ``dt`` (s); ``x`` (m,),
        optional: the measured task coordinates (default the model's ``k(q)``).
        ``out`` (n,), optional: a float64 array the command is written into and
        returned, so that a real-time loop allocates nothing per call
        (docs/performance.md, "The step in your own loop"); without it, a new
        array.
        """
        n, m = self._n, self._m
        if np.shape(q) != (n,) or np.shape(qd) != (n,):
            raise InputError("q, qd", (np.shape(q), np.shape(qd)), f"arrays of shape ({n},)")
        shapes = (np.shape(x_d), np.shape(xd_d), np.shape(xdd_d))
        if shapes != ((m,),) * 3 or (x is not None and np.shape(x) != (m,)):
            raise InputError("x_d, xd_d, xdd_d, x", shapes[0], f"arrays of shape ({m},)")
        # copies into the run's arrays: no array crosses into the compiled call
        np.copyto(self._q, q)
        np.copyto(self._qd, qd)
        np.copyto(self._xd, x_d)
        np.copyto(self._vd, xd_d)
        np.copyto(self._ad, xdd_d)
        if x is not None:
            np.copyto(self._x, x)
        qm = model_angles(self._off, self._q, self._qm)
        self._jjtv(self._pmodel, self._data, qm, self._qd)
        if self._qp is None:
            self._call(self._recs, float(dt), x is not None)
        else:
            if x is not None:
                raise InputError("x", "given", "None with the constrained step (qp)")
            self._set_dt(self._recs[2], float(dt))
            self._qp_call(0, *self._recs)
        if out is None:
            return self._qdd.copy()
        if not (isinstance(out, np.ndarray) and out.shape == (n,) and out.dtype == np.float64):
            raise InputError("out", getattr(out, "shape", out), f"a float64 array of shape ({n},)")
        out[:] = self._qdd
        return out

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
