"""Packing a group of batch runs for `afstik.fast.kernels.run_batch`.

All runs of a group share the joints ``n``, task axes ``m`` and the inverse
(one compiled kernel); everything else varies per run, the fuzzy supervisor
included (one controller record per run). Measurement noise is passed as one flat buffer; groups
whose noise would exceed `NOISE_BUDGET_BYTES` are split into chunks. A noisy run's metrics are
those of the true error, its measured error's beside them (`GroupRun.measured`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from afstik.fast import kernels, records
from afstik.fast.pack import (
    pack_controller,
    pack_plant_limits,
    pack_robot,
    path_code,
    stack_controllers,
    stack_records,
)
from afstik.fast.records import Dims, Outcome, PlanarRobot, PlantLimits, Summary
from afstik.fast.step import gain_stats

__all__ = ["run_group", "GroupRun", "NOISE_BUDGET_BYTES", "PATH_BUDGET_BYTES"]

#: Largest noise buffer handed to one kernel call (bytes).
NOISE_BUDGET_BYTES = 256 * 2**20
#: Largest buffer of shared sampled paths per kernel call (bytes); paths beyond
#: it are evaluated inside the loop instead (same values up to round-off).
PATH_BUDGET_BYTES = 256 * 2**20

_REASON = {
    records.BAD_Q: "q is not finite",
    records.BAD_QD: "qd is not finite",
    records.BAD_QDD: "qdd is not finite",
    records.BAD_E: "e is not finite",
}


class GroupRun(NamedTuple):
    """The outcome of one batch run."""

    #: ``"ok"`` or ``"diverged"``.
    status: str
    #: The divergence message, else ``""``.
    reason: str
    #: Samples computed.
    samples: int
    #: The tracking metrics of the true error (x_d against the plant's x_e, without the
    #: measurement noise), as [`tracking_metrics`][afstik.sim.metrics.tracking_metrics] reports
    #: them.
    metrics: dict
    #: (2, n) velocity- and acceleration-limit saturation counts per joint.
    saturations: np.ndarray
    #: Under measurement noise, the same metrics of the measured error; else None.
    measured: dict | None = None


def run_group(built, key, transient, settle_tol) -> list[GroupRun]:
    """Run every built scenario of one group.

    Returns one [`GroupRun`][afstik.fast.batch_kernel.GroupRun] ``(status, reason, samples, metrics,
    saturations)`` per scenario, in order;
    [`afstik.studies.batch`][afstik.studies.batch] turns them into its result documents (this module
    never imports it, so the two do not import each other).
    """
    m = key[1]
    docs: list[GroupRun] = []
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


def _run_chunk(built, key, transient, settle_tol) -> list[GroupRun]:
    n, m, inv = key
    R = len(built)
    noise_start = np.full(R, -1, dtype=np.int64)
    traj_code = np.empty(R, dtype=np.int64)
    traj_p = np.empty((R, 8))
    noise_parts, rows = [], 0
    for r, b in enumerate(built):
        pcode = path_code(b.trajectory)
        assert pcode is not None, "afstik.studies.batch sends only paths the kernel evaluates"
        traj_code[r], traj_p[r] = pcode
        if b.noise is not None:
            noise_start[r] = rows
            noise_parts.append(b.noise)
            rows += b.noise.shape[0]
    robot = stack_records(
        [
            pack_robot(b.controller.model, b.plant, b.plant is not b.controller.model
                       or b.noise is not None)
            for b in built
        ],
        PlanarRobot,
    )  # fmt: skip
    lim = stack_records([pack_plant_limits(b.actuators, b.delay_steps, n) for b in built],
                        PlantLimits)  # fmt: skip
    setup = kernels.BatchSetup(
        np.array([b.q0 for b in built], dtype=float).reshape(R, n),
        np.array([b.qd0 for b in built], dtype=float).reshape(R, n),
        np.array([b.scenario.dt for b in built], dtype=float),
        np.array([b.n_samples for b in built], dtype=np.int64),
        np.array([b.scenario.error_bound for b in built], dtype=float),
        np.concatenate(noise_parts) if noise_parts else np.zeros((0, m)),
        noise_start,
    )
    samples, path_id = _shared_paths(built, traj_code, m)
    # rows M_MEASURED..: the measured error's metrics of the noisy runs
    summary = Summary(np.zeros((R, 2 * kernels.N_METRIC_ROWS, m)), float(transient),
                      float(settle_tol), np.zeros((R, 4, max(n, m))), np.zeros((R, m)))  # fmt: skip
    out = Outcome(*(np.zeros(R, dtype=np.int64) for _ in range(3)))
    kernels.run_batch(
        robot,
        stack_controllers([pack_controller(b.controller, b.scenario.dt) for b in built]),
        kernels.BatchPaths(traj_code, traj_p, samples, path_id),
        setup,
        lim,
        summary,
        out,
        Dims((0,) * n, (0,) * m, (0,) * (inv + 1)),
    )
    axes = built[0].controller.model.axes
    return [
        _outcome(int(out.last[r]), int(out.code[r]), int(out.axis[r]), setup.dt[r],
                 setup.bound[r], axes, summary.metrics[r], lim.counts[r], noise_start[r] >= 0)
        for r in range(R)
    ]  # fmt: skip


def _outcome(last, code, axis, dt, bound, axes, M, counts, noisy) -> GroupRun:
    """One run's [`GroupRun`][afstik.fast.batch_kernel.GroupRun] from the kernel's outputs
    (``noisy``: the run had measurement noise, its measured metrics are in ``M``)."""
    met = _metrics(M, last, dt, axes)
    measured = _metrics(M[records.M_MEASURED :], last, dt, axes) if noisy else None
    # the gains' statistics (accumulated once, in the first block) belong to both
    for i, a in enumerate(axes):
        for name, v in gain_stats(M, i).items():
            met.setdefault(name, {})[a] = v
            if measured is not None:
                measured.setdefault(name, {})[a] = v
    if code == kernels.OK:
        return GroupRun("ok", "", last, met, counts, measured)
    t_k = (np.arange(last) * dt)[-1]
    if code == kernels.BIG_E:
        why = f"|e_{axes[axis]}| exceeds the error bound {bound:g}"
    else:
        why = _REASON[code]
    return GroupRun("diverged", f"t = {t_k:.6g} s: {why}", last, met, counts, measured)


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
    K = records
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
