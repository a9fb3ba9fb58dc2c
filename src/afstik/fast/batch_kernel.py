"""Packing a group of batch runs for `afstik.fast.kernels.run_batch`.

All runs of a group share the joints ``n``, task axes ``m`` and the inverse
(one compiled kernel); everything else varies per run, the fuzzy supervisor
included (one controller record per run). Measurement noise is passed as one flat buffer; groups
whose noise would exceed `NOISE_BUDGET_BYTES` are split into chunks.
"""

from __future__ import annotations

import numpy as np

from afstik.fast import kernels
from afstik.fast.pack import (
    pack_controller,
    pack_plant_limits,
    pack_robot,
    path_code,
    stack_controllers,
)

__all__ = ["run_group", "NOISE_BUDGET_BYTES", "PATH_BUDGET_BYTES"]

#: Largest noise buffer handed to one kernel call (bytes).
NOISE_BUDGET_BYTES = 256 * 2**20
#: Largest buffer of shared sampled paths per kernel call (bytes); paths beyond
#: it are evaluated inside the loop instead (same values up to round-off).
PATH_BUDGET_BYTES = 256 * 2**20

_REASON = {
    kernels.BAD_Q: "q is not finite",
    kernels.BAD_QD: "qd is not finite",
    kernels.BAD_QDD: "qdd is not finite",
    kernels.BAD_E: "e is not finite",
}


def run_group(built, key, transient, settle_tol) -> list[tuple]:
    """Run every built scenario of one group.

    Returns one ``(status, reason, samples, metrics, saturations)`` per
    scenario, in order (``saturations``: (2, n) velocity- and
    acceleration-limit counts per joint);
    [`afstik.studies.batch`][afstik.studies.batch] turns them into its result documents (this module
    never imports it, so the two do not import each other).
    """
    m = key[1]
    docs: list[tuple] = []
    chunk: list = []
    rows = 0
    for b in built:
        extra = b.n_samples * m * 8 if b.noise is not None else 0
        if chunk and rows + extra > NOISE_BUDGET_BYTES:
            docs += _run_chunk(chunk, key, transient, settle_tol)
            chunk, rows = [], 0
        chunk.append(b)
        rows += extra
    if chunk:
        docs += _run_chunk(chunk, key, transient, settle_tol)
    return docs


def _run_chunk(built, key, transient, settle_tol) -> list[tuple]:
    n, m, inv = key
    R = len(built)
    a_m, off_m, a_p, off_p = (np.empty((R, n)) for _ in range(4))
    S = np.empty((R, m, n))
    measure = np.empty(R, dtype=np.bool_)
    records = []
    traj_code = np.empty(R, dtype=np.int64)
    traj_p = np.empty((R, 8))
    noise_start = np.full(R, -1, dtype=np.int64)
    q0, qd0 = np.empty((R, n)), np.empty((R, n))
    dt = np.empty(R)
    n_samples = np.empty(R, dtype=np.int64)
    bound = np.empty(R)
    qd_max, qdd_max = np.empty((R, n)), np.empty((R, n))
    delay = np.zeros(R, dtype=np.int64)
    noise_parts, rows = [], 0
    for r, b in enumerate(built):
        ctrl = b.controller
        rob = pack_robot(ctrl.model, b.plant)
        a_m[r], off_m[r], S[r], a_p[r], off_p[r] = rob.a_m, rob.off_m, rob.S, rob.a_p, rob.off_p
        measure[r] = b.plant is not ctrl.model or b.noise is not None
        records.append(pack_controller(ctrl))
        pcode = path_code(b.trajectory)
        assert pcode is not None, "afstik.studies.batch sends only paths the kernel evaluates"
        traj_code[r], traj_p[r] = pcode
        if b.noise is not None:
            noise_start[r] = rows
            noise_parts.append(b.noise)
            rows += b.noise.shape[0]
        q0[r], qd0[r] = b.q0, b.qd0
        dt[r], n_samples[r], bound[r] = b.scenario.dt, b.n_samples, b.scenario.error_bound
        lim = pack_plant_limits(b.actuators, b.delay_steps, n)
        qd_max[r], qdd_max[r], delay[r] = lim.qd_max, lim.qdd_max, lim.delay
    noise = np.concatenate(noise_parts) if noise_parts else np.zeros((0, m))
    paths, path_id = _shared_paths(built, traj_code, m)
    ctrl = stack_controllers(records)
    metrics = np.zeros((R, kernels.N_METRIC_ROWS, m))
    out_last = np.zeros(R, dtype=np.int64)
    out_code = np.zeros(R, dtype=np.int64)
    out_axis = np.zeros(R, dtype=np.int64)
    plant_lim = kernels.PlantLimits(qd_max, qdd_max, delay, np.zeros((R, 2, n), dtype=np.int64))
    kernels.run_batch(
        a_m, off_m, S, a_p, off_p, measure, ctrl,
        traj_code, traj_p, paths, path_id, noise, noise_start,
        q0, qd0, dt, n_samples, bound, float(transient), float(settle_tol),
        metrics, out_last, out_code, out_axis,
        (0,) * n, (0,) * m, (0,) * (inv + 1),
        plant_lim,
    )  # fmt: skip
    axes = built[0].controller.model.axes
    docs = []
    for r in range(len(built)):
        last, code = int(out_last[r]), int(out_code[r])
        met = _metrics(metrics[r], last, dt[r], axes)
        status, reason = "ok", ""
        if code != kernels.OK:
            status = "diverged"
            t_k = (np.arange(last) * dt[r])[-1]
            if code == kernels.BIG_E:
                ax = axes[int(out_axis[r])]
                why = f"|e_{ax}| exceeds the error bound {bound[r]:g}"
            else:
                why = _REASON[code]
            reason = f"t = {t_k:.6g} s: {why}"
        docs.append((status, reason, last, met, plant_lim.counts[r]))
    return docs


def _shared_paths(built, traj_code, m):
    """Sample each distinct path once (numpy, as a single run does), within the budget.

    Sets ``traj_code[r] = -1`` for the runs that read a shared sampled path;
    the others evaluate their path in the loop (four more ``sin``/``cos`` per
    step for the figure-eight).
    """
    keys: dict = {}
    path_id = np.full(len(built), -1, dtype=np.int64)
    n_max = max(b.n_samples for b in built)
    per_path = 3 * n_max * m * 8
    for r, b in enumerate(built):
        key = (repr(b.trajectory), b.n_samples, b.scenario.dt)
        if key not in keys:
            if (len(keys) + 1) * per_path > PATH_BUDGET_BYTES:
                continue
            keys[key] = (len(keys), b)
        path_id[r] = keys[key][0]
        traj_code[r] = kernels.TRAJ_ARRAYS
    paths = np.zeros((len(keys), 3, n_max, m))
    for k, b in keys.values():
        t = np.arange(b.n_samples) * b.scenario.dt
        for j, arr in enumerate(b.trajectory.evaluate(t)):
            paths[k, j, : b.n_samples] = arr
    return paths, path_id


def _metrics(M, last, dt, axes) -> dict:
    """The kernel's accumulated sums as [`tracking_metrics`][afstik.sim.metrics.tracking_metrics]
    reports them."""
    K = kernels
    out: dict[str, dict] = {"IAE": {}, "ISE": {}, "ITAE": {}, "max_abs_error": {}}
    out.update({"rms_after_transient": {}, "settling_time": {}})
    for i, a in enumerate(axes):
        out["IAE"][a] = float(M[K.M_IAE, i])
        out["ISE"][a] = float(M[K.M_ISE, i])
        out["ITAE"][a] = float(M[K.M_ITAE, i])
        out["max_abs_error"][a] = float(M[K.M_MAX, i])
        late = M[K.M_LATE_N, i]
        out["rms_after_transient"][a] = (
            float(np.sqrt(M[K.M_LATE_SQ, i] / late)) if late > 0 else float("nan")
        )
        k = int(M[K.M_LAST_ABOVE, i]) + 1
        out["settling_time"][a] = float(k * dt) if k < last else float("nan")
    return out
