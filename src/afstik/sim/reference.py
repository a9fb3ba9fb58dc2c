"""The desired path of a run at its sample times, compiled where the path has a kernel code.

[`desired_path`][afstik.sim.reference.desired_path] is ``trajectory.evaluate(t)``; for the
paths the batch kernel evaluates by a code ([`afstik.fast.path_samples`][afstik.fast.path_samples])
one compiled loop fills the three arrays (the same values to round-off, in about half the time
of numpy's evaluation and its temporaries), the other paths keep numpy's.
"""

from __future__ import annotations

import numpy as np

from afstik.fast import AVAILABLE
from afstik.fast.pack import path_code

__all__ = ["desired_path"]


def desired_path(trajectory, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(x_d, xd_d, xdd_d)`` of ``trajectory`` at the times ``t`` (s), each ``(N, dim)``."""
    if AVAILABLE and path_code(trajectory) is not None:
        # the kernels' import cost: only runs on a coded path pay it
        from afstik.fast.path_samples import sample_path

        out = sample_path(trajectory, t)
        if out is not None:
            return out
    return trajectory.evaluate(t)
