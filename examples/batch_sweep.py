"""A batch sweep, then its plot: how the CIK gain K sets the tracking error.

Runs the paper's two-link arm on the figure-eight with fixed gains
``Kp = K`` (1/s^2) for eight values of K from 10 to 1000, once with the
paper's ``Kd = Kp`` and once with the critically damped ``Kd = 2 sqrt(Kp)``
(1/s): 16 runs in one :func:`afstik.run_batch` call (the compiled batch kernel
runs them in parallel). The runs are written with :func:`afstik.studies.batch.write_batch`
(``runs.csv``, ``runs.json``, ``summary.json``) and the IAE of the y error
(m s) against K is plotted to ``iae_vs_gain.png``.

With ``Kd = Kp`` the error dynamics ``s^2 + K s + K`` keep a slow pole near
-1/s whatever K is, so the IAE stops improving; with critical damping it keeps
falling as K grows.

Run: ``python examples/batch_sweep.py [OUT_DIR]``. ``AFSTIK_EXAMPLE_DURATION``
(s) shortens every run (the tests set it); the default is 10 s.
"""

import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from afstik import Scenario, run_batch  # noqa: E402
from afstik.studies.batch import write_batch  # noqa: E402

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/examples/batch_sweep")
duration = float(os.environ.get("AFSTIK_EXAMPLE_DURATION", 10.0))  # s
gains = np.geomspace(10.0, 1000.0, 8)  # 1/s^2
laws = {"Kd = Kp (paper)": lambda k: k, "Kd = 2 sqrt(Kp)": lambda k: 2.0 * np.sqrt(k)}

scenarios = [
    Scenario(method="cik", kp=float(k), kd=float(kd_of(k)), duration=duration)
    for kd_of in laws.values()
    for k in gains
]
result = run_batch(scenarios)
print(f"{len(scenarios)} runs: {result.counts}")
write_batch(result, out)

iae = result.metric("IAE", "y").reshape(len(laws), len(gains))  # m s
fig, ax = plt.subplots(figsize=(6, 3.5))
for label, row in zip(laws, iae, strict=True):
    ax.loglog(gains, row, "o-", label=label)
ax.set_xlabel("K = Kp (1/s²)")
ax.set_ylabel("IAE of e_y (m·s)")
ax.set_title(f"CIK on the figure-eight, {duration:g} s")
ax.grid(True, which="both", alpha=0.3)
ax.legend()
fig.tight_layout()
fig.savefig(out / "iae_vs_gain.png", dpi=100)
for label, row in zip(laws, iae, strict=True):
    print(f"{label}: IAE y from {row[0]:.3g} (K = 10) to {row[-1]:.3g} m s (K = 1000)")
print(f"wrote {out}/runs.csv and {out}/iae_vs_gain.png")
