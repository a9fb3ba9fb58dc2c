"""``afstik tune``: every method tuned alike, judged on held-out scenarios.

One concept per module:

* :mod:`~afstik.tuning.spaces`: what each method may change (the unit box);
* :mod:`~afstik.tuning.scenarios`: the seeded ``train``, ``test``, ``ood`` and ``paper`` sets;
* :mod:`~afstik.tuning.objective`: one evaluation = one batch-kernel call;
* :mod:`~afstik.tuning.optimizer`: CMA-ES (``cma``, the ``tune`` extra), resume, the driver;
* :mod:`~afstik.tuning.report`: held-out rows and tables, the convergence plot;
* :mod:`~afstik.tuning.ablation`: the frozen-gains ablation, when gains settle;
* :mod:`~afstik.tuning.result`: :class:`~afstik.tuning.result.TuningResult`, its files.

See docs/tuning.md for the design and the study.
"""

from afstik.tuning.optimizer import DEFAULT_BUDGET, QUICK_BUDGET, run_tuning
from afstik.tuning.result import TuningResult

__all__ = ["run_tuning", "TuningResult", "DEFAULT_BUDGET", "QUICK_BUDGET"]
