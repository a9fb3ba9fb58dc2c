"""Joint torque bounds on the nominal model: ``-tau_max <= M(q) qdd + h(q, qd) <= tau_max``.

The torque layer of a dynamic plant
([`afstik.plants.inverse_dynamics`][afstik.plants.inverse_dynamics]) commands ``tau = M(q) qdd +
h(q, qd)`` on the controller's nominal rigid-body model, with ``M`` the joint-space inertia (kg m^2)
and ``h = C(q, qd) qd + g(q)`` the Coriolis, centrifugal and gravity torques
(N m; N for prismatic joints). Bounding it gives ``n`` rows

    -tau_max - h  <=  M(q) qdd  <=  tau_max - h            (N m)

so the plant's torque clip never fires on the nominal model (a payload the
model does not know still changes what the torques achieve, not the torques).

[`NominalDynamics`][afstik.constraints.torque.NominalDynamics] supplies ``M`` and ``h``: Pinocchio's
CRBA and ``nonLinearEffects`` for a URDF robot, or, for any other
[`InverseDynamics`][afstik.plants.inverse_dynamics.InverseDynamics], ``n + 1`` calls of it
(``h = ID(q, qd, 0)``, column ``j`` of ``M`` = ``ID(q, 0, e_j) - ID(q, 0, 0)``).

Example
-------
>>> import numpy as np
>>> from afstik.kinematics import planar2
>>> from afstik.plants.inverse_dynamics import nominal_inverse_dynamics
>>> lim = TorqueLimit([20.0, 10.0], NominalDynamics(nominal_inverse_dynamics(planar2())))
>>> rows = lim.rows(np.zeros(2), np.zeros(2), 1e-3)
>>> rows.G.round(4).tolist(), rows.upper.round(4).tolist()   # M(0) kg m^2; no gravity in-plane
([[2.6669, 0.8334], [0.8334, 0.3334]], [20.0, 10.0])
"""

from __future__ import annotations

import numpy as np

from afstik.constraints.limit import Limit, Rows, _listed, positive_bounds

__all__ = ["TorqueLimit", "NominalDynamics"]


class NominalDynamics:
    """``M(q)`` (n, n) and ``h(q, qd)`` (n,) of a nominal model.

    Parameters
    ----------
    inverse_dynamics : InverseDynamics
        The plant's torque layer; a
        [`PinocchioRNEA`][afstik.plants.inverse_dynamics.PinocchioRNEA] is read with
        Pinocchio's CRBA and ``nonLinearEffects`` directly.
    """

    def __init__(self, inverse_dynamics):
        from afstik.plants.inverse_dynamics import PinocchioRNEA

        self.inverse_dynamics = inverse_dynamics
        self.n_joints = int(inverse_dynamics.n_joints)
        self.name = inverse_dynamics.name
        self._pin = None
        self._lower = np.tril_indices(self.n_joints, -1)
        if isinstance(inverse_dynamics, PinocchioRNEA):
            self._pin = inverse_dynamics._pin
            self._model = inverse_dynamics.model
            self._data = self._model.createData()
            self._config = inverse_dynamics.configuration

    def mass_and_bias(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(M(q), h(q, qd))`` in kg m^2 and N m."""
        if self._pin is not None:
            pin, model, data, qp = self._pin, self._model, self._data, self._config(q)
            M = np.array(pin.crba(model, data, qp))
            M[self._lower] = M.T[self._lower]  # CRBA fills the upper triangle
            return M, np.array(pin.nonLinearEffects(model, data, qp, qd))
        ID, n = self.inverse_dynamics, self.n_joints
        zero = np.zeros(n)
        g = ID(q, zero, zero)
        M = np.column_stack([ID(q, zero, e) - g for e in np.eye(n)])
        return M, ID(q, qd, zero)


class TorqueLimit(Limit):
    """``|M(q) qdd + h(q, qd)| <= tau_max`` per joint (N m).

    Parameters
    ----------
    tau_max : float or array_like (n,)
        Effort limits (N m), > 0; ``inf`` for none.
    dynamics : NominalDynamics
        The nominal model the plant's torque layer uses.
    """

    kind = "torque"

    def __init__(self, tau_max, dynamics: NominalDynamics):
        self.dynamics = dynamics
        self.tau_max = positive_bounds("tau_max", tau_max, dynamics.n_joints)
        self.n_joints = dynamics.n_joints

    def rows(self, q, qd, dt):
        M, h = self.dynamics.mass_and_bias(q, qd)
        return Rows(M, -self.tau_max - h, self.tau_max - h)

    def describe(self):
        return {"kind": self.kind, "tau_max": _listed(self.tau_max), "model": self.dynamics.name}

    def __repr__(self):
        return f"TorqueLimit({self.tau_max.tolist()})"
