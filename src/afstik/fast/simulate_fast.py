"""The compiled loop behind ``simulate(..., backend="fast")``.

[`run_arrays`][afstik.fast.simulate_fast.run_arrays] takes the same validated inputs as the readable
loop in [`afstik.sim.simulator`][afstik.sim.simulator] (sampled path, initial state, noise) and
returns the same arrays, computed by `afstik.fast.kernels.run`.
"""

from __future__ import annotations

import numpy as np

from afstik.fast import kernels
from afstik.fast.pack import (
    FastRun,
    divergence_reason,
    end_state,
    inverse_kind,
    new_recording,
    pack_controller,
    pack_plant_limits,
    pack_robot,
    recorded_arrays,
)
from afstik.fast.records import Dims, Path, Setup, Summary

__all__ = ["run_arrays"]


def run_arrays(
    controller, plant, q, qd, x_d, xd_d, xdd_d, noise, dt, error_bound,
    *, actuators=None, delay_steps=0, limits=None,
) -> FastRun:  # fmt: skip
    """Simulate with the kernel; returns a [`FastRun`][afstik.fast.pack.FastRun] ``(arrays, status,
    reason, last)``.

    ``actuators`` ([`ActuatorLimits`][afstik.sim.actuators.ActuatorLimits], optional) and
    ``delay_steps`` act as in the readable loop; the saturation counts are
    written back into ``actuators``. URDF robots run through
    [`afstik.fast.urdf_loop.run_arrays`][afstik.fast.urdf_loop.run_arrays] (with the joint
    ``limits``, the actuator limits and the delay); planar arms with the constrained step through
    [`afstik.fast.planar_qp.run_arrays`][afstik.fast.planar_qp.run_arrays] (joint ``limits``,
    no actuator limits or delay), the other planar runs through `kernels.run`.

    Leaves the controller in its end state (``e``, ``e_dot``, ``kp``, ``kd``,
    CSOSM ``w``, ``inverse.damping``) as the readable loop does.
    """
    from afstik.fast import urdf_loop, urdf_step

    if urdf_step.is_urdf_model(controller.model):
        return urdf_loop.run_arrays(
            controller, plant, q, qd, x_d, xd_d, xdd_d, noise, dt, error_bound, limits,
            actuators=actuators, delay_steps=delay_steps,
        )  # fmt: skip
    if urdf_step.constrained(controller):  # a planar arm with the constrained step
        from afstik.fast import planar_qp

        if actuators is not None or delay_steps:
            raise ValueError("the planar constrained step takes no actuator limits or delay")
        return planar_qp.run_arrays(
            controller, plant, q, qd, (x_d, xd_d, xdd_d), noise, dt, error_bound, limits
        )
    model = controller.model
    n, m = model.n_joints, model.n_axes
    N = x_d.shape[0]
    measure = (plant is not None and plant is not model) or noise is not None
    nz = np.zeros((0, m)) if noise is None else np.ascontiguousarray(noise, dtype=float)
    rec = new_recording(N, n, m)
    # no metrics rows: the loop skips its sums (the result's metrics are of the recorded arrays)
    summary = Summary(np.zeros((0, m)), 0.0, 0.0, np.zeros((4, max(n, m))), np.zeros(m))
    lim = pack_plant_limits(actuators, delay_steps, n)
    c = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    res = kernels.run(
        pack_robot(model, plant, measure),
        pack_controller(controller, dt),
        Path(kernels.TRAJ_ARRAYS, np.zeros(8), c(x_d), c(xd_d), c(xdd_d)),
        Setup(c(q), c(qd), float(dt), N, float(error_bound), nz),
        lim,
        rec,
        summary,
        # the inverse as an array: a run-time value (one compilation for both)
        Dims((0,) * n, (0,) * m, np.zeros(inverse_kind(controller) + 1, np.int64)),
    )
    if actuators is not None:
        actuators.qd_saturations[:] = lim.counts[kernels.SAT_QD]
        actuators.qdd_saturations[:] = lim.counts[kernels.SAT_QDD]
    out = recorded_arrays(rec)
    last, code, axis = int(res[0]), int(res[1]), int(res[2])
    end_state(controller, out, last, summary.w_out)
    if code == kernels.OK:
        return FastRun(out, "ok", "", last)
    why = divergence_reason(code, axis, fail=summary.fail, n=n, m=m, axes=model.axes,
                            bound=error_bound)  # fmt: skip
    t_k = (np.arange(last) * dt)[-1]  # the readable path's t[k]
    return FastRun(out, "diverged", f"t = {t_k:.6g} s: {why}", last)
