"""The compiled loop behind ``simulate(..., backend="fast")``.

[`run_arrays`][afstik.fast.simulate_fast.run_arrays] takes the same validated inputs as the readable
loop in [`afstik.sim.simulator`][afstik.sim.simulator] (sampled path, initial state, noise) and
returns the same arrays, computed by `afstik.fast.kernels.run`.
"""

from __future__ import annotations

import numpy as np

from afstik.fast import kernels
from afstik.fast.pack import (
    divergence_reason,
    inverse_kind,
    pack_controller,
    pack_plant_limits,
    pack_robot,
)

__all__ = ["run_arrays"]


def run_arrays(
    controller, plant, q, qd, x_d, xd_d, xdd_d, noise, dt, error_bound,
    actuators=None, delay_steps=0, limits=None,
):  # fmt: skip
    """Simulate with the kernel; returns ``(arrays, status, reason, last)``.

    ``actuators`` ([`ActuatorLimits`][afstik.sim.actuators.ActuatorLimits], optional) and
    ``delay_steps`` act as in the readable loop; the saturation counts are
    written back into ``actuators``. URDF robots run through
    [`afstik.fast.urdf_step.run_arrays`][afstik.fast.urdf_step.run_arrays] (which takes the joint
    ``limits`` and neither actuator limits nor delay:
    [`afstik.fast.choose_backend`][afstik.fast.choose_backend] keeps those runs on the readable
    path); planar arms through `kernels.run`.

    ``arrays`` holds ``Q, QD, X, E, ED, KP, KD, LAM`` of the readable loop
    (all ``N`` rows allocated, the first ``last`` filled). Leaves the
    controller in its end state (``e``, ``e_dot``, ``kp``, ``kd``, CSOSM ``w``,
    ``inverse.damping``) as the readable loop does.
    """
    from afstik.fast import urdf_step

    if urdf_step.is_urdf_model(controller.model):
        if actuators is not None or delay_steps:
            raise ValueError("the URDF step takes no actuator limits or delay")
        return urdf_step.run_arrays(
            controller, plant, q, qd, x_d, xd_d, xdd_d, noise, dt, error_bound, limits
        )
    model = controller.model
    n, m = model.n_joints, model.n_axes
    N = x_d.shape[0]
    rob = pack_robot(model, plant)
    c = pack_controller(controller)
    measure = (plant is not None and plant is not model) or noise is not None
    nz = np.zeros((0, m)) if noise is None else np.ascontiguousarray(noise, dtype=float)
    out = {
        "Q": np.empty((N, n)),
        "QD": np.empty((N, n)),
        "X": np.empty((N, m)),
        "E": np.empty((N, m)),
        "ED": np.empty((N, m)),
        "KP": np.empty((N, m)),
        "KD": np.empty((N, m)),
        "LAM": np.empty(N),
    }
    metrics = np.zeros((kernels.N_METRIC_ROWS, m))
    fail = np.zeros((4, max(n, m)))
    w_out = np.zeros(m)
    lim = pack_plant_limits(actuators, delay_steps, n)
    last, code, axis = kernels.run(
        rob.a_m, rob.off_m, rob.S, rob.a_p, rob.off_p, measure, c,
        kernels.TRAJ_ARRAYS, np.zeros(8),
        np.ascontiguousarray(x_d), np.ascontiguousarray(xd_d), np.ascontiguousarray(xdd_d),
        nz, np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(qd, dtype=float),
        float(dt), N, float(error_bound), True,
        out["Q"], out["QD"], out["X"], out["E"], out["ED"], out["KP"], out["KD"], out["LAM"],
        metrics, 0.0, 0.0, fail, w_out,
        (0,) * n, (0,) * m, np.zeros(inverse_kind(controller) + 1, np.int64),  # inverse: run time
        lim,
    )  # fmt: skip
    if actuators is not None:
        actuators.qd_saturations[:] = lim.counts[kernels.SAT_QD]
        actuators.qdd_saturations[:] = lim.counts[kernels.SAT_QDD]
    k = last - 1
    controller.e, controller.e_dot = out["E"][k].copy(), out["ED"][k].copy()
    controller.kp, controller.kd = out["KP"][k].copy(), out["KD"][k].copy()
    controller.inverse.damping = float(out["LAM"][k])
    if hasattr(controller, "w"):
        controller.w = w_out.copy()
    if code == kernels.OK:
        return out, "ok", "", last
    why = divergence_reason(code, axis, fail, n, m, model.axes, error_bound)
    t_k = (np.arange(last) * dt)[-1]  # the readable path's t[k]
    return out, "diverged", f"t = {t_k:.6g} s: {why}", last
