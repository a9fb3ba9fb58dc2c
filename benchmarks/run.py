"""afstik benchmarks, side by side in one process: ``python benchmarks/run.py``.

Prints Markdown tables of medians (after warm-up) and ratios, and writes them
to ``benchmarks/results/results.md`` and ``results.json``:

1. fuzzy inference per evaluation: afstik (readable and compiled) against
   simpful, scikit-fuzzy and pyfuzzylite on the same 7-, 16- and 49-rule bases;
2. inverse kinematics of the whole 2-DOF figure-eight at 1 kHz: afstik (each
   method) against roboticstoolbox-python's C++ ``ik_LM`` (warm-started per
   waypoint) and ikpy (on a subsample);
3. robot steps per second, single run and batch;
4. the paper's complexity claim: 7 vs 16 vs 49 rules inside the fast path;
5. the performance targets, met or missed, with a profile where missed.

Options: ``--quick`` (smaller batch and fewer repeats), ``--out DIR``.
Libraries that are not installed are reported as such. pyfuzzylite needs
numpy < 2 and runs in its own venv (``AFSTIK_FUZZYLITE_PYTHON``; see
``benchmarks/README.md``).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
SRC = HERE.parent / "src"
if (SRC / "afstik").is_dir():  # benchmark this checkout, not another installed copy
    sys.path.insert(0, str(SRC))
sys.path.insert(0, str(HERE))

import numpy as np  # noqa: E402

import afstik  # noqa: E402
from afstik.controllers import make_controller  # noqa: E402
from afstik.fast import kernels  # noqa: E402
from afstik.fast.pack import pack_controller  # noqa: E402
from afstik.fuzzy.supervisor import FuzzySupervisor  # noqa: E402
from afstik.io import write_json, write_text  # noqa: E402
from afstik.studies.batch import Scenario, run_batch  # noqa: E402
from afstik.studies.experiments import EXPERIMENTS  # noqa: E402

RULES = {"rrbsi-afstik": 7, "rrb-afstik": 16, "afstik": 49}
#: pyfuzzylite's own environment (it needs numpy < 2): benchmarks/README.md
FUZZYLITE_VENV = Path(__file__).resolve().parents[1] / ".venv-fuzzylite"
FUZZYLITE_PY = os.environ.get("AFSTIK_FUZZYLITE_PYTHON", str(FUZZYLITE_VENV / "bin" / "python"))


def median_time(fn, repeat=5, warmup=1):
    """Median wall time of ``fn()`` (s) after ``warmup`` calls."""
    for _ in range(warmup):
        fn()
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


def fmt(v, unit=""):
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "–"
    if abs(v) >= 100:
        s = f"{v:,.0f}"
    elif abs(v) >= 1:
        s = f"{v:.3g}"
    else:
        s = f"{v:.3g}"
    return s + unit


def table(header, rows) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def machine() -> dict:
    def sh(cmd):
        try:
            return subprocess.run(cmd, capture_output=True, text=True, timeout=10).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""

    import numba

    return {
        "date_utc": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "nproc": sh(["nproc"]),
        "lscpu": "\n".join(sh(["lscpu"]).splitlines()[:10]),
        "load_average": list(os.getloadavg()),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
    }


# -- 1. fuzzy inference -------------------------------------------------------------------
def _inputs(rule_base, e, ed):
    """The rule base's own inputs (clipped), as the libraries get them."""
    e, ed = np.clip(e, -0.1, 0.1), np.clip(ed, -0.1, 0.1)
    if rule_base == "afstik":
        return ed, e
    if rule_base == "rrb-afstik":
        return np.abs(ed), np.abs(e)
    return np.abs(e) - np.abs(ed), np.zeros_like(e)


def _afstik_fuzzy(rb, e, ed, nsc):
    """afstik's own timings for one rule base (ns per evaluation) and the reference u.

    ``u = (kp - 1) / 999`` in [0, 1] is what the libraries compute (the paper's
    gain range is [1, 1000]); the compiled path returns kp and kd together.
    """
    nb = e.size
    sup = FuzzySupervisor(rb)

    def u_of(e_, ed_):
        return (sup.gains(e_, ed_)[0] - 1.0) / 999.0

    ref = u_of(e, ed)
    c = pack_controller(make_controller(rb, afstik.planar2()))
    kp, kd = np.empty(nb), np.empty(nb)
    t_fast = median_time(lambda: kernels.fuzzy_gains_many(c, e, ed, kp, kd), 7)
    out = (kp - 1.0) / 999.0
    kp2, kd2 = np.empty(nb), np.empty(nb)
    t_dense = median_time(lambda: kernels.fuzzy_gains_dense_many(c, e, ed, kp2, kd2), 7)
    dense = (kp2 - 1.0) / 999.0
    t_py_b = median_time(lambda: u_of(e, ed), 5)

    def py_scalar():
        for k in range(nsc):
            u_of(e[k : k + 1], ed[k : k + 1])

    t_py_s = median_time(py_scalar, 3) / nsc
    entry = {
        "afstik_fast_ns": t_fast / nb * 1e9,
        "afstik_fast_dense_ns": t_dense / nb * 1e9,
        "afstik_python_scalar_ns": t_py_s * 1e9,
        "afstik_python_batched_ns": t_py_b / nb * 1e9,
        "fast_max_diff": float(np.abs(out - ref).max()),
        "fast_dense_max_diff": float(np.abs(dense - ref).max()),
    }
    return entry, ref


def bench_fuzzy(quick: bool) -> tuple[list, dict]:
    import fuzzy_libs

    rng = np.random.default_rng(0)
    nb = 20_000
    e, ed = rng.uniform(-0.12, 0.12, nb), rng.uniform(-0.12, 0.12, nb)
    nsc = 200 if quick else 500
    rows, raw = [], {}
    fl_res = _fuzzylite(e[:2000], ed[:2000])
    for rb, nr in RULES.items():
        entry, ref = _afstik_fuzzy(rb, e, ed, nsc)
        entry["rules"] = nr
        a, b = _inputs(rb, e, ed)
        for lib, builder in (
            ("simpful", fuzzy_libs.simpful_engine),
            ("skfuzzy", fuzzy_libs.skfuzzy_engine),
        ):
            try:
                scalar, batched = builder(rb)
            except ImportError:
                entry[lib] = "not installed"
                continue
            ns = min(nsc, 300)
            u = np.array([scalar(a[k], b[k]) for k in range(ns)])

            def run_scalar(scalar=scalar, ns=ns, a=a, b=b):
                for k in range(ns):
                    scalar(a[k], b[k])

            d = {"scalar_ns": median_time(run_scalar, 3) / ns * 1e9}
            d["max_diff"] = float(np.abs(u - ref[:ns]).max())
            if batched is not None:
                m = 2000
                d["batched_ns"] = (
                    median_time(lambda bt=batched, m=m, a=a, b=b: bt(a[:m], b[:m]), 3) / m * 1e9
                )
            entry[lib] = d
        if isinstance(fl_res, dict) and rb in fl_res:
            r = fl_res[rb]
            u = np.asarray(r["u"])
            entry["pyfuzzylite"] = {
                "scalar_ns": r["scalar_ns"],
                "batched_ns": r["batched_ns"],
                "max_diff": float(np.abs(u - ref[: len(u)]).max()),
            }
        else:
            entry["pyfuzzylite"] = fl_res if isinstance(fl_res, str) else "not installed"
        raw[rb] = entry
        for impl, key, kb in (
            ("afstik fast (in-kernel, per axis)", "afstik_fast_ns", None),
            ("afstik fast, every rule evaluated", "afstik_fast_dense_ns", None),
            ("afstik readable (numpy)", "afstik_python_scalar_ns", "afstik_python_batched_ns"),
        ):
            rows.append(
                [
                    rb,
                    nr,
                    impl,
                    fmt(entry[key]),
                    fmt(entry[kb]) if kb else "–",
                    "0 (oracle)" if "readable" in impl else fmt(entry["fast_max_diff"]),
                ]
            )
        for lib in ("simpful", "skfuzzy", "pyfuzzylite"):
            d = entry[lib]
            if isinstance(d, str):
                rows.append([rb, nr, lib, d, "–", "–"])
            else:
                rows.append(
                    [rb, nr, lib, fmt(d["scalar_ns"]), fmt(d.get("batched_ns")), fmt(d["max_diff"])]
                )
    return rows, raw


def _fuzzylite(e, ed):
    import fuzzy_libs

    if not Path(FUZZYLITE_PY).exists():
        return f"not installed (no {FUZZYLITE_PY}; see benchmarks/README.md)"
    specs, a_all, b_all = [], {}, {}
    for rb in RULES:
        specs.append(fuzzy_libs.spec(rb))
        a_all[rb], b_all[rb] = _inputs(rb, e, ed)
    res = {}
    for s in specs:
        rb = s["rule_base"]
        doc = {"specs": [s], "a": a_all[rb].tolist(), "b": b_all[rb].tolist(), "repeat": 3}
        try:
            p = subprocess.run(
                [FUZZYLITE_PY, str(HERE / "_fuzzylite_worker.py")],
                input=json.dumps(doc),
                capture_output=True,
                text=True,
                timeout=600,
            )
        except (OSError, subprocess.SubprocessError) as exc:
            return f"failed ({exc})"
        if p.returncode != 0:
            last = (p.stderr.strip().splitlines() or ["?"])[-1]
            return "not installed" if "ModuleNotFoundError" in last else f"failed ({last})"
        res.update(json.loads(p.stdout))
    return res


# -- 2. inverse kinematics of the whole figure-eight ---------------------------------------
def bench_ik(quick: bool) -> tuple[list, dict]:
    exp = EXPERIMENTS["planar2"]
    arm = exp.kinematics()
    traj = exp.path()
    t = np.arange(80_001) * 1e-3
    x_d = traj.evaluate(t)[0]
    late = t >= 2.0
    rows, raw = [], {}
    for label, method, opts in (
        ("cik", "cik", {}),
        ("csosm-aik", "csosm-aik", {}),
        ("afstik", "afstik", {}),
        ("rrb-afstik", "rrb-afstik", {}),
        ("rrbsi-afstik", "rrbsi-afstik", {}),
        ("rrbsi-afstik+critical", "rrbsi-afstik", {"kd_mode": "critical"}),
    ):
        ctrl = afstik.make_controller(method, arm, **opts)
        res = afstik.simulate(ctrl, traj, exp.q0, duration=80.0)
        wall = median_time(lambda ctrl=ctrl: afstik.simulate(ctrl, traj, exp.q0, duration=80.0), 5)
        err = np.hypot(*(res.e.T))
        raw[label] = {
            "wall_s": wall,
            "max_err_m": float(err.max()),
            "max_err_after_2s_m": float(err[late].max()),
        }
        rows.append(
            [
                f"afstik {label} (fast)",
                "80,001",
                fmt(wall * 1e3, " ms"),
                "1",
                fmt(err.max()),
                fmt(err[late].max()),
            ]
        )
    base = raw["rrbsi-afstik"]["wall_s"]
    for r in rows:
        key = r[0].removeprefix("afstik ").removesuffix(" (fast)")
        r[3] = fmt(raw[key]["wall_s"] / base) + "x"
    # roboticstoolbox C++ ik_LM, warm-started from the previous solution
    try:
        import roboticstoolbox as rtb

        ets = rtb.ET.Rz() * rtb.ET.tx(1.0) * rtb.ET.Rz() * rtb.ET.tx(1.0)
        mask = np.array([1.0, 1, 0, 0, 0, 0])
        T = np.tile(np.eye(4), (len(t), 1, 1))
        T[:, 0, 3], T[:, 1, 3] = x_d[:, 0], x_d[:, 1]

        def rtb_solve():
            q = np.array(exp.q0, dtype=float)
            Q = np.empty((len(t), 2))
            for k in range(len(t)):
                q = ets.ik_LM(T[k], q0=q, mask=mask, ilimit=30, slimit=1, joint_limits=False)[0]
                Q[k] = q
            return Q

        t0 = time.perf_counter()
        Q = rtb_solve()
        wall = time.perf_counter() - t0
        if not quick:
            wall = min(wall, median_time(rtb_solve, 2, 0))
        err = np.hypot(
            *(
                np.stack(
                    [np.cos(Q[:, 0]) + np.cos(Q.sum(1)), np.sin(Q[:, 0]) + np.sin(Q.sum(1))], 1
                )
                - x_d
            ).T
        )
        raw["rtb_ik_LM"] = {
            "wall_s": wall,
            "max_err_m": float(err.max()),
            "max_err_after_2s_m": float(err[late].max()),
            "version": rtb.__version__,
        }
        rows.append(
            [
                f"roboticstoolbox {rtb.__version__} ik_LM (C++), warm start",
                "80,001",
                fmt(wall * 1e3, " ms"),
                fmt(wall / base) + "x",
                fmt(err.max()),
                fmt(err[late].max()),
            ]
        )
    except ImportError:
        rows.append(["roboticstoolbox-python", "not installed", "–", "–", "–", "–"])
    # ikpy on every 100th waypoint (scipy optimiser, ~ms per call)
    try:
        import ikpy
        from ikpy.chain import Chain
        from ikpy.link import OriginLink, URDFLink

        chain = Chain(
            name="planar2",
            links=[
                OriginLink(),
                URDFLink("j1", [0, 0, 0], [0, 0, 0], rotation=[0, 0, 1]),
                URDFLink("j2", [1, 0, 0], [0, 0, 0], rotation=[0, 0, 1]),
                URDFLink("tip", [1, 0, 0], [0, 0, 0], joint_type="fixed"),
            ],
            active_links_mask=[False, True, True, False],
        )
        step = 100
        idx = np.arange(0, len(t), step)
        q = [0.0, exp.q0[0], exp.q0[1], 0.0]
        errs = []
        t0 = time.perf_counter()
        for k in idx:
            q = chain.inverse_kinematics([x_d[k, 0], x_d[k, 1], 0.0], initial_position=q)
            errs.append(np.hypot(*(chain.forward_kinematics(q)[:2, 3] - x_d[k])))
        wall = (time.perf_counter() - t0) * step
        errs = np.array(errs)
        raw["ikpy"] = {
            "wall_s_extrapolated": wall,
            "max_err_m": float(errs.max()),
            "subsample": step,
            "version": ikpy.__version__,
        }
        rows.append(
            [
                f"ikpy {ikpy.__version__}, warm start, every {step}th point (x{step})",
                f"{len(idx):,}",
                fmt(wall * 1e3, " ms"),
                fmt(wall / base) + "x",
                fmt(errs.max()),
                fmt(errs[t[idx] >= 2.0].max()),
            ]
        )
    except ImportError:
        rows.append(["ikpy", "not installed", "–", "–", "–", "–"])
    return rows, raw


# -- 3. steps per second, 4. complexity ---------------------------------------------------
def bench_steps(quick: bool) -> dict:
    exp = EXPERIMENTS["planar2"]
    arm = exp.kinematics()
    traj = exp.path()
    out = {}
    ctrl = afstik.make_controller("rrbsi-afstik", arm)
    out["single_fast_s"] = median_time(
        lambda: afstik.simulate(ctrl, traj, exp.q0, duration=80.0), 9 if not quick else 5
    )
    t_py = median_time(
        lambda: afstik.simulate(ctrl, traj, exp.q0, duration=10.0, backend="python"),
        3 if not quick else 1,
    )
    out["python_per_step_s"] = t_py / 10_001
    out["python_80001_est_s"] = out["python_per_step_s"] * 80_001
    out["single_ratio"] = out["python_80001_est_s"] / out["single_fast_s"]
    # profile of the single run: where the time goes
    t = afstik.sim.simulator.sample_times(1e-3, 80.0)
    out["profile_traj_eval_s"] = median_time(lambda: traj.evaluate(t), 5)
    xd = traj.evaluate(t)[0]
    out["profile_reach_s"] = median_time(
        lambda: afstik.paths.planar.check_reachable(arm, traj, t, xd), 5
    )
    from afstik.fast.simulate_fast import run_arrays

    x_d, xd_d, xdd_d = traj.evaluate(t)
    q0 = np.array(exp.q0)
    out["profile_kernel_s"] = median_time(
        lambda: run_arrays(ctrl, arm, q0, np.zeros(2), x_d, xd_d, xdd_d, None, 1e-3, 10.0), 7
    )
    # batch
    runs = 200 if quick else 1000
    sc = [Scenario(q0=(0.0, 0.9 * np.pi + 1e-4 * i)) for i in range(runs)]
    run_batch(sc[:4])  # warm-up (compile / cache load)
    walls, cpus, res = [], [], None
    for _ in range(1 if quick else 3):
        p0 = time.process_time()
        res = run_batch(sc)
        walls.append(res.elapsed_s)
        cpus.append(time.process_time() - p0)
    out["batch_runs"] = runs
    out["batch_wall_s"] = float(np.median(walls))
    out["batch_cpu_s"] = float(np.median(cpus))
    out["batch_steps"] = res.robot_steps
    out["batch_steps_per_s"] = res.robot_steps / out["batch_wall_s"]
    out["batch_counts"] = res.counts
    out["batch_cores_used"] = out["batch_cpu_s"] / out["batch_wall_s"]
    # complexity: a whole run per rule base and t-norm
    comp = {}
    for rb in RULES:
        for tn in ("product", "min"):
            c = afstik.make_controller(rb, arm, tnorm=tn)
            comp[f"{rb}/{tn}"] = median_time(
                lambda c=c: afstik.simulate(c, traj, exp.q0, duration=80.0), 5
            )
    for m in ("cik", "csosm-aik"):
        c = afstik.make_controller(m, arm)
        comp[m] = median_time(lambda c=c: afstik.simulate(c, traj, exp.q0, duration=80.0), 5)
    out["complexity_run_s"] = comp
    out["micro_ns"] = _micro()
    return out


def _micro() -> dict:
    """Per-step cost of the kernel's parts, each in its own compiled loop (ns)."""
    from numba import njit

    @njit
    def eval_loop(N, geo, q, qd, dims):
        x = np.zeros(2)
        J = np.zeros((2, 2))
        Jd = np.zeros((2, 2))
        cs = np.zeros((3, 2))
        acc = 0.0
        for _ in range(N):
            q[0] += 1e-6
            kernels.planar_evaluate(geo, q, qd, x, J, Jd, cs, dims)
            acc += x[0] + J[0, 0] + Jd[1, 1]
        return acc

    @njit
    def dls_loop(N, J, b, dims):
        G, W, y, qdd = np.zeros((2, 2)), np.zeros((2, 2)), np.zeros(2), np.zeros(2)
        acc = 0.0
        for _ in range(N):
            J[0, 0] += 1e-9
            acc += kernels.normal_equations(1, 0.05, 0.05, J, G, W, dims)
            kernels.back_substitute(1, J, G, b, y, qdd, dims)
            acc += qdd[0]
        return acc

    N = 200_000
    geo = np.vstack([np.ones(2), np.zeros(2), np.ones((2, 2))])  # lengths, offsets, S
    dims = kernels.Dims((0, 0), (0, 0), (0, 0))
    q, qd = np.array([0.1, 2.0]), np.array([0.1, 0.2])
    J, b = np.array([[1.0, 0.3], [0.2, 1.0]]), np.ones(2)
    return {
        "fk_J_Jdot": median_time(lambda: eval_loop(N, geo, q, qd, dims), 5) / N * 1e9,
        "dls_solve_2x2": median_time(lambda: dls_loop(N, J, b, dims), 5) / N * 1e9,
    }


# -- compile cost and reproduce --------------------------------------------------------
_FIRST = """
import time, numpy as np
t0 = time.perf_counter()
import afstik
from afstik.studies.batch import Scenario, run_batch
arm = afstik.planar2()
c = afstik.make_controller("rrbsi-afstik", arm)
r = afstik.simulate(c, afstik.FigureEight(), [0.0, 0.9 * np.pi], duration=1.0)
t1 = time.perf_counter()
run_batch([Scenario(duration=1.0)] * 2)
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


def bench_compile() -> dict:
    env = dict(os.environ, PYTHONPATH=str(SRC))
    with tempfile.TemporaryDirectory() as cache:
        env["NUMBA_CACHE_DIR"] = cache
        out = {}
        for name in ("cold", "cached"):
            p = subprocess.run(
                [sys.executable, "-c", _FIRST], env=env, capture_output=True, text=True, timeout=900
            )
            if p.returncode != 0:
                return {"error": p.stderr.strip().splitlines()[-1:]}
            single, batch = (float(v) for v in p.stdout.split())
            out[name] = {"single_run_s": single, "batch_s": batch}
    return out


def bench_reproduce() -> float:
    env = dict(os.environ, PYTHONPATH=str(SRC))
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        p = subprocess.run(
            [sys.executable, "-m", "afstik.cli", "reproduce", "--out", out, "--quiet"],
            env=env,
            capture_output=True,
            text=True,
            timeout=900,
        )
        wall = time.perf_counter() - t0
    return wall if p.returncode == 0 else float("nan")


# -- report -----------------------------------------------------------------------------
def bench_urdf(quick: bool):
    """Section 6: the Panda and UR5 per-step cost (benchmarks/panda_step.py), or why not."""
    try:
        import pinocchio  # noqa: F401
    except ImportError:
        return "not installed: pin (install the robots extra, `pip install '.[robots]'`)"
    sys.path.insert(0, str(HERE))
    import panda_step

    rows = panda_step.measure(steps=1000 if quick else 3000, repeat=3 if quick else 7)
    fast = [
        (variant, sec)
        for label, variant, sec, _ in rows
        if label == "panda (x, y, z)" and variant.endswith(", fast")
    ]
    target = "; ".join(
        f"{v[len('afstik ') : -len(', fast')]} {sec * 1e6:.1f} us "
        f"({'met' if sec <= 12e-6 else '**missed**'})"
        for v, sec in fast
    )
    return (
        panda_step.markdown(rows)
        + "\n\nTarget (the URDF step): one Panda step (x, y, z) of CIK or RRBSI-AFSTIK, Pinocchio "
        + f"included, <= 12 us: {target}."
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller batch, fewer repeats")
    ap.add_argument("--out", default=str(HERE / "results"), help="output folder")
    a = ap.parse_args(argv)
    say = lambda msg: print(msg, file=sys.stderr, flush=True)  # noqa: E731
    info = machine()
    say("compile cost (fresh numba cache in a subprocess) ...")
    comp = bench_compile()
    say("fuzzy inference ...")
    fz_rows, fz_raw = bench_fuzzy(a.quick)
    say("whole-trajectory IK ...")
    ik_rows, ik_raw = bench_ik(a.quick)
    say("steps per second, batch, complexity ...")
    st = bench_steps(a.quick)
    say("afstik reproduce ...")
    rep = bench_reproduce()
    say("per-step cost on URDF robots ...")
    urdf = bench_urdf(a.quick)

    md = [f"# afstik benchmarks ({info['date_utc']})", ""]
    md += [
        f"Machine: `nproc` = {info['nproc']}; load average at start "
        f"{', '.join(f'{v:.2f}' for v in info['load_average'])} (other jobs share the cores); "
        f"Python {info['python']}, numpy {info['numpy']}, numba {info['numba']}.",
        "",
        "```",
        info["lscpu"],
        "```",
        "",
    ]
    md += [
        "## 1. Fuzzy inference per evaluation (median ns)",
        "",
        "Scalar: one (e, e_dot) pair per call. Batched: per pair, in one call on an array. "
        "Agreement: max |u - u_afstik| over the points evaluated (u in [0, 1]).",
        "",
    ]
    md.append(
        table(
            ["rule base", "rules", "implementation", "scalar ns", "batched ns", "agreement"],
            fz_rows,
        )
    )
    md += [
        "",
        "## 2. Inverse kinematics of the whole figure-eight (80,001 waypoints, 1 kHz)",
        "",
        "Error: end-effector distance to x_d (m); the closed-loop methods start off the "
        "path (q0 = [0, 0.9 pi]), hence the column after the 2 s transient.",
        "",
    ]
    md.append(
        table(
            [
                "solver",
                "waypoints",
                "wall time",
                "vs rrbsi-afstik",
                "max error m",
                "max error after 2 s m",
            ],
            ik_rows,
        )
    )
    single_ms = st["single_fast_s"] * 1e3
    steps_single = 80_001 / st["single_fast_s"]
    md += ["", "## 3. Robot steps per second", ""]
    md.append(
        table(
            ["case", "wall", "robot-steps/s"],
            [
                [
                    "one 80,001-step planar2 rrbsi-afstik run, fast",
                    fmt(single_ms, " ms"),
                    fmt(steps_single),
                ],
                [
                    "same run, readable path (per-step time of a 10,001-step run x 80,001)",
                    fmt(st["python_80001_est_s"], " s"),
                    fmt(1 / st["python_per_step_s"]),
                ],
                [
                    f"batch of {st['batch_runs']:,} such runs "
                    f"({st['batch_cores_used']:.2f} cores busy on average)",
                    fmt(st["batch_wall_s"], " s"),
                    fmt(st["batch_steps_per_s"]),
                ],
            ],
        )
    )
    md += ["", "## 4. The complexity claim: 7 vs 16 vs 49 rules in the fast path", ""]
    crow = []
    for rb, nr in RULES.items():
        e = fz_raw[rb]
        crow.append(
            [
                f"{rb} ({nr} rules)",
                fmt(e["afstik_fast_ns"]),
                fmt(e["afstik_fast_dense_ns"]),
                fmt(st["complexity_run_s"][f"{rb}/product"] * 1e3, " ms"),
                fmt(st["complexity_run_s"][f"{rb}/min"] * 1e3, " ms"),
            ]
        )
    for m in ("cik", "csosm-aik"):
        crow.append([f"{m} (no fuzzy)", "–", "–", fmt(st["complexity_run_s"][m] * 1e3, " ms"), "–"])
    md.append(
        table(
            [
                "method",
                "ns per axis (live rules only)",
                "ns per axis (every rule)",
                "80,001-step run, product",
                "80,001-step run, min",
            ],
            crow,
        )
    )
    run7 = st["complexity_run_s"]["rrbsi-afstik/product"]
    run49 = st["complexity_run_s"]["afstik/product"]
    dense7, dense49 = (fz_raw[r]["afstik_fast_dense_ns"] for r in ("rrbsi-afstik", "afstik"))
    md += [
        "",
        "Only 2 (7-rule base) or 4 (16- and 49-rule bases) rules fire for any input, and "
        "the fast path visits only those. Measured here: a whole run with 49 rules takes "
        f"{run49 / run7:.2f}x the time of one with 7; evaluating every rule costs "
        f"{dense49 / dense7:.2f}x as much for 49 rules as for 7.",
        "",
    ]
    # targets
    fz_ns = fz_raw["rrbsi-afstik"]["afstik_fast_ns"]
    targets = [
        ("80,001-step planar2 rrbsi-afstik run <= 50 ms", single_ms <= 50, fmt(single_ms, " ms")),
        (
            ">= 30x faster than the readable path, same process",
            st["single_ratio"] >= 30,
            fmt(st["single_ratio"]) + "x",
        ),
        (
            "batch of 1,000 runs >= 1e7 robot-steps/s",
            st["batch_steps_per_s"] >= 1e7 and st["batch_runs"] >= 1000,
            f"{st['batch_steps_per_s']:.3g} ({st['batch_runs']} runs)",
        ),
        (
            "fuzzy evaluation in the fast path <= 100 ns per axis",
            max(fz_raw[r]["afstik_fast_ns"] for r in RULES) <= 100,
            ", ".join(f"{fz_raw[r]['afstik_fast_ns']:.3g}" for r in RULES) + " ns (7/16/49)",
        ),
        ("afstik reproduce <= 15 s with figures", rep <= 15, fmt(rep, " s")),
    ]
    md += ["## 5. Targets", ""]
    md.append(
        table(
            ["target", "met", "measured"],
            [[n, "yes" if ok else "**no**", v] for n, ok, v in targets],
        )
    )
    k = st["profile_kernel_s"]
    md += [
        "",
        "Profile of the single run (median): trajectory sampling "
        f"{st['profile_traj_eval_s'] * 1e3:.1f} ms, reachability check "
        f"{st['profile_reach_s'] * 1e3:.1f} ms, compiled loop {k * 1e3:.1f} ms "
        f"({k / 80_001 * 1e9:.0f} ns per step). Inside a step, measured in isolation: "
        f"fk + J + Jdot {st['micro_ns']['fk_J_Jdot']:.0f} ns, DLS solve (2x2, with "
        f"sigma_min) {st['micro_ns']['dls_solve_2x2']:.0f} ns, fuzzy gains "
        f"{fz_ns:.0f} ns per axis.",
        "",
    ]
    if not targets[2][1]:
        per_core = st["batch_cpu_s"] / st["batch_steps"] * 1e9
        need = 2 / 1e7 * 1e9  # ns per step per core for 1e7 steps/s on 2 cores
        md += [
            f"Batch target missed: {st['batch_cores_used']:.2f} cores were busy, so the limit "
            f"is the step itself: {per_core:.0f} ns of CPU per step per core, where 1e7 "
            f"steps/s on {info['nproc']} cores needs <= {need:.0f} ns. What would close it "
            "(docs/performance.md): the remaining runtime switches as compile-time constants "
            "(each such change measured 25-50% per step), SIMD across runs, unshared cores.",
            "",
        ]
    md += ["## 6. Per-step cost on URDF robots: Pinocchio, afstik, pink", ""]
    if urdf.startswith("not installed"):
        md += [urdf, ""]
    else:
        md += [
            "Microseconds per step, best of interleaved rounds (benchmarks/panda_step.py): "
            "Pinocchio's kinematics of one step (x, J, Jdot of the task frame: 4 calls), the one "
            'call the compiled URDF step makes, `simulate(..., backend="python" | "fast")` per '
            "sample (joint limits enforced), and one step of pink (FrameTask + PostureTask, "
            "QP solver daqp) on the same robot and path. The ratio column "
            "divides by Pinocchio's kinematics.",
            "",
            urdf,
            "",
        ]
    md += [
        "First-call compile cost (fresh numba cache, subprocess): "
        + (
            "; ".join(
                f"{n}: single run {v['single_run_s']:.1f} s, batch {v['batch_s']:.1f} s"
                for n, v in comp.items()
            )
            if "error" not in comp
            else str(comp)
        )
        + " (times include importing afstik and numba).",
        "",
    ]
    text = "\n".join(md) + "\n"
    print(text)
    out = Path(a.out)
    write_text(out / "results.md", text)
    write_json(
        out / "results.json",
        {
            "machine": info,
            "compile": comp,
            "fuzzy": fz_raw,
            "ik": ik_raw,
            "steps": st,
            "reproduce_s": rep,
            "urdf": urdf,
            "targets": [{"target": n, "met": bool(ok), "measured": v} for n, ok, v in targets],
        },
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
