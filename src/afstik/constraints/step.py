"""The constrained step: an acceleration-level QP that honours the limits.

Every method's task feedback ``v`` gives the right-hand side
``b = xdd_d + v - Jdot qd`` of eq. (11) (the desired task acceleration
``a*`` minus the drift). Instead of ``qdd = J^# b`` followed by per-joint
clips, the step solves

    minimise    |J qdd - b|^2_W + rho |qdd - qdd_0|^2
    subject to  lower_i <= G_i qdd <= upper_i     for every limit i

with ``W`` a diagonal weight per task axis (default ``I``), ``qdd_0`` the
null-space task's acceleration where there is one (zero otherwise) and
``rho`` the damping of the unconstrained inverse, at least ``rho_min``. The
limits ([`afstik.constraints`][afstik.constraints]) are acceleration, velocity (next
sample), position with a braking-distance term, and torque on the nominal
model.

How it is solved. Let ``qdd_u`` be today's unconstrained step on the
weighted rows ``W^1/2 J``, ``W^1/2 b``: the DLS (or exact) inverse plus the
null-space task projected with the same damping (the
[`DampedLeastSquares`][afstik.controllers.inverse.DampedLeastSquares] step with ``W = I``).
With ``lambda^2 > 0`` it is the exact minimiser of the cost above with
``rho = lambda^2``, so the cost equals ``(qdd - qdd_u)^T H (qdd - qdd_u)`` plus
a constant, ``H = J^T W J + rho I``. The QP is solved in ``delta = qdd - qdd_u``:

    minimise 1/2 delta^T H delta   s.t.   lower - G qdd_u <= G delta <= upper - G qdd_u

The limits whose ``G`` is the identity (acceleration, velocity, position)
merge into the solver's simple bounds, the tightest per joint; the torque
rows stay general rows. When no limit binds, ``delta = 0`` exactly and the step *is* the DLS step
(the tests check it to 1e-9). Where the inverse is undamped
(``lambda^2 = 0``, away from singularities) ``J qdd_u = b`` holds exactly
for ``m <= n`` and the same QP minimises ``|J qdd - b|^2_W + rho_min |qdd - qdd_u|^2``:
the task first, then the least change from the unconstrained step.

The solver is DAQP (Arnström, Bemporad and Axehill, "A dual active-set
solver for embedded quadratic programming using recursive LDL^T updates",
IEEE TAC 2022), called directly. Why DAQP: the problems are small and dense
(``n = 7`` unknowns, up to ``4 n`` rows), where a dual active-set method
needs a handful of iterations and no sparse set-up; it solves the equality
system of its final active set exactly, so "no active limit" gives
``delta = 0`` to round-off rather than to an ADMM tolerance (OSQP, or
proxsuite's proximal augmented Lagrangian, stop at a tolerance); it takes
the previous step's multipliers as a warm start (``dual_start``), and it is
maintained, MIT-licensed and ships wheels (``pip install "afstik[qp]"``).

Failures. If DAQP reports anything but an optimum (infeasible rows, say,
when a torque bound cannot brake a joint that the braking term assumed it
could), the step falls back to the unconstrained ``qdd_u``, which the
plant then clips as it would without ``qp``; each fallback is counted in
``metrics.json`` (``constraints.solver_failures``).

Example: joint 1 may not accelerate faster than 1 rad/s^2; joint 2 takes the least-squares rest

>>> import numpy as np
>>> from afstik.constraints import AccelerationLimit, ConstrainedStep
>>> step = ConstrainedStep([AccelerationLimit([1.0, 50.0])])
>>> J, b = np.array([[1.0, 0.5], [0.0, 1.0]]), np.array([3.0, 1.0])
>>> qdd = step.step(J, b, np.zeros(2), np.zeros(2), 1e-3)
>>> qdd.round(6).tolist(), step.report()["active_rows"]
([1.0, 1.6], {'acceleration': 1})
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from afstik.constraints.limit import Limit
from afstik.controllers.inverse import DampedLeastSquares, Inverse, register_inverse
from afstik.errors import InputError, check_positive

if TYPE_CHECKING:
    from afstik.controllers.nullspace import NullSpaceTask
    from afstik.plants.base import Plant
    from afstik.sim.actuators import ActuatorLimits
    from afstik.sim.limits import JointLimits

__all__ = ["ConstrainedStep", "FALLBACK"]

#: What the step does when the solver does not report an optimum.
FALLBACK = "the unconstrained step (DLS plus null-space task), clipped by the plant as without qp"

#: DAQP's stand-in for an infinite bound.
_INF = 1e30


def _daqp():
    try:
        import daqp
    except ImportError:  # pragma: no cover - .ci/run installs the qp extra
        raise InputError("inverse", "qp", 'the DAQP solver: pip install "afstik[qp]"') from None
    return daqp


class ConstrainedStep(Inverse):
    """The QP step of the module docstring, an [`Inverse`][afstik.controllers.inverse.Inverse].

    Parameters
    ----------
    limits : list of Limit, optional
        The limits to honour. ``None`` (default): the run's own, bound by
        [`afstik.simulate`][afstik.sim.simulator.simulate] from its joint limits, actuator limits
        and plant ([`run_limits`][afstik.constraints.binding.run_limits]).
    unconstrained : Inverse, optional
        The inverse of ``qdd_u`` (default DLS, ``eps = lambda_max = 0.05``).
    weights : array_like (m,), optional
        Diagonal of ``W`` per task axis (> 0; default all 1).
    rho_min : float
        Smallest regularisation ``rho`` (> 0, units of ``J^T J``).
    tolerance : float
        Relative amount (>= 0) every bound is tightened by, so that the
        solver's round-off never lands a command just outside a limit.
    extra : list of Limit, optional
        Limits honoured besides ``limits`` or the run's own, for example a
        [`DistanceLimit`][afstik.constraints.distance.DistanceLimit] of a scene.

    Notes
    -----
    [`solve`][afstik.constraints.step.ConstrainedStep.solve] (no state) is the unconstrained
    inverse; the controller calls [`step`][afstik.constraints.step.ConstrainedStep.step], which has
    the state the limits need. After a run,
    [`report`][afstik.constraints.step.ConstrainedStep.report] gives the ``constraints`` entry of
    ``metrics.json``.
    """

    name = "qp"

    def __init__(
        self,
        limits: list[Limit] | None = None,
        *,
        unconstrained: Inverse | None = None,
        weights: ArrayLike | None = None,
        rho_min: float = 1e-6,
        tolerance: float = 1e-9,
        extra: list[Limit] | None = None,
    ):
        self.from_run = limits is None
        self.extra = [] if extra is None else list(extra)
        self.limits = ([] if limits is None else list(limits)) + self.extra
        for lim in self.limits:
            if not isinstance(lim, Limit):
                raise InputError("limits", repr(lim), "Limit objects (afstik.constraints)")
        self.unconstrained = unconstrained or DampedLeastSquares()
        self.weights = None if weights is None else np.asarray(weights, dtype=float)
        if self.weights is not None and (self.weights.ndim != 1 or np.any(self.weights <= 0)):
            allowed = "one weight > 0 per task axis"
            raise InputError("weights", np.asarray(weights).tolist(), allowed)
        self.rho_min = check_positive("rho_min", rho_min)
        self.tolerance = float(tolerance)
        if not 0 <= self.tolerance < 1e-3:
            raise InputError("tolerance", tolerance, "a relative tightening in [0, 1e-3)")
        self.reset()

    def honour(self, limit: Limit) -> None:
        """Honour ``limit`` too, besides ``limits`` or the run's own (as ``extra`` does)."""
        if not isinstance(limit, Limit):
            raise InputError("limits", repr(limit), "Limit objects (afstik.constraints)")
        self.extra.append(limit)
        self.limits.append(limit)

    # -- records ------------------------------------------------------------
    def reset(self) -> None:
        """Forget the recorded steps, failures, times and warm start."""
        self._active: list[tuple[int, ...]] = []
        self._times: list[float] = []
        self.failures: list[tuple[int, int]] = []
        self._lam: np.ndarray | None = None
        for lim in self.limits:
            lim.reset()

    def prepare_run(
        self,
        n_joints: int,
        joint_limits: JointLimits | None = None,
        actuators: ActuatorLimits | None = None,
        plant: Plant | None = None,
    ) -> None:
        """Before a run: take the run's limits (if built without any) and reset the records.

        See [`run_limits`][afstik.constraints.binding.run_limits] for which limits a
        run's joint limits, actuator limits and plant give.
        """
        if self.from_run:
            from afstik.constraints.binding import run_limits

            self.limits = (
                run_limits(n_joints, joint_limits=joint_limits, actuators=actuators, plant=plant)
                + self.extra
            )
        self.reset()

    # -- the step -----------------------------------------------------------
    def solve(self, J: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Without the state no limit can be formed: the unconstrained inverse."""
        x = self.unconstrained.solve(J, b)
        self.damping, self.sigma_min = self.unconstrained.damping, self.unconstrained.sigma_min
        return x

    def step(
        self,
        J: np.ndarray,
        b: np.ndarray,
        q: np.ndarray,
        qd: np.ndarray,
        dt: float,
        secondary: NullSpaceTask | None = None,
    ) -> np.ndarray:
        """``qdd`` (rad/s^2) of the QP at state ``(q, qd)`` for the period ``dt`` (s).

        ``J`` (m, n), ``b`` (m,) as for [`solve`][afstik.constraints.step.ConstrainedStep.solve];
        ``secondary`` the null-space task or None.
        """
        t0 = time.perf_counter()
        if self.weights is not None:
            w = np.sqrt(self.weights)
            J, b = w[:, None] * J, w * b
        x_u = self.solve(J, b)
        if secondary is not None:
            x_u = x_u + secondary.projected(J, q, qd, self.damping)
        if not self.limits:
            self._record((), t0)
            return x_u
        lo, up, G, kinds = self._stack(q, qd, dt)
        n = J.shape[1]
        # simple bounds (the box limits' tightest side per joint) first, then rows G
        Gx = np.concatenate([x_u, G @ x_u])
        side = np.where(np.isfinite(up), up, np.where(np.isfinite(lo), lo, 0.0))
        slack = self.tolerance * np.maximum(1.0, np.abs(side))
        hi = np.minimum(up - slack - Gx, _INF)
        low = np.maximum(lo + slack - Gx, -_INF)
        H = J.T @ J + max(self.damping, self.rho_min) * np.eye(n)
        lam = self._lam if self._lam is not None and self._lam.size == hi.size else None
        try:
            d, _, flag, info = _daqp().solve(
                H, np.zeros(n), G, hi, low, None, primal_tol=1e-10, dual_start=lam
            )
        except (ValueError, RuntimeError):  # pragma: no cover - bad input to the solver
            flag, d, info = -100, None, {}
        if flag < 1 or d is None or not np.all(np.isfinite(d)):
            self.failures.append((len(self._times), int(flag)))
            self._lam = None
            self._record((), t0)
            return x_u
        self._lam = lam = np.asarray(info["lam"], dtype=float)
        # the limit each active bound or row came from (upper side if lam > 0)
        active = np.flatnonzero(lam)
        self._record(tuple(np.where(lam[active] > 0, kinds[1][active], kinds[0][active])), t0)
        return x_u + np.asarray(d)

    def _stack(self, q, qd, dt):
        """``(lower, upper, G, (lower kinds, upper kinds))``: n simple bounds, then the rows.

        The kinds are indices into ``self.limits``: which limit gave each bound.
        """
        n = self.limits[0].n_joints
        parts = [lim.rows(q, qd, dt) for lim in self.limits]
        box = [i for i, lim in enumerate(self.limits) if lim.box]
        rest = [i for i, lim in enumerate(self.limits) if not lim.box]
        if box:
            L = np.array([parts[i].lower for i in box])
            U = np.array([parts[i].upper for i in box])
            idx = np.array(box)
            k_lo, k_hi = idx[np.argmax(L, axis=0)], idx[np.argmin(U, axis=0)]
            lower, upper = [L.max(axis=0)], [U.min(axis=0)]
        else:
            k_lo = k_hi = np.full(n, -1)
            lower, upper = [np.full(n, -np.inf)], [np.full(n, np.inf)]
        G = np.zeros((0, n))
        if rest:
            G = np.vstack([parts[i].G for i in rest])
            lower += [parts[i].lower for i in rest]
            upper += [parts[i].upper for i in rest]
            tags = np.concatenate([np.full(len(parts[i].lower), i) for i in rest])
            k_lo, k_hi = np.concatenate([k_lo, tags]), np.concatenate([k_hi, tags])
        return np.concatenate(lower), np.concatenate(upper), np.ascontiguousarray(G), (k_lo, k_hi)

    def _record(self, active: tuple, t0: float) -> None:
        self._active.append(active)
        self._times.append(time.perf_counter() - t0)

    # -- what the run reports --------------------------------------------------
    def held_samples(self, kinds: Iterable[str] | None = None) -> np.ndarray:
        """Indices of the steps on which a limit (of one of ``kinds``, default any) was active."""
        want = {i for i, lim in enumerate(self.limits) if kinds is None or lim.kind in kinds}
        return np.array([k for k, a in enumerate(self._active) if want & set(a)], dtype=int)

    def breach(self) -> str:
        """The limits the run did not keep, as one line, or ``""``
        ([`Limit.breach`][afstik.constraints.limit.Limit.breach])."""
        return "; ".join(why for why in (lim.breach() for lim in self.limits) if why)

    def held_off(self, start: int) -> str:
        """Which obstacle held the run off its path: ``""`` unless a distance row was active
        on at least half the samples from ``start`` on."""
        held = self.held_samples(("distance",))
        late = len(self._active) - start
        count = int(np.count_nonzero(held >= start))
        if late <= 0 or count < 0.5 * late:
            return ""
        near = (getattr(lim, "closest_pair", str)() for lim in self.limits)
        pairs = [p for p in near if p]
        return f"held off it by a distance row on {count} of {late} samples ({'; '.join(pairs)})"

    def report(self) -> dict:
        """The ``constraints`` entry of ``metrics.json``.

        ``active_steps[kind]``: steps on which a row of that kind was active;
        ``active_rows[kind]``: active rows summed over the steps;
        ``solver_failures``: steps that fell back to `FALLBACK`;
        ``solve_time_s``: wall time of the whole constrained step (rows,
        unconstrained step and solver), mean, max and total.
        """
        from importlib.metadata import PackageNotFoundError, version

        kinds = [lim.kind for lim in self.limits]
        steps = {k: 0 for k in kinds}
        rows = {k: 0 for k in kinds}
        for a in self._active:
            seen = set()
            for i in a:
                rows[kinds[i]] += 1
                seen.add(kinds[i])
            for k in seen:
                steps[k] += 1
        times = np.array(self._times)
        try:
            solver = f"daqp {version('daqp')}"
        except PackageNotFoundError:  # pragma: no cover
            solver = "daqp"
        return {
            "solver": solver,
            "limits": [lim.describe() for lim in self.limits],
            "steps": len(self._active),
            "held_steps": int(sum(1 for a in self._active if a)),
            "active_steps": steps,
            "active_rows": rows,
            "solver_failures": len(self.failures),
            "first_failures": [{"step": k, "exitflag": f} for k, f in self.failures[:20]],
            "fallback": FALLBACK,
            "solve_time_s": {
                "mean": float(times.mean()) if times.size else 0.0,
                "max": float(times.max()) if times.size else 0.0,
                "total": float(times.sum()),
            },
        }

    def __repr__(self) -> str:
        what = "the run's limits" if self.from_run else f"{len(self.limits)} limits"
        return f"ConstrainedStep({what}, {self.unconstrained!r})"


def _qp(eps: float, lambda_max: float) -> ConstrainedStep:
    """``make_inverse("qp", eps, lambda_max)``: the run's limits around DLS."""
    return ConstrainedStep(unconstrained=DampedLeastSquares(eps, lambda_max))


register_inverse("qp", _qp)
