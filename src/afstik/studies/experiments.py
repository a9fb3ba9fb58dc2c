"""The paper's two experiments and the ``reproduce`` study.

* ``planar2``: the two-link arm (a1 = a2 = 1 m) on the figure-eight (eq. 18),
  ``q(0) = [0, 0.9 pi]`` rad, 80 s (Section 5.1, Table 4, Figs. 8-13).
* ``planar3``: the three-link arm (a1 = a2 = a3 = 1 m), task (x, y, phi), on
  the butterfly (intended form of eq. 23) with ``phi_d = 0``,
  ``q(0) = [pi, -pi/2, -pi/2]`` rad, 12 pi s (Section 5.2, Table 5, Figs. 14-20).

Every run uses dt = 1 ms, the zero-order-hold integrator and the DLS inverse.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from afstik.controllers import METHODS, make_controller
from afstik.errors import check_choice
from afstik.fuzzy.supervisor import FuzzySupervisor
from afstik.io import clean_stale_temps, write_json, write_text
from afstik.kinematics import ROBOTS
from afstik.paths.planar import make_trajectory
from afstik.sim.simulator import simulate
from afstik.studies.beside import Beside

if TYPE_CHECKING:
    from afstik.progress import Progress

__all__ = ["Experiment", "EXPERIMENTS", "PAPER_TABLES", "run_experiment", "reproduce"]


@dataclass(frozen=True)
class Experiment:
    """One of the paper's simulation set-ups."""

    robot: str
    trajectory: str
    q0: tuple[float, ...]
    duration: float
    table: str
    figures: dict = field(default_factory=dict)
    dt: float = 1e-3

    def kinematics(self):
        """The experiment's arm (a new [`PlanarArm`][afstik.kinematics.planar.PlanarArm])."""
        return ROBOTS[self.robot]()

    def path(self, phi: float = 0.0):
        """The experiment's path; ``phi`` (rad) is the orientation of pose tasks."""
        return make_trajectory(self.trajectory, self.kinematics().n_axes, phi=phi)


EXPERIMENTS = {
    "planar2": Experiment(
        robot="planar2",
        trajectory="figure-eight",
        q0=(0.0, 0.9 * np.pi),
        duration=80.0,
        table="table4",
        figures={"desired": 8, "errors_x": 9, "errors_y": 10, "path": 11, "kp": 12, "kd": 13},
    ),
    "planar3": Experiment(
        robot="planar3",
        trajectory="butterfly",
        q0=(np.pi, -np.pi / 2, -np.pi / 2),
        duration=12 * np.pi,
        table="table5",
        figures={"desired": 15, "errors_x": 16, "errors_y": 17, "path": 18, "kp": 19, "kd": 20},
    ),
}

#: Tables 4 and 5 as published (no unit is given in the paper).
PAPER_TABLES = {
    "table4": {
        "cik": {"IAE": (80.9, 100.3), "ISE": (60.6, 20.6), "ITAE": (140.2, 138.2)},
        "csosm-aik": {"IAE": (70.3, 70.8), "ISE": (5.6, 5.4), "ITAE": (86.2, 85.8)},
        "rrbsi-afstik": {"IAE": (65.5, 60.6), "ISE": (2.9, 1.9), "ITAE": (82.5, 80.2)},
    },
    "table5": {
        "cik": {"IAE": (95.2, 79.9), "ISE": (15.2, 60.5), "ITAE": (139.5, 142.4)},
        "csosm-aik": {"IAE": (83.004, 67.35), "ISE": (5.34, 6.87), "ITAE": (82.221, 85.325)},
        "rrbsi-afstik": {"IAE": (58.1, 62.9), "ISE": (2.6, 3.9), "ITAE": (78.5, 80.9)},
    },
}

#: Rows of the reproduced tables: (label, method, extra controller options).
VARIANTS: tuple[tuple[str, str, dict], ...] = tuple((m, m, {}) for m in METHODS) + (
    ("rrbsi-afstik+critical", "rrbsi-afstik", {"kd_mode": "critical"}),
    # the second reading of Table 1's title "dKp & dKd": K = K0 + dK, K0 = CIK's 450
    ("rrbsi-afstik+increment", "rrbsi-afstik", {"output": "increment"}),
)

TABLE_METRICS = ("IAE", "ISE", "ITAE", "max_abs_error", "rms_after_transient")


def run_experiment(
    name: str,
    method: str,
    *,
    dt: float | None = None,
    duration: float | None = None,
    inverse="dls",
    backend: str = "auto",
    **options,
):
    """Simulate one method on one of the paper's experiments; returns the result.

    ``dt`` and ``duration`` (s) default to the experiment's (1 ms; 80 s or 12 pi s).
    """
    check_choice("experiment", name, EXPERIMENTS)
    exp = EXPERIMENTS[name]
    arm = exp.kinematics()
    ctrl = make_controller(method, arm, inverse, **options)
    return simulate(
        ctrl,
        exp.path(),
        exp.q0,
        dt=dt or exp.dt,
        duration=duration or exp.duration,
        meta={"experiment": name, **options},
        backend=backend,
    )


def _table_rows(results: dict, axes) -> tuple[list[str], list[list]]:
    header = ["method"] + [f"{m}_{a}" for m in TABLE_METRICS for a in axes]
    rows = []
    for label, res in results.items():
        met = res.metrics()
        rows.append([label] + [met[m][a] for m in TABLE_METRICS for a in axes])
    return header, rows


def _csv_table(path: Path, header, rows) -> None:
    lines = [",".join(header)]
    for row in rows:
        lines.append(",".join([row[0]] + [f"{v:.10g}" for v in row[1:]]))
    write_text(path, "\n".join(lines) + "\n")


def _markdown_table(exp: Experiment, results: dict) -> str:
    paper = PAPER_TABLES[exp.table]
    axes = ("x", "y")
    out = [
        f"### Table {exp.table[-1]}: {exp.robot} on the {exp.trajectory} "
        f"({results['cik'].t[-1]:.4g} s, dt = {results['cik'].meta['dt'] * 1e3:g} ms)",
        "",
        "Ours: IAE in m·s, ISE in m²·s, ITAE in m·s², RMS of e after the first 2 s in mm. "
        "Paper: as printed, no unit given.",
        "",
        "| method | source | IAE x | IAE y | ISE x | ISE y | ITAE x | ITAE y "
        "| RMS x (mm) | RMS y (mm) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, res in results.items():
        m = res.metrics()
        cells = [f"{m[k][a]:.4g}" for k in ("IAE", "ISE", "ITAE") for a in axes]
        cells += [f"{1e3 * m['rms_after_transient'][a]:.3g}" for a in axes]
        out.append(f"| {label} | afstik | " + " | ".join(cells) + " |")
        if label in paper:
            p = paper[label]
            pc = [f"{p[k][i]:g}" for k in ("IAE", "ISE", "ITAE") for i in range(2)]
            out.append(f"| {label} | paper | " + " | ".join(pc) + " | – | – |")
    return "\n".join(out) + "\n"


def rule_base_agreement(n: int = 801) -> dict:
    """Largest gain differences between the rule bases on an n x n grid of (e, e_dot).

    The grid spans ``[-0.1, 0.1]^2`` (the whole input domain after clipping).
    Returns ``{"product": {...}, "min": {...}}`` of max |Kp| differences
    (gain units, for the paper's range [1, 1000]) and where they occur.
    """
    g = np.linspace(-0.1, 0.1, n)
    E, ED = np.meshgrid(g, g)
    out: dict[str, Any] = {}
    for tnorm in ("product", "min"):
        k49 = FuzzySupervisor("afstik", tnorm=tnorm).gains(E, ED)[0]
        k16 = FuzzySupervisor("rrb-afstik", tnorm=tnorm).gains(E, ED)[0]
        k7 = FuzzySupervisor("rrbsi-afstik", tnorm=tnorm).gains(E, ED)[0]
        d7 = np.abs(k7 - k49)
        i = np.unravel_index(np.argmax(d7), d7.shape)
        out[tnorm] = {
            "max_abs_diff_7_vs_49": float(d7.max()),
            "mean_abs_diff_7_vs_49": float(d7.mean()),
            "argmax_e": float(E[i]),
            "argmax_e_dot": float(ED[i]),
            "max_abs_diff_16_vs_49": float(np.abs(k16 - k49).max()),
        }
    out["grid"] = {"n": n, "range": [-0.1, 0.1]}
    return out


def error_dynamics_poles(gains=(1.0, 167.5, 500.5, 1000.0)) -> list[dict]:
    """Roots of ``s^2 + Kd s + Kp`` (1/s) for Kp = Kd = K and for Kd = 2 sqrt(Kp).

    Poles are ``[real, imag]`` pairs; time constants (s) are the slowest pole's.
    """

    def pairs(r):
        return [[float(z.real), float(z.imag)] for z in sorted(r, key=lambda z: z.real)]

    rows = []
    for k in gains:
        paper = np.roots([1.0, k, k])
        crit = np.roots([1.0, 2 * np.sqrt(k), k])
        rows.append(
            {
                "K": k,
                "paper_poles": pairs(paper),
                "slow_time_constant_s": float(1.0 / np.min(np.abs(paper.real))),
                "critical_poles": pairs(crit),
                "critical_time_constant_s": float(1.0 / np.min(np.abs(crit.real))),
            }
        )
    return rows


CROSSING_METHODS = ("cik", "csosm-aik", "rrbsi-afstik")
CROSSING_DTS = (5e-4, 1e-3, 2e-3)  # s
#: DLS and the exact inverse at every dt of `CROSSING_DTS`.
CROSSING_INVERSES = ("dls", "exact")
#: The constrained step (``qp``: DLS under the run's limits, here none, solved as a QP each
#: sample) at this dt only (s). It ran on the readable loop when the study gained it (about
#: 0.3 ms a sample); it is compiled now (`afstik.fast.planar_qp`), and the study keeps its rows.
CROSSING_QP_DT = 1e-3
#: Runs of the default crossing study.
CROSSING_RUNS = len(CROSSING_METHODS) * (len(CROSSING_DTS) * len(CROSSING_INVERSES) + 1)
#: Time window (s) of the crossing study in [`reproduce`][afstik.studies.experiments.reproduce].
CROSSING_WINDOW = (38.0, 42.0)


def planned_runs(duration: float | None = None, crossing: bool = True) -> int:
    """Runs [`reproduce`][afstik.studies.experiments.reproduce] makes: every variant on both
    experiments, plus the crossing study.

    The crossing study runs only if ``crossing`` and ``duration`` (s) is None
    or reaches the end of `CROSSING_WINDOW`.

    >>> planned_runs(), planned_runs(2.0)
    (35, 14)
    """
    n = len(EXPERIMENTS) * len(VARIANTS)
    if crossing and (duration is None or duration >= CROSSING_WINDOW[1]):
        n += CROSSING_RUNS
    return n


def crossing_study(
    methods=CROSSING_METHODS,
    dts=CROSSING_DTS,
    inverses=CROSSING_INVERSES,
    window=(38.0, 42.0),
    qp_dt: float | None = CROSSING_QP_DT,
    progress: Callable[[str], None] | None = None,
    bar: Progress | None = None,
) -> list[dict]:
    """How the singular crossing of the base at t = 40 s depends on dt and the inverse.

    Runs ``planar2`` on the figure-eight up to ``window[1]`` s for every
    combination of method, inverse and dt, and the constrained step (``qp``) at ``qp_dt``
    (s; None: not), and reports, per run, the status and the largest ``|e|`` (m,
    over both axes) and the largest ``|qd|`` (rad/s) inside ``window`` (s).
    ``bar`` ([`afstik.progress.Progress`][afstik.progress.Progress]) counts the runs as they finish.
    """
    rows = []
    for method in methods:
        runs = [(inverse, dt) for inverse in inverses for dt in dts]
        if qp_dt is not None:
            runs.append(("qp", qp_dt))
        for inverse, dt in runs:
            res = run_experiment("planar2", method, dt=dt, duration=window[1], inverse=inverse)
            sel = res.t >= window[0]
            row = {
                "method": method,
                "inverse": inverse,
                "dt": dt,
                "status": res.status,
                "reason": res.reason,
                "max_abs_e_window": float(np.abs(res.e[sel]).max()) if sel.any() else None,
                "max_abs_qd_window": float(np.abs(res.qd[sel]).max()) if sel.any() else None,
                "max_damping": float(res.damping.max()),
            }
            rows.append(row)
            if progress:
                progress(f"crossing {method} {inverse} dt={dt * 1e3:g} ms: {res.status}")
            if bar is not None:
                bar.advance()
    return rows


def _crossing_markdown(rows: list[dict], window) -> str:
    out = [
        f"### The singular crossing of the base (planar2, t in [{window[0]:g}, {window[1]:g}] s)",
        "",
        "| method | inverse | dt (ms) | status | max abs e (mm) | max abs qd (rad/s) |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        e = "–" if r["max_abs_e_window"] is None else f"{1e3 * r['max_abs_e_window']:.3g}"
        qd = "–" if r["max_abs_qd_window"] is None else f"{r['max_abs_qd_window']:.3g}"
        out.append(
            f"| {r['method']} | {r['inverse']} | {r['dt'] * 1e3:g} | {r['status']} | {e} | {qd} |"
        )
    return "\n".join(out) + "\n"


def reproduce(
    out_dir,
    *,
    dt: float | None = None,
    duration: float | None = None,
    progress: Callable[[str], None] | None = None,
    save_timeseries: bool = False,
    crossing: bool = True,
    backend: str = "auto",
    bar: Progress | None = None,
) -> dict:
    """Run both experiments with every method; write tables, figures and notes.

    Writes into ``out_dir``: ``table4.csv``, ``table5.csv``, ``tables.md``,
    ``rule_bases.json``, ``error_dynamics.json``, ``summary.json`` and the
    figures ``figNN_<robot>_<kind>.png``; with ``save_timeseries`` also
    ``runs/<robot>/<method>/timeseries.csv`` and ``metrics.json``. ``duration``
    (s) shortens both experiments, for quick looks and tests. With ``crossing``
    (and a duration of at least 42 s) it also writes ``crossing.json``: the
    sensitivity of the singular crossing at t = 40 s to dt and the inverse.
    ``bar`` ([`afstik.progress.Progress`][afstik.progress.Progress]) counts the runs as they finish.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    clean_stale_temps(out)  # what a run killed earlier left in this folder
    say = progress or (lambda msg: None)
    with_crossing = crossing and (duration is None or duration >= CROSSING_WINDOW[1])
    if bar is not None:
        bar.set_total(planned_runs(duration, crossing))
    t_start = time.perf_counter()
    md = ["# afstik reproduce: the paper's Tables 4 and 5", ""]
    summary: dict[str, Any] = {"experiments": {}}
    opts = {"dt": dt, "duration": duration, "backend": backend, "save": save_timeseries}
    with Beside() as beside:  # the figures and the rule-base checks go on beside the runs
        beside.run(_rule_base_files, out)
        tables, summary["experiments"] = _experiments(out, beside, opts, say, bar)
        md += tables
        if with_crossing:
            window = CROSSING_WINDOW
            crossing_rows = crossing_study(window=window, progress=say, bar=bar)
            write_json(out / "crossing.json", crossing_rows)
    md.append(
        "Rows marked `+critical` use kd = 2 sqrt(kp), an extension that is not the paper's "
        'method. Rows marked `+increment` read Table 1\'s title ("ΔK_p & ΔK_d") literally: '
        "the supervisor's output is an increment on the CIK gains, K = 450 + ΔK (README, "
        "interpretation 16).\n"
    )
    if with_crossing:
        md.append(_crossing_markdown(crossing_rows, window))
    write_text(out / "tables.md", "\n".join(md))
    summary["elapsed_s"] = time.perf_counter() - t_start
    write_json(out / "summary.json", summary)
    beside.check()  # a figure that failed, once the tables are safe
    say(f"done in {summary['elapsed_s']:.1f} s; results in {out}")
    return summary


def _rule_base_files(out: Path) -> None:
    """``rule_bases.json`` and ``error_dynamics.json``."""
    write_json(out / "rule_bases.json", rule_base_agreement())
    write_json(out / "error_dynamics.json", error_dynamics_poles())


def _experiments(out: Path, beside: Beside, opts: dict, say, bar) -> tuple[list, dict]:
    """Both experiments' runs (``opts``: ``dt``, ``duration``, ``backend``, ``save``), their
    tables and figures (drawn ``beside``); returns the Markdown tables and the summaries."""
    # matplotlib on first use: this module loads with ``import afstik`` (batch runs use
    # its experiments), which should not pay for the plotting library.
    from afstik.plots import paper as plots

    md, summary = [], {}
    done, total = 0, len(EXPERIMENTS) * len(VARIANTS)
    for name, exp in EXPERIMENTS.items():
        results = {}
        for label, method, kw in VARIANTS:
            t0 = time.perf_counter()
            res = run_experiment(name, method, dt=opts["dt"], duration=opts["duration"],
                                 backend=opts["backend"], **kw)  # fmt: skip
            res.meta["label"] = label
            results[label] = res
            done += 1
            say(f"[{done}/{total}] {name} {label}: {res.status}, {time.perf_counter() - t0:.2f} s")
            if bar is not None:
                bar.advance()
            if opts["save"]:
                res.save(out / "runs" / name / label)
        axes = results["cik"].axes
        header, rows = _table_rows(results, axes)
        _csv_table(out / f"{exp.table}.csv", header, rows)
        md.append(_markdown_table(exp, results))
        summary[name] = {lab: r.summary() for lab, r in results.items()}
        paper_rows = [r for lab, r in results.items() if lab in METHODS]
        beside.run(_figures, plots, out, exp, paper_rows)
        say(f"{name}: {exp.table}.csv written, its figures being drawn")
    return md, summary


def _figures(plots, out: Path, exp: Experiment, results: list) -> None:
    r = exp.robot
    f = exp.figures
    fuzzy = [res for res in results if res.method.endswith("afstik")]
    figs = {
        f"fig{f['desired']:02d}_{r}_desired.png": plots.plot_results(
            results[:1], "desired", title=f"Desired {exp.trajectory} ({r})"
        ),
        f"fig{f['errors_x']:02d}_{r}_error_x.png": plots.plot_results(
            results, "errors", axis="x", title=f"x error ({r})"
        ),
        f"fig{f['errors_y']:02d}_{r}_error_y.png": plots.plot_results(
            results, "errors", axis="y", title=f"y error ({r})"
        ),
        f"fig{f['path']:02d}_{r}_paths.png": plots.plot_results(
            results, "path", title=f"End-effector paths ({r})"
        ),
        f"fig{f['kp']:02d}_{r}_kp.png": plots.plot_results(fuzzy, "kp", title=f"Adaptive Kp ({r})"),
        f"fig{f['kd']:02d}_{r}_kd.png": plots.plot_results(fuzzy, "kd", title=f"Adaptive Kd ({r})"),
    }
    for fname, fig in figs.items():
        plots.save_figure(fig, out / fname)
