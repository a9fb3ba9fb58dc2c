"""``afstik tune``: every method tuned alike, judged on held-out scenarios.

The paper's defaults are one point in a large design space; the fair
question is whether fuzzy self-tuning beats fixed gains when every method is
tuned by the same optimizer, with the same budget, on the same training
scenarios, and judged on scenarios it has not seen.

One concept per module:

* [`spaces`][afstik.tuning.spaces]: what each method may change (the unit box);
* [`supervisor_space`][afstik.tuning.supervisor_space]: the numbers of a user's own
  supervisor spec (``afstik tune --supervisor FILE``);
* [`scenarios`][afstik.tuning.scenarios]: the seeded ``train``, ``test`` and ``paper`` sets;
* [`spec`][afstik.tuning.spec]: [`TuneSpec`][afstik.tuning.spec.TuneSpec], one tune in plain
  values (``tune.toml``, ``afstik tune --config``);
* [`objective`][afstik.tuning.objective]: one evaluation = one batch-kernel call;
* [`optimizer`][afstik.tuning.optimizer]: CMA-ES (``cma``, the ``tune`` extra), resume, the driver;
* [`report`][afstik.tuning.report]: held-out rows and tables, the convergence plot;
* [`result`][afstik.tuning.result]: [`TuningResult`][afstik.tuning.result.TuningResult], its files.

See docs/tuning.md for the design and the study.
"""

from afstik.tuning.optimizer import DEFAULT_BUDGET, QUICK_BUDGET, run_tuning
from afstik.tuning.result import TuningResult
from afstik.tuning.spec import TuneSpec, tune_spec

__all__ = ["run_tuning", "TuningResult", "TuneSpec", "tune_spec", "DEFAULT_BUDGET", "QUICK_BUDGET"]
