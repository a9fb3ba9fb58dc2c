"""A velocity-level IK peer and the joint-space computed-torque layer that tracks it.

Each period ``k`` the peer's IK, at its own reference configuration ``q_ref_k``
(not the measured ``q``), solves one QP for the joint velocity ``v_k`` (rad/s)
that moves the task frame towards the path's next sample

    x_next = x_d + dt xd_d + dt^2 / 2 xdd_d          (m; x_d(t_k+1) to O(dt^3))

with a FrameTask of gain ``task_gain`` (``alpha`` in (0, 1], the fraction of
the task error the step removes: 1 reaches ``x_next`` in one period) and a
PostureTask towards the start posture. The reference is integrated and tracked:

    qdd_k       = (v_k - v_k-1) / dt + Kd (v_k - qd_k) + Kp (q_ref_k - q_k)     (rad/s^2)
    q_ref_k+1   = q_ref_k + dt v_k,     q_ref_0 = q_0,  v_-1 = 0

with ``Kp`` in 1/s^2 and ``Kd`` in 1/s (joint space; their defaults, 1e4 and
200, are critically damped at omega = 100 rad/s). ``q_0`` is the first measured
configuration after [`reset`][afstik.peers.base.VelocityIK.reset]. The
controller's ``e``, ``e_dot`` are afstik's task error and rate (eqs. 7, 8) of
the measured state, recorded for the metrics; they do not feed the command.

Example
-------
>>> import numpy as np
>>> from afstik.kinematics.urdf import load_robot
>>> panda = load_robot("panda")
>>> from afstik.peers import make_peer
>>> ctrl = make_peer("pink", panda, task_gain=1.0, kp=1e4, kd=200.0)
>>> x_d = panda.fk(panda.q_ref)
>>> qdd = ctrl.step(panda.q_ref, np.zeros(7), x_d, np.zeros(3), np.zeros(3), 1e-3)
>>> bool(np.abs(qdd).max() < 1e-6)    # on the path, at rest: nothing to do
True
"""

from __future__ import annotations

from abc import abstractmethod

import numpy as np

from afstik.controllers.base import Controller
from afstik.controllers.inverse import Inverse
from afstik.errors import AfstikError, InputError, check_choice, check_positive

__all__ = ["VelocityIK", "PeerSolver", "PEERS", "DEFAULT_GAINS", "POSITION_COST",
           "ORIENTATION_COST", "POSTURE_COST", "SOLVER", "require_peer"]  # fmt: skip

#: The peer libraries, in the order ``afstik tune`` lists them.
PEERS = ("pink", "mink")
#: The untuned peer: the libraries' default task gain, the joint layer's critically damped gains.
DEFAULT_GAINS = {"task_gain": 1.0, "kp": 1e4, "kd": 200.0}
#: Task weights of both peers: position only (afstik's URDF position task is x, y, z),
#: pink's README value for the posture; every other setting is the library's default.
POSITION_COST, ORIENTATION_COST, POSTURE_COST = 1.0, 0.0, 1e-3
#: The QP solver of both peers.
SOLVER = "daqp"
_MODULES = {"pink": "pink", "mink": "mink"}


def require_peer(name: str):
    """The peer library ``name`` (imported), or a one-line error naming the extra."""
    import importlib

    check_choice("peer", name, PEERS)
    try:
        importlib.import_module(_MODULES[name])
        importlib.import_module("daqp")
    except ImportError:
        raise AfstikError(f'the {name} peer needs the peers extra: pip install ".[peers]" '
                          "(pin-pink, mink, daqp)") from None  # fmt: skip
    return importlib.import_module(_MODULES[name])


class PeerSolver(Inverse):
    """What the loop records as the controller's inverse: the peer's QP (no damping; the
    peer's ``step`` never calls ``solve``)."""

    def __init__(self, library: str):
        self.name = library

    def __repr__(self) -> str:
        return f"{self.name} solve_ik ({SOLVER})"


class VelocityIK(Controller):
    """A velocity-level IK peer with the joint-space computed-torque layer (module docstring).

    Parameters
    ----------
    model : URDFRobot
        The controller's nominal model, a position task (3 axes, m).
    task_gain : float
        The FrameTask gain ``alpha`` in (0, 1] (dimensionless).
    kp, kd : float
        The joint layer's gains (1/s^2, 1/s), > 0.

    Notes
    -----
    Subclasses give [`start`][afstik.peers.base.VelocityIK.start] (set up the IK at
    ``q_0``) and [`velocity`][afstik.peers.base.VelocityIK.velocity].
    """

    method = "velocity-ik"

    def __init__(self, model, task_gain: float = 1.0, kp: float = 1e4, kd: float = 200.0):
        if getattr(model, "task", "position") != "position" or model.n_axes != 3:
            raise InputError("task", getattr(model, "task", model.n_axes),
                             f"position (the {self.method} peer tracks a point)")  # fmt: skip
        g = check_positive("task_gain", task_gain)
        if g > 1.0:
            raise InputError("task_gain", task_gain, "a number in (0, 1]")
        self.task_gain = g
        self.kp_joint = check_positive("kp", kp)
        self.kd_joint = check_positive("kd", kd)
        super().__init__(model, PeerSolver(self.method))
        self.kp = np.full(3, self.kp_joint)
        self.kd = np.full(3, self.kd_joint)

    def reset(self) -> None:
        """Forget the reference: the next step starts it at the measured ``q``."""
        self.q_ref: np.ndarray | None = None
        self.v_prev: np.ndarray | None = None

    def feedback(self, e: np.ndarray, e_dot: np.ndarray, dt: float) -> np.ndarray:
        """No task-space feedback term (the IK and the joint layer replace it): zeros."""
        return np.zeros_like(e)

    @abstractmethod
    def start(self, q0: np.ndarray) -> None:
        """Set up the IK at the reference configuration ``q0`` (rad); posture target ``q0``."""

    @abstractmethod
    def velocity(self, x_next: np.ndarray, dt: float) -> np.ndarray:
        """``v_k`` (rad/s) towards ``x_next`` (m) from ``q_ref_k``; integrates the IK's
        configuration to ``q_ref_k+1``."""

    def step(self, q, qd, x_d, xd_d, xdd_d, dt, x=None) -> np.ndarray:
        """One period: ``qdd_k`` (rad/s^2) from the measured ``q`` (rad), ``qd`` (rad/s)."""
        q = np.asarray(q, dtype=float)
        qd = np.asarray(qd, dtype=float)
        if self.q_ref is None:
            self.q_ref, self.v_prev = q.copy(), np.zeros_like(q)
            self.start(self.q_ref.copy())
        x_model, J, _ = self.model.evaluate(q, qd)
        self.x = x_model if x is None else x
        terms = self.model.error_terms(x_d, xd_d, xdd_d, self.x, J, qd)
        self.e, self.e_dot = terms.e, terms.e_dot
        x_next = np.asarray(x_d) + dt * np.asarray(xd_d) + 0.5 * dt * dt * np.asarray(xdd_d)
        v = np.asarray(self.velocity(x_next[:3], dt), dtype=float)
        qdd = (v - self.v_prev) / dt + self.kd_joint * (v - qd) + self.kp_joint * (self.q_ref - q)
        self.q_ref = self.q_ref + dt * v
        self.v_prev = v
        return qdd

    def describe(self) -> str:
        return (f"{self.method} (task gain {self.task_gain:g}, joint Kp {self.kp_joint:g}, "
                f"Kd {self.kd_joint:g})")  # fmt: skip
