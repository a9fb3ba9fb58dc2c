"""Plant and model apart: the robot the controller believes in versus the real one.

The paper motivates AFSTIK with uncertain kinematics (an unknown grasped
object, a changed tool) but simulates only the exact model. An
[`Uncertainty`][afstik.sim.uncertainty.Uncertainty] describes how the real ("plant") planar arm and
the measurements differ from the nominal model the controller uses:

* ``link_errors``: additive errors on the link lengths (m), plant = nominal + error;
* ``tool_extension``: extra length on the last link (m), e.g. a grasped object;
* ``joint_offsets``: constant joint-zero errors (rad), the plant moves as at ``q + delta``;
* ``jacobian_error``: relative error of the controller's Jacobian estimate:
  ``J_est = S * J`` and ``Jdot_est = S * Jdot`` element-wise, with a fixed
  matrix ``S = 1 + N(0, jacobian_error^2)`` drawn once from ``seed``;
* ``noise_std``: white Gaussian noise (m or rad) on the measured ``x_e``, seeded.

URDF robots (Panda, UR5, a URDF file) take the model errors that make sense
for them, ``joint_offsets`` and ``jacobian_error``, on the controller's side
([`Uncertainty.miscalibrated`][afstik.sim.uncertainty.Uncertainty.miscalibrated]):
the plant stays the true robot (its joint limits, its MuJoCo model), and the
controller's model is a [`JointOffsetModel`][afstik.sim.uncertainty.JointOffsetModel]
that evaluates the robot at ``q - delta`` (so the true arm at ``q`` stands
where the model puts ``q + delta``, the planar meaning), its Jacobian then
scaled by the same ``S``. Their unknown tool is ``tool_offset`` of the run
spec.

Example
-------
>>> from afstik.kinematics import planar2
>>> u = Uncertainty(tool_extension=0.1)
>>> u.plant(planar2()).a.tolist()
[1.0, 1.1]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from afstik.errors import InputError, check_finite
from afstik.kinematics.base import Kinematics
from afstik.kinematics.planar import PlanarArm

__all__ = ["Uncertainty", "PerturbedJacobian", "JointOffsetModel", "URDF_ERRORS"]

#: The fields a URDF robot takes (besides ``seed``): model errors on the controller's side.
URDF_ERRORS = ("joint_offsets", "jacobian_error")


@dataclass(frozen=True)
class Uncertainty:
    """Differences between the plant, the measurement and the nominal model."""

    link_errors: tuple[float, ...] | None = None
    tool_extension: float = 0.0
    joint_offsets: tuple[float, ...] | None = None
    jacobian_error: float = 0.0
    noise_std: float = 0.0
    seed: int = 0

    def __post_init__(self):
        check_finite("tool_extension", self.tool_extension)
        if check_finite("jacobian_error", self.jacobian_error) < 0:
            raise InputError("jacobian_error", self.jacobian_error, "a finite number >= 0")
        if check_finite("noise_std", self.noise_std) < 0:
            raise InputError("noise_std", self.noise_std, "a finite number >= 0")
        if not isinstance(self.seed, int | np.integer) or isinstance(self.seed, bool):
            raise InputError("seed", self.seed, "an integer")

    @property
    def is_exact(self) -> bool:
        """True when plant, measurement and model agree."""
        return (
            not np.any(self.link_errors or 0)
            and self.tool_extension == 0
            and not np.any(self.joint_offsets or 0)
            and self.jacobian_error == 0
            and self.noise_std == 0
        )

    @property
    def changes_plant(self) -> bool:
        """True when the true arm's links or joint zeros differ from the model's."""
        return bool(
            np.any(self.link_errors or 0)
            or self.tool_extension != 0
            or np.any(self.joint_offsets or 0)
        )

    def to_dict(self) -> dict:
        """Plain values for ``metrics.json`` and tables."""
        return {
            "link_errors": None if self.link_errors is None else list(self.link_errors),
            "tool_extension": float(self.tool_extension),
            "joint_offsets": None if self.joint_offsets is None else list(self.joint_offsets),
            "jacobian_error": float(self.jacobian_error),
            "noise_std": float(self.noise_std),
            "seed": int(self.seed),
        }

    def describe(self) -> str:
        """Short text, e.g. ``links +0.1/-0.05 m, tool +0.15 m, J 20 %``; ``exact`` if none."""
        parts = []
        if self.link_errors is not None and np.any(self.link_errors):
            parts.append("links " + "/".join(f"{v:+g}" for v in self.link_errors) + " m")
        if self.tool_extension:
            parts.append(f"tool {self.tool_extension:+g} m")
        if self.joint_offsets is not None and np.any(self.joint_offsets):
            parts.append("offsets " + "/".join(f"{v:+g}" for v in self.joint_offsets) + " rad")
        if self.jacobian_error:
            parts.append(f"J error {100 * self.jacobian_error:g} %")
        if self.noise_std:
            parts.append(f"noise {self.noise_std:g}")
        return ", ".join(parts) or "exact"

    def plant(self, nominal: PlanarArm) -> PlanarArm:
        """The true planar arm: nominal lengths plus errors and tool, with joint offsets."""
        if not isinstance(nominal, PlanarArm):
            raise InputError(
                "robot",
                getattr(nominal, "name", nominal),
                "a planar arm for link and joint uncertainty",
            )
        a = nominal.a.copy()
        if self.link_errors is not None:
            err = np.asarray(self.link_errors, dtype=float)
            if err.shape != a.shape or not np.all(np.isfinite(err)):
                raise InputError(
                    "link_errors", self.link_errors, f"{a.size} finite numbers (m), one per link"
                )
            a = a + err
        a[-1] += self.tool_extension
        if np.any(a <= 0):
            raise InputError(
                "true link lengths (nominal + link errors + tool extension)",
                [round(float(v), 12) for v in a],
                "every link longer than 0 m",
            )
        offsets = nominal.joint_offsets.copy()
        if self.joint_offsets is not None:
            off = np.asarray(self.joint_offsets, dtype=float)
            if off.shape != a.shape or not np.all(np.isfinite(off)):
                raise InputError(
                    "joint_offsets",
                    self.joint_offsets,
                    f"{a.size} finite numbers (rad), one per joint",
                )
            offsets = offsets + off
        return PlanarArm(a, task=nominal.task, name=nominal.name, joint_offsets=offsets)

    def jacobian_scale(self, m: int, n: int) -> np.ndarray:
        """The fixed element-wise factor ``S`` (shape ``(m, n)``) of the Jacobian estimate."""
        if self.jacobian_error == 0:
            return np.ones((m, n))
        rng = np.random.default_rng([self.seed, 1])
        return 1.0 + self.jacobian_error * rng.standard_normal((m, n))

    def model(self, nominal: Kinematics) -> Kinematics:
        """What the controller uses: the nominal model, with a perturbed Jacobian if set."""
        if self.jacobian_error == 0:
            return nominal
        return PerturbedJacobian(nominal, self.jacobian_scale(nominal.n_axes, nominal.n_joints))

    def miscalibrated(self, nominal: Kinematics) -> Kinematics:
        """The controller's model of a robot that is itself the plant (a URDF robot).

        ``joint_offsets`` ``delta`` (rad, one per joint): the model evaluates
        ``nominal`` at ``q - delta``
        ([`JointOffsetModel`][afstik.sim.uncertainty.JointOffsetModel]);
        ``jacobian_error``: its ``J`` and ``Jdot`` scaled by
        [`jacobian_scale`][afstik.sim.uncertainty.Uncertainty.jacobian_scale]
        ([`PerturbedJacobian`][afstik.sim.uncertainty.PerturbedJacobian]); the
        forward kinematics the run measures stay the true robot's. ``nominal``
        itself when neither is set.
        """
        model = nominal
        if self.joint_offsets is not None:
            n = nominal.n_joints
            off = np.asarray(self.joint_offsets, dtype=float)
            if off.shape != (n,) or not np.all(np.isfinite(off)):
                raise InputError(
                    "joint_offsets", self.joint_offsets, f"{n} finite numbers (rad), one per joint"
                )
            if np.any(off):
                model = JointOffsetModel(nominal, off)
        return self.model(model)

    def noise(self, n_samples: int, m: int) -> np.ndarray | None:
        """Measurement noise for every sample, shape ``(n_samples, m)``, or None."""
        if self.noise_std == 0:
            return None
        rng = np.random.default_rng([self.seed, 2])
        return self.noise_std * rng.standard_normal((n_samples, m))


class _ModelOn(Kinematics):
    """A controller's model built on ``base``: its task error, error terms and workspace
    are ``base``'s."""

    def __init__(self, base: Kinematics):
        self.base = base
        self.name = base.name
        self.n_joints = base.n_joints
        self.axes = base.axes

    def task_error(self, x_d, x):
        return self.base.task_error(x_d, x)

    def error_terms(self, x_d, xd_d, xdd_d, x, J, qd):
        return self.base.error_terms(x_d, xd_d, xdd_d, x, J, qd)

    def reachable(self, x_d):
        return self.base.reachable(x_d)


class PerturbedJacobian(_ModelOn):
    """A model whose Jacobian (and its rate) are scaled element-wise by ``S``."""

    def __init__(self, base: Kinematics, scale: np.ndarray):
        super().__init__(base)
        self.scale = np.asarray(scale, dtype=float)

    def fk(self, q):
        return self.base.fk(q)

    def jacobian(self, q):
        return self.scale * self.base.jacobian(q)

    def jacobian_dot(self, q, qd):
        return self.scale * self.base.jacobian_dot(q, qd)

    def evaluate(self, q, qd):
        x, J, Jd = self.base.evaluate(q, qd)
        return x, self.scale * J, self.scale * Jd


class JointOffsetModel(_ModelOn):
    """A model that evaluates ``base`` at ``q - offsets``: joint zeros off by ``offsets`` (rad).

    The controller's belief about a robot whose joint zeros it has wrong (a
    calibration error): with ``delta = offsets``, the true arm at joint angles
    ``q`` stands where this model puts ``q + delta``, the meaning of the planar
    arms' ``joint_offsets`` (true minus nominal joint zeros). Positions,
    Jacobian and its rate are ``base``'s at ``q - delta``; the task error is
    ``base``'s.

    Example
    -------
    >>> import numpy as np
    >>> from afstik.kinematics import planar2
    >>> arm = planar2()
    >>> model = JointOffsetModel(arm, [0.1, 0.0])
    >>> bool(np.allclose(model.fk(np.array([0.3, 0.5])), arm.fk(np.array([0.2, 0.5]))))
    True
    """

    def __init__(self, base: Kinematics, offsets):
        super().__init__(base)
        self.offsets = np.array(offsets, dtype=float)
        if self.offsets.shape != (base.n_joints,) or not np.all(np.isfinite(self.offsets)):
            raise InputError(
                "joint_offsets",
                list(np.ravel(offsets)),
                f"{base.n_joints} finite numbers (rad), one per joint",
            )

    def fk(self, q):
        return self.base.fk(np.asarray(q, dtype=float) - self.offsets)

    def jacobian(self, q):
        return self.base.jacobian(np.asarray(q, dtype=float) - self.offsets)

    def jacobian_dot(self, q, qd):
        return self.base.jacobian_dot(np.asarray(q, dtype=float) - self.offsets, qd)

    def evaluate(self, q, qd):
        return self.base.evaluate(np.asarray(q, dtype=float) - self.offsets, qd)
