"""Held-out evaluation of tuned and default gains: rows, ``heldout.md`` tables, convergence plot.

Every arm (a method in its search space) is run on the ``test``, ``ood`` and
``paper`` sets ([`afstik.tuning.scenarios`][afstik.tuning.scenarios]): ``tuned = no`` with the
paper's defaults and ``tuned = yes`` with the best parameters found on
``train``; with ``frozen=True`` also ``tuned = frozen`` for the fuzzy arms,
CIK at the tuned supervisor's time-averaged gains on each scenario
([`afstik.tuning.ablation`][afstik.tuning.ablation]). All runs go
through one [`afstik.studies.batch.run_batch`][afstik.studies.batch.run_batch] call with the default
transient of 2 s, as ``afstik run`` computes its metrics. A row holds IAE, ISE and ITAE
summed over the position axes (x, y; x, y, z for a URDF robot) and the position RMS after
the transient
(the root of the sum of the squared per-axis RMS), in SI units. A peer arm's runs
(pink, mink) are the same scenarios with the peer as the controller
([`peer_docs`][afstik.tuning.peer_runs.peer_docs]), with the same transient.

Example
-------
>>> rows = [{"set": "test", "cls": "nominal", "scenario": "a", "method": "cik",
...          "tuned": "yes", "status": "ok", "IAE": 2.0}]
>>> summarize(rows, "IAE")[("nominal", "cik", "yes")]
{'mean': 2.0, 'worst': 2.0, 'n': 1, 'diverged': 0}
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from afstik.studies.batch import run_batch
from afstik.tuning.objective import run_metrics
from afstik.tuning.peer_runs import is_peer, peer_docs
from afstik.tuning.scenarios import scenario_set
from afstik.tuning.spaces import has_supervisor, scenario_fields

__all__ = [
    "HELDOUT_COLUMNS",
    "heldout_rows",
    "heldout_csv",
    "heldout_markdown",
    "summarize",
    "HELDOUT_SETS",
    "group_of",
    "divergence_table",
    "convergence_figure",
    "winners",
    "ratio_text",
]

#: Columns of ``heldout.csv``, in order.
HELDOUT_COLUMNS = ("set", "scenario", "method", "tuned", "status", "IAE", "ISE", "ITAE",
                   "rms_after_transient")  # fmt: skip
_METRICS = HELDOUT_COLUMNS[5:]


#: The held-out sets, in the order of the rows.
HELDOUT_SETS = ("test", "ood", "paper")


def heldout_rows(robot: str, best: dict, *, seed: int = 0, quick: bool = False,
                 frozen: bool = False, inverse: str = "dls", defaults: dict | None = None,
                 task: str | None = None, plant: str = "kinematic",
                 keep=None, nullspace: str = "none") -> list:  # fmt: skip
    """Rows for every arm of ``best`` (label -> tuned settings with ``method``), every run
    with ``inverse`` and the null-space task ``nullspace`` (afstik's arms; a peer has its own
    posture task).

    Defaults (``tuned = no``), tuned (``yes``) and, with ``frozen``, the
    frozen-gains ablation of each fuzzy arm (``frozen``). ``defaults`` (label ->
    settings, [`Space.default_params`][afstik.tuning.spaces.Space.default_params]) gives an
    arm's untuned settings, e.g. a user's spec as given; otherwise they are the
    method's paper defaults. ``task``, ``plant``: a URDF robot's
    ([`scenario_set`][afstik.tuning.scenarios.scenario_set]). ``keep(set, scenario, label,
    tuned)``: compute only the rows it is true for (each row is its own run, so they are
    the same as in the whole table; ``tools/tuning_stats.py verify`` reruns a sample).
    """
    from afstik.tuning.ablation import frozen_runs
    from afstik.tuning.objective import run_fields

    fields = run_fields(inverse, nullspace)

    sets = [(n, s) for n in HELDOUT_SETS
            for s in scenario_set(n, robot, seed, quick, task, plant)]  # fmt: skip
    plan: list = []
    runs: list = []
    peers: list = []

    def kept(label: str, tuned: str) -> list:
        return [(n, ts) for n, ts in sets if keep is None or keep(n, ts.name, label, tuned)]

    for label, params in best.items():
        default = (defaults or {}).get(label, {"method": params["method"]})
        for tuned, p in (("no", default), ("yes", params)):
            mine = kept(label, tuned)
            if is_peer(p):  # its runs: peer_docs, after the batch (same scenarios)
                peers.append((len(plan), p, [ts.scenario for _, ts in mine]))
                plan += [(set_name, ts, label, tuned) for set_name, ts in mine]
                continue
            for set_name, ts in mine:
                plan.append((set_name, ts, label, tuned))
                runs.append(replace(ts.scenario, **fields, **scenario_fields(p)))
        mine = kept(label, "frozen")
        if frozen and has_supervisor(params) and mine:
            plan += [(n, ts, label, "frozen") for n, ts in mine]
            runs += [replace(r, **fields) for r in frozen_runs(params, [ts for _, ts in mine])]
    docs = _merge(run_batch(runs).runs if runs else [], peers)
    rows = []
    for (set_name, ts, method, tuned), doc in zip(plan, docs, strict=True):
        row = {"set": set_name, "cls": ts.cls, "scenario": ts.name, "method": method,
               "tuned": tuned, "status": doc["status"]}  # fmt: skip
        row.update(run_metrics(doc))
        rows.append(row)
    return rows


def _merge(batch_docs: list, peers: list) -> list:
    """The documents in plan order: each peer arm's (``(start, params, scenarios)`` of
    ``peers``, its runs of ``scenarios`` at plan rows ``start ..``) between the batch's."""
    docs: list = []
    it = iter(batch_docs)
    for start, params, scenarios in peers:
        docs += [next(it) for _ in range(start - len(docs))]
        docs += peer_docs(scenarios, params) if scenarios else []
    return docs + list(it)


def heldout_csv(rows: list) -> str:
    """The ``heldout.csv`` text (floats with 17 significant digits)."""
    lines = [",".join(HELDOUT_COLUMNS)]
    for r in rows:
        cells = [str(r[c]) for c in HELDOUT_COLUMNS[:5]]
        cells += [f"{r[c]:.17g}" for c in _METRICS]
        lines.append(",".join(cells))
    return "\n".join(lines) + "\n"


def group_of(row: dict) -> str:
    """The table row a held-out row counts in: its class (``test``), ``ood <class>``, ``paper``."""
    if row["set"] == "test":
        return row["cls"]
    if row["set"] == "paper":
        return "paper"
    return f"{row['set']} {row['cls']}"


def summarize(rows: list, metric: str) -> dict:
    """``{(group, method, tuned): {mean, worst, n, diverged}}``; a diverged run counts as inf.

    ``group`` is [`group_of`][afstik.tuning.report.group_of] the row (the class on ``test``).
    """
    groups: dict = {}
    for r in rows:
        v = r[metric] if r["status"] == "ok" and math.isfinite(r[metric]) else math.inf
        groups.setdefault((group_of(r), r["method"], r["tuned"]), []).append(v)
    out = {}
    for k, vs in groups.items():
        a = np.array(vs, dtype=float)
        out[k] = {"mean": float(np.mean(a)), "worst": float(np.max(a)), "n": int(a.size),
                  "diverged": int(np.sum(~np.isfinite(a)))}  # fmt: skip
    return out


def _num(v: float) -> str:
    return "diverged" if not math.isfinite(v) else f"{v:.4g}"


def winners(values: dict, rel_tol: float = 1e-12) -> list:
    """The keys of ``values`` whose value is the lowest (several on a tie), in order.

    Values within ``rel_tol`` (relative) of the lowest tie with it; when every
    value is infinite (all diverged) every key ties.

    >>> winners({"cik": 2.0, "a": 1.0, "b": 1.0})
    ['a', 'b']
    """
    if not values:
        return []
    low = min(values.values())
    if not math.isfinite(low):
        return [k for k, v in values.items() if v == low]
    return [k for k, v in values.items() if math.isclose(v, low, rel_tol=rel_tol, abs_tol=0.0)]


def ratio_text(value: float, ref: float, digits: int = 4, ref_name: str = "reference") -> str:
    """``value / ref`` as text: ``diverged`` when either diverged (infinite, not a number).

    A diverged reference never makes a ratio of 0, nor a diverged value one of inf.

    >>> ratio_text(1.0, math.inf), ratio_text(math.inf, 2.0), ratio_text(1.0, 2.0)
    ('diverged (reference)', 'diverged', '0.5')
    """
    if not math.isfinite(value):
        return "diverged"
    if not math.isfinite(ref):
        return f"diverged ({ref_name})"
    if ref <= 0:
        return "-"
    return f"{value / ref:.{digits}g}"


def _tuned_table(s: dict, classes: list, methods: list) -> list:
    lines = [
        "## Tuned against tuned",
        "",
        "| class | "
        + " | ".join(f"{m} mean | {m} worst" for m in methods)
        + " | best (mean) | best / tuned cik |",
        "|---|" + "---|---|" * len(methods) + "---|---|",
    ]
    for c in classes:
        cells, means = [], {}
        for m in methods:
            d = s[(c, m, "yes")]
            cells += [_num(d["mean"]), _num(d["worst"])]
            means[m] = d["mean"]
        win = winners(means)
        ratio = "-"
        if "cik" in means:
            ratio = ratio_text(means[win[0]], means["cik"], ref_name="tuned cik")
        lines.append(f"| {c} | " + " | ".join(cells) + f" | {' = '.join(win)} | {ratio} |")
    return lines


def _against_table(s: dict, classes: list, methods: list, other: str) -> list:
    """Rows ``class | method | other mean | tuned mean | ratio | ... worst``."""
    name = {"no": "default", "frozen": "frozen"}[other]
    lines = [
        f"| class | method | {name} mean | tuned mean | ratio | {name} worst | tuned worst "
        "| ratio |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for c in classes:
        for m in methods:
            if (c, m, other) not in s:
                continue
            d0, d1 = s[(c, m, other)], s[(c, m, "yes")]
            cells = [c, m]
            for k in ("mean", "worst"):
                cells += [_num(d0[k]), _num(d1[k]), ratio_text(d1[k], d0[k], ref_name=name)]
            lines.append("| " + " | ".join(cells) + " |")
    return lines


def divergence_table(rows: list, methods: list) -> list:
    """Held-out runs of the tuned arms that did not end ok, per set and arm: ``not ok / runs``.

    Not ok is diverged or degraded (held at the limits, or off the path): the
    runs the other tables score as ``diverged``, so the counts and the tables agree.
    """
    sets = list(dict.fromkeys(r["set"] for r in rows))
    counts = {(st, m): [0, 0] for st in sets for m in methods}
    for r in rows:
        if r["tuned"] == "yes":
            c = counts[(r["set"], r["method"])]
            c[0] += r["status"] != "ok"
            c[1] += 1
    lines = ["| set | " + " | ".join(methods) + " |", "|---|" + "---|" * len(methods)]
    for st in sets:
        lines.append(f"| {st} | " + " | ".join(f"{counts[(st, m)][0]}/{counts[(st, m)][1]}"
                                               for m in methods) + " |")  # fmt: skip
    return lines


def heldout_markdown(rows: list, metric: str, meta: dict) -> str:
    """``heldout.md``: divergences, tuned vs tuned, defaults (and frozen gains) vs tuned."""
    s = summarize(rows, metric)
    classes = list(dict.fromkeys(group_of(r) for r in rows))
    methods = list(dict.fromkeys(r["method"] for r in rows))
    spatial = meta.get("robot") not in ("planar2", "planar3", None)
    axes = "x, y and z" if spatial else "x and y"
    unit = {"IAE": "m s", "ISE": "m^2 s", "ITAE": "m s^2", "rms_after_transient": "m"}[metric]
    lines = [
        f"# Held-out results of `afstik tune` ({meta.get('robot')})",
        "",
        f"Command: `{meta.get('command', '')}`",
        "",
        f"Metric: {metric} summed over {axes} ({unit}), on the `test` set (held out: "
        "never seen in tuning; rows named by class), the `ood` set (outside the training "
        "distribution; rows `ood <class>`) and the `paper` experiment. Mean and worst case "
        "over the scenarios of each row; a diverged run counts as infinite. Methods within "
        "1e-12 (relative) of the lowest mean tie (`a = b`); a ratio to a diverged reference "
        "reads `diverged (...)`, never 0.",
        "",
        "## Held-out runs not ok (diverged or degraded) of the tuned settings",
        "",
        *divergence_table(rows, methods),
        "",
        *_tuned_table(s, classes, methods),
        "",
        "## Defaults against tuned",
        "",
        "The defaults (`tuned = no`: the paper's, or with `--supervisor` your spec as "
        "given) and the tuned settings of each method; ratio = tuned / default (below 1: "
        "tuning helped).",
        "",
        *_against_table(s, classes, methods, "no"),
    ]
    if any(r["tuned"] == "frozen" for r in rows):
        lines += ["", "## Frozen gains (ablation)", "",
                  "Each tuned supervisor against CIK at its own time-averaged gains on each "
                  "scenario (`tuned = frozen`); ratio = tuned / frozen (below 1: adaptation "
                  "helped).", "", *_against_table(s, classes, methods, "frozen")]  # fmt: skip
    lines += ["", "## Best parameters", ""]
    for m, p in meta.get("best", {}).items():
        lines.append(f"- {m}: {_shown(m, p)}")
    return "\n".join(lines) + "\n"


def _shown(label: str, params: dict) -> str:
    """Tuned settings as one line; a user's tuned spec by its numbers and its file."""
    if "supervisor" not in params:
        return ", ".join(f"{k} = {_fmt(v)}" for k, v in params.items() if k != "method")
    spec = scenario_fields(params)["supervisor"]
    kp, kd = spec.gain_centres()
    cells = [f"{i.kind} peaks = {_fmt(i.peaks)}" for i in spec.inputs]
    cells += [f"tnorm = {spec.tnorm}", f"Kp = {_fmt(kp)}"]
    if spec.kd_mode == "paper":
        cells.append(f"Kd = {_fmt(kd)}")
    return f"supervisor `best_{label}.supervisor.toml` ({', '.join(cells)})"


def _fmt(v) -> str:
    if isinstance(v, tuple | list):
        return "(" + ", ".join(_fmt(x) for x in v) + ")"
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def convergence_figure(evaluations: dict):
    """Best objective so far against evaluations, one line per method (a matplotlib Figure)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.0))
    ax = fig.add_subplot(1, 1, 1)
    for method, evs in evaluations.items():
        v = np.minimum.accumulate([e["objective"] for e in evs])
        ax.plot(np.arange(1, len(v) + 1), v, label=method)
    ax.set_xlabel("objective evaluations")
    ax.set_ylabel("best objective so far (1 = untuned CIK, nominal)")
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    return fig
