"""A run's desired path sampled by the batch kernel's compiled path codes.

[`sample_path`][afstik.fast.path_samples.sample_path] gives ``(x_d, xd_d, xdd_d)`` at the
sample times of a run, as ``trajectory.evaluate(t)`` does, for the paths that have a
kernel code ([`path_code`][afstik.fast.pack.path_code]: figure-eight, circle, butterfly,
rose, with or without a constant orientation), by one compiled loop over
`afstik.fast.kernels.traj_eval`, the formulas the batch evaluates in its
loop, into preallocated arrays. The values agree with numpy's to round-off (the
tests hold them to 1e-12); the other paths return None and keep numpy's evaluation.
"""

from __future__ import annotations

import numpy as np

from afstik.fast.jit import JIT, compiled
from afstik.fast.kernels import traj_eval
from afstik.fast.pack import path_code

__all__ = ["sample_path", "fill_path"]


@compiled(JIT)
def fill_path(code, P, t, XD, VD, AD):
    """Rows ``k`` of ``XD, VD, AD`` (N, m): the path of ``code`` and ``P`` at ``t[k]`` (s)."""
    m = XD.shape[1]
    for k in range(t.shape[0]):
        traj_eval(code, P, t[k], m, XD[k], VD[k], AD[k])


def sample_path(trajectory, t) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """``trajectory.evaluate(t)`` by the compiled path code, or None if the path has none.

    ``t`` (N,) s; returns ``x_d`` (m, rad), ``xd_d`` (per s), ``xdd_d`` (per s^2), each
    (N, dim) and C-contiguous.
    """
    pcode = path_code(trajectory)
    if pcode is None:
        return None
    code, P = pcode
    t = np.ascontiguousarray(t, dtype=float).reshape(-1)
    out = np.empty((3, len(t), trajectory.dim))
    fill_path(code, P, t, out[0], out[1], out[2])
    return out[0], out[1], out[2]
