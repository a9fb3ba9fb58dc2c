"""The robustness study: every method over the named scenarios, nothing lost.

``run_study(out_dir)`` (``afstik robustness --out DIR``) runs each method of
`afstik.controllers.METHODS` on each scenario of
`afstik.studies.scenarios.SCENARIOS`, with the damped-least-squares inverse and,
for singular scenarios, also with the exact inverse (``inverses=``, ``afstik robustness
--inverse qp,dls``, replaces those). It writes into
``out_dir``:

* ``runs/<scenario>/<method>-<inverse>/timeseries.csv`` and ``metrics.json``;
* ``robustness.csv``: one row per run (see `COLUMNS`);
* ``robustness.md``: the table, the winner of each scenario and the exact vs
  DLS comparison;
* ``summary.json``: every run's status and metrics, and the count of each
  status (``ok``, ``degraded``, ``diverged``, ``unreachable``, ``error``, ``interrupted``);
* ``figures/<scenario>.png``: the true position error of every method, and
  ``figures/overview.png``.

Every file is written atomically, and ``robustness.csv`` and ``summary.json``
are rewritten after each run, so a study killed at any moment leaves complete
files describing the runs finished so far. Each finished run is also a chunk
file under ``chunks/`` (see [`afstik.distributed`][afstik.distributed]): rerunning the same
study into the same folder reuses them and computes only the missing runs.
Ctrl-C (or SIGTERM through the CLI) stops the study, writes the tables and the
summary (``"interrupted": true``) of the runs finished so far and returns; the
run in progress is not kept and is recomputed by the rerun. With ``client=``
the runs go to a Dask cluster.

Errors are measured on the *true* robot, ``x_d - k_plant(q)``, so measurement
noise is not counted as tracking error. Position metrics use the Euclidean
norm of the (x, y) error; ``phi`` is reported apart.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from afstik.controllers import METHODS, make_controller
from afstik.controllers.inverse import INVERSES, make_inverse
from afstik.distributed.engine import run_chunks
from afstik.distributed.store import ChunkStore, chunk_key
from afstik.errors import AfstikError, UnreachablePathError, check_choice
from afstik.io import clean_stale_temps, write_json, write_text
from afstik.plots import paper as plots
from afstik.sim.simulator import sample_times, simulate
from afstik.studies.scenarios import SCENARIOS, RobustnessScenario

if TYPE_CHECKING:
    from afstik.progress import Progress

__all__ = ["run_study", "run_scenario_method", "position_metrics", "COLUMNS", "STATUSES"]

#: Statuses counted in ``summary.json``.
STATUSES = ("ok", "degraded", "diverged", "unreachable", "error", "interrupted")

#: Columns of ``robustness.csv`` (SI units; mm and mrad where named).
COLUMNS = (
    "scenario",
    "robot",
    "group",
    "method",
    "inverse",
    "status",
    "t_end_s",
    "iae_pos_m_s",
    "rms_pos_mm",
    "max_pos_mm",
    "max_late_mm",
    "rms_phi_mrad",
    "max_qd_rad_s",
    "qd_saturations",
    "qdd_saturations",
    "reason",
)

#: Default seconds excluded from the "late" metrics (see ``RobustnessScenario.transient``).
TRANSIENT = 1.0


def position_metrics(t, e_true, qd, axes, transient: float = TRANSIENT) -> dict:
    """Metrics of the true error (see `COLUMNS`).

    ``iae_pos_m_s`` = int |e_xy| dt over the run (m s); ``max_pos_mm`` its
    largest value (mm); after ``transient`` s: ``rms_pos_mm`` and
    ``max_late_mm`` (mm), ``rms_phi_mrad`` (mrad, pose tasks); and
    ``max_qd_rad_s``, the largest joint speed (rad/s).
    """
    t = np.asarray(t, dtype=float)
    out = {
        "t_end_s": float(t[-1]) if len(t) else 0.0,
        "iae_pos_m_s": float("nan"),
        "rms_pos_mm": float("nan"),
        "max_pos_mm": float("nan"),
        "max_late_mm": float("nan"),
        "rms_phi_mrad": float("nan"),
        "max_qd_rad_s": float("nan"),
    }
    if len(t) == 0:
        return out
    ep = np.hypot(e_true[:, 0], e_true[:, 1])
    late = t >= min(transient, t[-1])
    out["iae_pos_m_s"] = float(np.sum(0.5 * (ep[1:] + ep[:-1]) * np.diff(t))) if len(t) > 1 else 0.0
    out["rms_pos_mm"] = 1e3 * float(np.sqrt(np.mean(ep[late] ** 2)))
    out["max_pos_mm"] = 1e3 * float(np.max(ep))
    out["max_late_mm"] = 1e3 * float(np.max(ep[late]))
    if "phi" in axes:
        i = list(axes).index("phi")
        out["rms_phi_mrad"] = 1e3 * float(np.sqrt(np.mean(e_true[late, i] ** 2)))
    out["max_qd_rad_s"] = float(np.max(np.abs(qd)))
    return out


def _true_error(res, plant) -> np.ndarray:
    if len(res.t) == 0:
        return np.zeros((0, len(res.axes)))
    x_true = np.array([plant.fk(q) for q in res.q])
    return np.array([plant.task_error(xd, x) for xd, x in zip(res.x_d, x_true, strict=True)])


def run_scenario_method(
    sc: RobustnessScenario,
    method: str,
    inverse: str = "dls",
    *,
    dt: float = 1e-3,
    duration=None,
    options: dict | None = None,
):
    """Simulate one method on one scenario; returns ``(result, plant)``.

    ``options``: more keyword arguments of
    [`make_controller`][afstik.controllers.make_controller] (e.g. a fuzzy method's
    ``tau_in``, ``tau_gain``).

    Raises [`UnreachablePathError`][afstik.errors.UnreachablePathError] when the path leaves
    the true robot's workspace.
    """
    check_choice("method", method, METHODS)
    nominal = sc.model()
    unc = sc.uncertainty
    plant = _plant(sc)
    model = unc.model(nominal)
    ctrl = make_controller(method, model, make_inverse(inverse), **(options or {}))
    T = sc.duration if duration is None else duration
    noise = unc.noise(len(sample_times(dt, T)), nominal.n_axes)
    q0, qd0 = sc.initial_state()
    meta = {"scenario": sc.name, "uncertainty": unc.to_dict(), "inverse_name": inverse}
    with np.errstate(all="ignore"):
        res = simulate(
            ctrl,
            sc.path,
            q0,
            qd0=qd0,
            dt=dt,
            duration=T,
            plant=plant,
            noise=noise,
            meta=meta,
            actuators=sc.actuator_limits(),
            delay_steps=sc.delay_steps,
        )
    return res, plant


def _plant(sc: RobustnessScenario):
    """The true robot of a scenario (the nominal arm when its kinematics are exact)."""
    nominal = sc.model()
    return sc.uncertainty.plant(nominal) if sc.uncertainty.changes_plant else nominal


def _key_text(sc: RobustnessScenario) -> str:
    """The scenario's field values as chunk-key text.

    The text starts with ``Scenario(``, the class's name when the first
    studies were stored, so that study folders written before the class was
    renamed keep their chunks on a rerun.
    """
    return "Scenario" + repr(sc).removeprefix(type(sc).__name__)


def _plan(
    scenarios, methods, actuators=None, inverses=None
) -> list[tuple[RobustnessScenario, str, str]]:
    plan = []
    given = {k: v for k, v in (actuators or {}).items() if v is not None and v != 0}
    for name in scenarios:
        sc = replace(SCENARIOS[name], **given)
        for inverse in inverses or sc.inverses:
            for method in methods:
                plan.append((sc, method, inverse))
    return plan


def _saturations(res) -> dict:
    """Velocity and acceleration saturations of a run, summed over the joints."""
    act = {} if res is None else res.actuators
    return {
        kind: int(sum(act[kind].values())) if kind in act else float("nan")
        for kind in ("qd_saturations", "qdd_saturations")
    }


def _row(
    sc: RobustnessScenario, method: str, inverse: str, status: str, reason: str, met: dict
) -> dict:
    row: dict[str, Any] = {
        "scenario": sc.name,
        "robot": sc.robot,
        "group": sc.group,
        "method": method,
        "inverse": inverse,
        "status": status,
        "reason": reason,
        "limits": sc.limits_text(),
    }
    row.update({"qd_saturations": float("nan"), "qdd_saturations": float("nan")})
    row.update(met)
    return row


def _empty_metrics() -> dict:
    return position_metrics([], np.zeros((0, 2)), np.zeros((0, 1)), ())


def _fmt(v) -> str:
    if isinstance(v, float):
        return "" if not np.isfinite(v) else f"{v:.6g}"
    text = str(v)
    if any(c in text for c in ',"\n'):
        text = '"' + text.replace('"', '""').replace("\n", " ") + '"'
    return text


def _write_csv(path: Path, rows: list[dict]) -> None:
    lines = [",".join(COLUMNS)] + [",".join(_fmt(r[c]) for c in COLUMNS) for r in rows]
    write_text(path, "\n".join(lines) + "\n")


def _num(v, digits=3) -> str:
    return "–" if not np.isfinite(v) else f"{v:.{digits}g}"


def markdown_report(rows: list[dict], meta: dict) -> str:
    """The study as Markdown: per-scenario table, winners, exact vs DLS."""
    out = [
        "# afstik robustness study",
        "",
        f"dt = {meta['dt'] * 1e3:g} ms; durations: "
        + ("each scenario's own" if meta["duration"] is None else f"{meta['duration']:g} s")
        + ". Errors are true errors x_d - k_true(q) on the (x, y) position. "
        f"rms_pos, max_late and rms_phi leave out the first {TRANSIENT:g} s "
        "(6 s for p2-through-base).",
        "",
        "rms_pos, max_late and max_pos in mm, iae_pos in m·s, rms_phi in mrad, "
        "max abs qd in rad/s.",
        "",
        "| scenario | method | inverse | status | rms_pos | max_late | max_pos | iae_pos "
        "| rms_phi | max abs qd |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        status = r["status"]
        if status != "ok":
            status = f"{status} ({r['reason']})" if r["reason"] else status
            status = status.replace("|", "\\|")  # a Markdown cell cannot hold a bare |
        out.append(
            f"| {r['scenario']} | {r['method']} | {r['inverse']} | {status} | "
            f"{_num(r['rms_pos_mm'])} | {_num(r['max_late_mm'])} | {_num(r['max_pos_mm'])} | "
            f"{_num(r['iae_pos_m_s'])} | "
            f"{_num(r['rms_phi_mrad'])} | {_num(r['max_qd_rad_s'])} |"
        )
    main = _main_inverse(rows).upper() if _main_inverse(rows) != "exact" else "exact"
    out += ["", f"## Who wins where ({main} inverse, lowest rms_pos among runs that finished)", ""]
    out += winners_table(rows)
    plant = plant_limits_table(rows)
    if plant:
        out += ["", "## Actuator limits and delay (saturated steps, summed over the joints)", ""]
        out += plant
    ex = exact_vs_dls(rows)
    if ex:
        out += ["", "## Singular paths: exact inverse vs DLS (rms_pos mm / max abs qd rad/s)", ""]
        out += ex
    return "\n".join(out) + "\n"


def winners_table(rows: list[dict]) -> list[str]:
    """Markdown lines: per scenario the best method by rms_pos and by iae_pos."""
    lines = [
        "| scenario | best rms_pos | 2nd | rrbsi-afstik (paper) | best iae_pos |",
        "|---|---|---|---|---|",
    ]
    main = _main_inverse(rows)
    for name in dict.fromkeys(r["scenario"] for r in rows):
        dls = [r for r in rows if r["scenario"] == name and r["inverse"] == main]
        ok = [r for r in dls if r["status"] == "ok"]
        if not ok:
            st = {r["status"] for r in dls}
            lines.append(f"| {name} | none finished ({', '.join(sorted(st))}) | | | |")
            continue
        by_rms = sorted(ok, key=lambda r: r["rms_pos_mm"])
        by_iae = min(ok, key=lambda r: r["iae_pos_m_s"])
        paper = next((r for r in ok if r["method"] == "rrbsi-afstik"), None)
        second = by_rms[1] if len(by_rms) > 1 else None
        lines.append(
            f"| {name} | {by_rms[0]['method']} ({_num(by_rms[0]['rms_pos_mm'])}) | "
            + (f"{second['method']} ({_num(second['rms_pos_mm'])})" if second else "–")
            + " | "
            + (f"{_num(paper['rms_pos_mm'])}" if paper else "–")
            + f" | {by_iae['method']} ({_num(by_iae['iae_pos_m_s'])}) |"
        )
    return lines


def _main_inverse(rows: list[dict]) -> str:
    """The inverse the winners and the overview compare on: DLS if it ran, else the first."""
    ran = [r["inverse"] for r in rows]
    return "dls" if "dls" in ran or not ran else ran[0]


def plant_limits_table(rows: list[dict]) -> list[str]:
    """Markdown lines for the scenarios with actuator limits or delay (see scenarios.py)."""
    lines: list[str] = []
    for r in rows:
        if not r.get("limits"):
            continue
        if not lines:
            lines = [
                "| scenario | limits | method | status | rms_pos | max_late "
                "| qd saturated | qdd saturated |",
                "|---|---|---|---|---|---|---|---|",
            ]
        status = r["status"]
        if status != "ok":
            status = f"{status} at t = {_num(r['t_end_s'], 4)} s"
        lines.append(
            f"| {r['scenario']} | {r['limits']} | {r['method']} | {status} | "
            f"{_num(r['rms_pos_mm'])} | {_num(r['max_late_mm'])} | "
            f"{_count(r['qd_saturations'])} | {_count(r['qdd_saturations'])} |"
        )
    return lines


def _count(v) -> str:
    return f"{v}" if isinstance(v, int) else "–"


def exact_vs_dls(rows: list[dict]) -> list[str]:
    """Markdown lines comparing the two inverses where both ran."""
    pairs: dict[tuple[str, str], dict[str, dict]] = {}
    for r in rows:
        pairs.setdefault((r["scenario"], r["method"]), {})[r["inverse"]] = r
    lines: list[str] = []
    for (name, method), inv in pairs.items():
        if "exact" not in inv or "dls" not in inv:
            continue
        if not lines:
            lines = ["| scenario | method | dls | exact |", "|---|---|---|---|"]
        cells = []
        for key in ("dls", "exact"):
            r = inv[key]
            if r["status"] == "ok":
                cells.append(f"ok: {_num(r['rms_pos_mm'])} / {_num(r['max_qd_rad_s'])}")
            else:
                cells.append(f"{r['status']} at t = {_num(r['t_end_s'], 4)} s")
        lines.append(f"| {name} | {method} | {cells[0]} | {cells[1]} |")
    return lines


def _figure(out: Path, sc: RobustnessScenario, results: list) -> None:
    """|e_xy|(t) per method; one panel per inverse."""
    plt = plots.plt
    inverses = [inv for inv in sc.inverses if any(r[1] == inv for r in results)]
    if not inverses:
        return
    fig, axes = plt.subplots(len(inverses), 1, figsize=(7, 2.8 * len(inverses)), squeeze=False)
    for ax, inv in zip(axes[:, 0], inverses, strict=True):
        for method, rinv, t, ep, status in results:
            if rinv != inv or len(t) == 0:
                continue
            label = method if status == "ok" else f"{method} ({status})"
            ax.semilogy(t, np.maximum(ep, 1e-9), lw=1.0, label=label)
        ax.set_ylabel("|e_xy| true (m)")
        ax.set_title(f"{sc.name}, {inv} inverse", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=7)
    axes[-1, 0].set_xlabel("t (s)")
    fig.tight_layout()
    plots.save_figure(fig, out / "figures" / f"{sc.name}.png", dpi=100)


def _overview(out: Path, rows: list[dict], methods) -> None:
    plt = plots.plt
    main = _main_inverse(rows)
    names = list(dict.fromkeys(r["scenario"] for r in rows if r["inverse"] == main))
    if not names:
        return
    grid = np.full((len(names), len(methods)), np.nan)
    for r in rows:
        if r["inverse"] == main and r["status"] == "ok" and r["method"] in methods:
            grid[names.index(r["scenario"]), list(methods).index(r["method"])] = r["rms_pos_mm"]
    fig, ax = plt.subplots(figsize=(1.4 * len(methods) + 3, 0.4 * len(names) + 1.5))
    with np.errstate(divide="ignore", invalid="ignore"):
        im = ax.imshow(np.log10(grid), aspect="auto", cmap="viridis")
    ax.set_xticks(range(len(methods)), methods, rotation=30, fontsize=8)
    ax.set_yticks(range(len(names)), names, fontsize=8)
    for i in range(len(names)):
        for j in range(len(methods)):
            if np.isfinite(grid[i, j]):
                ax.text(j, i, f"{grid[i, j]:.3g}", ha="center", va="center", fontsize=7, color="w")
            else:
                ax.text(j, i, "not ok", ha="center", va="center", fontsize=7, color="k")
    fig.colorbar(im, ax=ax, label="log10 rms_pos (mm)")
    ax.set_title(
        f"rms position error after the transient (mm), {main} inverse; "
        "white: not finished ok (refused, diverged)",
        fontsize=9,
    )
    fig.tight_layout()
    plots.save_figure(fig, out / "figures" / "overview.png", dpi=100)


def run_study(
    out_dir,
    *,
    scenarios=None,
    methods=None,
    dt: float = 1e-3,
    duration: float | None = None,
    figures: bool = True,
    progress: Callable[[str], None] | None = None,
    client=None,
    actuators: dict | None = None,
    bar: Progress | None = None,
    inverses=None,
) -> dict:
    """Run the study into ``out_dir``; returns the summary (also ``summary.json``).

    ``scenarios`` and ``methods`` select subsets (default all); ``duration``
    (s) replaces every scenario's own duration, for quick checks.
    ``actuators`` (keys ``qd_max``, ``qdd_max``, ``delay_steps``; rad/s,
    rad/s^2, samples) replaces those settings of every scenario where a value
    is given (not None, not 0). ``inverses`` (names of
    `afstik.controllers.inverse.INVERSES`, e.g. ``["qp"]``)
    replaces every scenario's own inverses (DLS, and the exact inverse on
    singular paths); ``"qp"`` runs go through the compiled constrained step where it
    applies. A run that diverges, is refused or fails does not stop the others. Ctrl-C ends the
    study early with ``summary["interrupted"] = True``. ``bar``
    ([`afstik.progress.Progress`][afstik.progress.Progress]) counts the runs as they finish.

    Each (scenario, method, inverse) run is one chunk of
    [`afstik.distributed`][afstik.distributed]: computed in-process, or on the Dask cluster of
    ``client`` (a ``dask.distributed.Client``), and stored as
    ``chunks/chunk-NNNNNN.npz`` once its run folder is written. Running the
    same study again into the same folder reuses the finished chunks
    (``summary["chunks"]["reused"]``); the tables are assembled from the
    chunk files in plan order, whatever order the runs finished in.
    """
    scenarios = list(scenarios or SCENARIOS)
    methods = list(methods or METHODS)
    for name in scenarios:
        check_choice("scenario", name, SCENARIOS)
    for m in methods:
        check_choice("method", m, METHODS)
    for inv in inverses or ():
        check_choice("inverse", inv, INVERSES)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    clean_stale_temps(out)
    say = progress or (lambda msg: None)
    plan = _plan(scenarios, methods, actuators, inverses)
    if bar is not None:
        bar.set_total(len(plan))
    settings = {
        "dt": dt,
        "duration": duration,
        "scenarios": scenarios,
        "methods": methods,
        "actuators": actuators,
    }
    if inverses:  # only when given: study folders written without it keep their chunks
        settings["inverses"] = list(inverses)
    inputs = [{"scenario": sc, "method": m, "inverse": inv, "dt": dt, "duration": duration}
              for sc, m, inv in plan]  # fmt: skip
    keys = [
        chunk_key("robustness", {"dt": dt, "duration": duration}, [_key_text(sc), m, inv])
        for sc, m, inv in plan
    ]
    names = [f"{sc.name}/{m}-{inv}" for sc, m, inv in plan]
    store = ChunkStore(out, "robustness", keys, {"plan": names, "settings": settings})
    progress_files = _ProgressFiles(out, plan, settings, store, figures, say, bar)
    interrupted = False
    try:
        run = run_chunks(
            _robustness_chunk,
            inputs,
            store=store,
            client=client,
            on_result=progress_files.on_result,
            before_store=progress_files.before_store,
            name="afstik-robustness",
        )
        reused = run.reused
    except KeyboardInterrupt:
        interrupted = True
        reused = store.reused
        clean_stale_temps(out)  # a write cut short may not have cleaned up
    summary = progress_files.summary(complete=not interrupted)
    summary["interrupted"] = interrupted
    summary["chunks"] = {
        "chunks": len(plan),
        "reused": reused,
        "computed": len(progress_files.payloads) - reused,
        "engine": "in-process" if client is None else f"dask {client.scheduler.address}",
    }
    rows = summary.pop("_rows")
    # The final documents; rewritten atomically, so a second Ctrl-C loses nothing.
    _write_csv(out / "robustness.csv", rows)
    write_text(out / "robustness.md", markdown_report(rows, {"dt": dt, "duration": duration}))
    write_json(out / "summary.json", summary)
    if figures and rows and not interrupted:
        _overview(out, rows, methods)
    say(f"done in {summary['elapsed_s']:.1f} s; results in {out}")
    return summary


class _ProgressFiles:
    """The study's files while it runs: each run's folder, the tables after every run, the figures.

    ``on_result`` rewrites ``robustness.csv`` and ``summary.json`` after each
    finished (or reused) chunk and draws a scenario's figure once its last
    run is in, so a study stopped at any moment leaves complete files.
    """

    def __init__(self, out: Path, plan, settings: dict, store, figures: bool, say, bar) -> None:
        self.out, self.plan, self.settings, self.store = out, plan, settings, store
        self.figures, self.say, self.bar = figures, say, bar
        self.t_start = time.perf_counter()
        self.payloads: dict[int, dict] = {}
        self.fresh: set[str] = set()
        self.left: dict[str, int] = {}
        for sc, _, _ in plan:
            self.left[sc.name] = self.left.get(sc.name, 0) + 1

    def summary(self, complete: bool) -> dict:
        """The summary of the runs finished so far (rows under ``_rows``)."""
        return _assemble(
            self.plan, self.payloads, self.settings, self.store, self.t_start, complete=complete
        )

    def before_store(self, i: int, raw: dict) -> dict:
        """Write run ``i``'s own folder: a run counts in the tables only once it exists."""
        res = raw.pop("result", None)
        sc, method, inverse = self.plan[i]
        if res is not None:
            res.save(self.out / "runs" / sc.name / f"{method}-{inverse}")
        return raw

    def on_result(self, i: int, payload: dict, reused: bool) -> None:
        """Record run ``i``; rewrite the tables; draw its scenario once its last run is in."""
        out, plan = self.out, self.plan
        self.payloads[i] = payload
        if self.bar is not None:
            self.bar.advance()
        sc = plan[i][0]
        summary = self.summary(complete=False)
        _write_csv(out / "robustness.csv", summary.pop("_rows"))
        write_json(out / "summary.json", summary)
        self.left[sc.name] -= 1
        if not reused:
            self.fresh.add(sc.name)
            self.say(f"[{len(self.payloads)}/{len(plan)}] {payload['line']}")
        last = self.left[sc.name] == 0
        drawn = (out / "figures" / f"{sc.name}.png").exists()
        if self.figures and last and (sc.name in self.fresh or not drawn):
            self._draw(sc)

    def _draw(self, sc: RobustnessScenario) -> None:
        plan, payloads = self.plan, self.payloads
        runs = [(plan[j][1], plan[j][2], payloads[j]) for j in range(len(plan))
                if plan[j][0].name == sc.name and not payloads[j]["refused"]]  # fmt: skip
        curves = [(m, inv, p["arrays"]["t"], p["arrays"]["ep"], p["row"]["status"])
                  for m, inv, p in runs if p["row"]["status"] != "error"]  # fmt: skip
        _figure(self.out, sc, curves)


def _assemble(plan, payloads: dict, settings: dict, store, t_start: float, complete: bool) -> dict:
    """The summary (and its rows under ``_rows``) from the chunks finished so far, in plan order.

    A scenario whose path is refused counts once, as one row with method ``*``
    (the first of its runs in the plan), whatever the other runs of it said.
    """
    rows: list[dict] = []
    planned = len(plan)
    refused: set[str] = set()
    for sc, _, _ in plan:
        if sc.name in refused:
            continue
        mine = [j for j in range(len(plan)) if plan[j][0].name == sc.name]
        if any(payloads.get(j, {}).get("refused") for j in mine):
            refused.add(sc.name)
            planned -= len(mine) - 1
    counts = dict.fromkeys(STATUSES, 0)
    runs: dict = {}
    seen_refused: set[str] = set()
    for j, (sc, _, _) in enumerate(plan):
        p = payloads.get(j)
        if sc.name in refused:
            if sc.name in seen_refused or p is None or not p["refused"]:
                continue
            seen_refused.add(sc.name)
        if p is None:
            continue
        row = p["row"]
        rows.append(row)
        rid = f"{row['scenario']}/{row['method']}-{row['inverse']}"
        met = {k: row[k] for k in COLUMNS if k not in ("scenario", "robot", "group", "method",
                                                     "inverse", "status", "reason")}  # fmt: skip
        runs[rid] = {"status": row["status"], "reason": row["reason"], **met}
        counts[row["status"]] += 1
    return {
        "planned": planned,
        "finished": len(rows),
        "complete": complete and len(rows) == planned,
        "interrupted": False,
        "counts": counts,
        "settings": settings,
        "runs": runs,
        "elapsed_s": time.perf_counter() - t_start,
        "_rows": rows,
    }


def _robustness_chunk(inp: dict) -> dict:
    """One run of the study (runs on a worker): its row, its error curve and its result."""
    sc, method, inverse = inp["scenario"], inp["method"], inp["inverse"]
    t0 = time.perf_counter()
    empty = {"t": np.zeros(0, np.float32), "ep": np.zeros(0, np.float32)}
    try:
        res, plant = run_scenario_method(
            sc, method, inverse, dt=inp["dt"], duration=inp["duration"]
        )
    except UnreachablePathError as exc:
        row = _row(sc, "*", inverse, "unreachable", str(exc), _empty_metrics())
        line = f"{sc.name}: refused: {exc}"
        return {"row": row, "refused": True, "line": line, "arrays": empty}
    except AfstikError as exc:
        row = _row(sc, method, inverse, "error", str(exc), _empty_metrics())
        line = f"{sc.name} {method} {inverse}: error: {exc}"
        return {"row": row, "refused": False, "line": line, "arrays": empty}
    e_true = _true_error(res, plant)
    met = position_metrics(res.t, e_true, res.qd, res.axes, sc.transient)
    met.update(_saturations(res))
    ep = np.hypot(e_true[:, 0], e_true[:, 1]) if len(res.t) else np.zeros(0)
    line = (
        f"{sc.name} {method} {inverse}: {res.status}, "
        f"rms {_num(met['rms_pos_mm'])} mm ({time.perf_counter() - t0:.1f} s)"
        + (f"; {res.reason}" if res.reason else "")
    )
    return {
        "row": _row(sc, method, inverse, res.status, res.reason, met),
        "refused": False,
        "line": line,
        "arrays": {"t": np.asarray(res.t, np.float32), "ep": np.asarray(ep, np.float32)},
        "result": res,
    }
