"""The 80,001-step planar2 figure-eight against a minimal compiled loop (its floor).

    python benchmarks/step_floor.py [--repeat 15] [--against DIR]

The floor is a compiled loop written here, independent of afstik's kernels,
that does the arithmetic one step of the run needs and nothing else: read the
sampled path (``x_d, xd_d, xdd_d``), planar fk, J and Jdot, the 2x2 DLS solve
with variable damping, the gain law (fixed PD for the CIK floor; the 7-rule
fuzzy supervisor of RRBSI-AFSTIK for the fuzzy floor) and the zero-order hold.
It records nothing. Against it: the compiled kernel of this checkout
(``afstik.fast.simulate_fast.run_arrays``, which records every time series),
and the whole ``afstik.simulate`` call (set-up, path sampling and the result
object included). Times are the minimum of ``--repeat`` rounds, the variants
interleaved in each round so that load from other processes hits all of them.

With ``--against DIR`` (the root of another checkout, e.g. a ``git worktree``
of the base revision) that checkout's kernel files (``src/afstik/fast``) are
imported into the same process as a package of their own and timed in the
same rounds ("base kernel ...").

Also the in-kernel fuzzy evaluation (ns per axis; ``fuzzy_gains_many`` on
100,000 points). Prints one Markdown table and a JSON line.
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import re
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import afstik  # noqa: E402
from afstik.fast import kernels  # noqa: E402
from afstik.fast.pack import pack_controller  # noqa: E402
from afstik.fast.simulate_fast import run_arrays  # noqa: E402
from afstik.studies.experiments import EXPERIMENTS  # noqa: E402

N = 80_001
DT = 1e-3


@njit(cache=True, error_model="numpy")
def _tri(x, lo, w, k_max):
    """Cell and the two memberships of ``x`` on a uniform partition from ``lo``, width ``w``."""
    k = min(max(int((x - lo) / w), 0), k_max)
    d = (x - (lo + k * w)) / w
    return k, 1.0 - d, d


@njit(cache=True, error_model="numpy")
def floor_loop(a, XD, VD, AD, q0, fuzzy, kp0, kd0, cp, cd, eps, lmax):  # noqa: PLR0913
    """The floor: one step of path, fk, J, Jdot, the gain law, DLS and the hold, N times."""
    q0_, q1 = q0[0], q0[1]
    v0 = 0.0
    v1 = 0.0
    h2 = 0.5 * DT * DT
    lam_sum = 0.0
    for k in range(XD.shape[0]):
        t0 = q0_
        t1 = q0_ + q1
        c0, s0, c1, s1 = math.cos(t0), math.sin(t0), math.cos(t1), math.sin(t1)
        w0 = v0
        w1 = v0 + v1
        x0 = a[0] * c0 + a[1] * c1
        x1 = a[0] * s0 + a[1] * s1
        J00, J01 = -(a[0] * s0 + a[1] * s1), -a[1] * s1
        J10, J11 = a[0] * c0 + a[1] * c1, a[1] * c1
        D00 = -(a[0] * c0 * w0 + a[1] * c1 * w1)
        D01 = -a[1] * c1 * w1
        D10 = -(a[0] * s0 * w0 + a[1] * s1 * w1)
        D11 = -a[1] * s1 * w1
        e0 = XD[k, 0] - x0
        e1 = XD[k, 1] - x1
        ed0 = VD[k, 0] - (J00 * v0 + J01 * v1)
        ed1 = VD[k, 1] - (J10 * v0 + J11 * v1)
        if fuzzy:  # 7 sets on d = |e| - |e_dot| in [-1, 1]
            d = min(abs(e0), 1.0) - min(abs(ed0), 1.0)
            i, m0, m1 = _tri(min(max(d, -1.0), 1.0), -1.0, 1.0 / 3.0, 5)
            kp_0 = m0 * cp[i] + m1 * cp[i + 1]
            kd_0 = m0 * cd[i] + m1 * cd[i + 1]
            d = min(abs(e1), 1.0) - min(abs(ed1), 1.0)
            i, m0, m1 = _tri(min(max(d, -1.0), 1.0), -1.0, 1.0 / 3.0, 5)
            kp_1 = m0 * cp[i] + m1 * cp[i + 1]
            kd_1 = m0 * cd[i] + m1 * cd[i + 1]
        else:
            kp_0, kd_0, kp_1, kd_1 = kp0, kd0, kp0, kd0
        b0 = AD[k, 0] + kd_0 * ed0 + kp_0 * e0 - (D00 * v0 + D01 * v1)
        b1 = AD[k, 1] + kd_1 * ed1 + kp_1 * e1 - (D10 * v0 + D11 * v1)
        g00 = J00 * J00 + J01 * J01
        g01 = J00 * J10 + J01 * J11
        g11 = J10 * J10 + J11 * J11
        lo = 0.5 * (g00 + g11) - math.hypot(0.5 * (g00 - g11), g01)
        sig = math.sqrt(lo) if lo > 0.0 else 0.0
        lam2 = 0.0
        if sig < eps:
            r = sig / eps
            lam2 = (1.0 - r * r) * lmax * lmax
        g00 += lam2
        g11 += lam2
        det = g00 * g11 - g01 * g01
        y0 = (g11 * b0 - g01 * b1) / det
        y1 = (g00 * b1 - g01 * b0) / det
        a0 = J00 * y0 + J10 * y1
        a1 = J01 * y0 + J11 * y1
        lam_sum += lam2
        q0_ += DT * v0 + h2 * a0
        q1 += DT * v1 + h2 * a1
        v0 += DT * a0
        v1 += DT * a1
    return q0_ + q1 + v0 + v1 + lam_sum


def load_fast(root: Path):
    """``simulate_fast`` and ``pack`` of the checkout at ``root`` (as ``afstik_fast_other``)."""
    name = "afstik_fast_other"
    pkg = Path("/tmp") / "afstik_step_floor" / name
    pkg.mkdir(parents=True, exist_ok=True)
    (pkg / "__init__.py").write_text("")
    mods = "kernels|pack|simulate_fast|batch_kernel|step|records"
    for f in (root / "src" / "afstik" / "fast").glob("*.py"):
        if f.stem not in mods.split("|"):
            continue
        src = f.read_text()
        src = re.sub(rf"afstik\.fast\.({mods})\b", rf"{name}.\1", src)
        src = re.sub(rf"from afstik\.fast import ({mods})\b", rf"from {name} import \1", src)
        target = pkg / f.name
        if not target.exists() or target.read_text() != src:
            target.write_text(src)
    sys.path.insert(0, str(pkg.parent))
    return importlib.import_module(f"{name}.simulate_fast"), importlib.import_module(f"{name}.pack")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--against", default=None, help="root of another checkout to time alongside")
    args = ap.parse_args(argv)
    exp = EXPERIMENTS["planar2"]
    arm = exp.kinematics()
    traj = exp.path()
    t = np.arange(N) * DT
    x_d, xd_d, xdd_d = (np.ascontiguousarray(v) for v in traj.evaluate(t))
    q0 = np.array(exp.q0, dtype=float)
    a = np.asarray(arm.a, dtype=float)
    cp = np.linspace(0.0, 1.0, 7) * 400.0 + 50.0
    cd = np.linspace(0.0, 1.0, 7) * 40.0 + 10.0
    ctrls = {m: afstik.make_controller(m, arm) for m in ("cik", "rrbsi-afstik")}
    fl = {
        "floor cik": lambda: floor_loop(
            a, x_d, xd_d, xdd_d, q0, False, 100.0, 20.0, cp, cd, 0.05, 0.05
        ),  # fmt: skip
        "floor fuzzy": lambda: floor_loop(
            a, x_d, xd_d, xdd_d, q0, True, 100.0, 20.0, cp, cd, 0.05, 0.05
        ),  # fmt: skip
    }
    variants = dict(fl)
    for m, c in ctrls.items():
        variants[f"kernel {m}"] = lambda c=c: run_arrays(
            c, arm, q0, np.zeros(2), x_d, xd_d, xdd_d, None, DT, 10.0
        )
        variants[f"simulate {m}"] = lambda c=c: afstik.simulate(c, traj, exp.q0, duration=80.0)
    if args.against:
        other, other_pack = load_fast(Path(args.against))
        for m, c in ctrls.items():
            variants[f"base kernel {m}"] = lambda c=c: other.run_arrays(
                c, arm, q0, np.zeros(2), x_d, xd_d, xdd_d, None, DT, 10.0
            )
    c7 = pack_controller(ctrls["rrbsi-afstik"])
    rng = np.random.default_rng(0)
    E, ED = rng.uniform(-0.2, 0.2, 100_000), rng.uniform(-2, 2, 100_000)
    KP, KD = np.empty_like(E), np.empty_like(E)
    variants["fuzzy_gains_many"] = lambda: kernels.fuzzy_gains_many(c7, E, ED, KP, KD)
    if args.against:
        ok = importlib.import_module(other_pack.__name__.replace(".pack", ".kernels"))
        o7 = other_pack.pack_controller(ctrls["rrbsi-afstik"])
        variants["base fuzzy_gains_many"] = lambda: ok.fuzzy_gains_many(o7, E, ED, KP, KD)
    for fn in variants.values():
        fn()  # compile / load from cache
    best = dict.fromkeys(variants, float("inf"))
    for _ in range(args.repeat):
        for name, fn in variants.items():
            t0 = time.perf_counter()
            fn()
            best[name] = min(best[name], time.perf_counter() - t0)
    fuzzy_ns = best.pop("fuzzy_gains_many") / E.size * 1e9
    base_fuzzy_ns = best.pop("base fuzzy_gains_many", float("nan")) / E.size * 1e9
    rows = ["| variant | ms | vs floor |", "|---|---:|---:|"]
    for name, s in best.items():
        ref = best["floor fuzzy" if "afstik" in name or "fuzzy" in name else "floor cik"]
        rows.append(f"| {name} | {s * 1e3:.2f} | {s / ref:.2f}x |")
    rows.append(f"| fuzzy_gains_many, ns per axis | {fuzzy_ns:.1f} | |")
    if args.against:
        rows.append(f"| base fuzzy_gains_many, ns per axis | {base_fuzzy_ns:.1f} | |")
    print("\n".join(rows))
    print(
        json.dumps({"best_s": best, "fuzzy_ns_per_axis": fuzzy_ns, "base_fuzzy_ns": base_fuzzy_ns})
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
