"""The tuning study's statistics, tables and figures, from committed result files.

    python tools/tuning_stats.py collect DIR [DIR ...] --out study/tuning/ROBOT
    python tools/tuning_stats.py write study/tuning --doc docs/tuning.md --img docs/img \\
        --readme README.md
    python tools/tuning_stats.py check study/tuning --doc docs/tuning.md --readme README.md
    python tools/tuning_stats.py verify DIR [--sample 20] [--seed 0]

``collect`` turns the ``--out`` folders of ``afstik tune`` (one per seed, the
same settings otherwise, e.g. ``afstik tune --seeds 0-9 --out study/planar2``
makes ``study/planar2/seed0`` ... ``seed9``) into the compact files that are
committed. A study may tune its arms in groups, one tune file each (the Panda
study's ``study/panda/tune-*.toml``): folders whose settings differ only in
:data:`GROUP_KEYS` are groups of one study, every group must have every seed,
and each seed's rows are its groups' in the order the folders are given (the
settings keep ``groups`` and each arm's budget in ``budgets``). The files:
``heldout.csv.gz`` (every held-out run of every seed, with a ``seed`` column),
``curves.csv.gz`` (``arm,seed,evaluation,objective``: every objective evaluation,
in order), both gzip-compressed CSV with metrics to
:data:`DIGITS` significant digits, and ``settings.json`` (the tune's settings
without the seed, and the seeds).

``write`` regenerates every table of the study in the file ``--doc`` (between
``<!-- tuning-stats:begin -->`` and ``<!-- tuning-stats:end -->``), the
summary in ``--readme`` (between the same markers) and the tuning-curve
figures ``--img/tuning_curves_ROBOT.png`` from those files alone; ``check``
exits 1 if a file's section differs from what ``write`` would put there
(``tests/tuning/test_tuning_stats_tool.py`` runs it on docs/tuning.md and
README.md).

``verify`` reruns randomly drawn held-out rows of a tune folder (``afstik tune
--out DIR``, or a ``--seeds`` folder of ``seed<S>`` folders) from its tuned
settings (``tuning.json``'s ``best``, the folder's ``tune.toml``) and checks
that every rerun gives the row's status and metrics to :data:`VERIFY_TOL`
(relative); it prints one line per mismatch and exits 1 if there is any. The
committed study files (``study/tuning/ROBOT``) keep the metrics to
:data:`DIGITS` digits and no tuned settings, so it needs the tune folders.

Statistics, per robot, held-out set (``test``, ``ood``, ``paper``) and class,
for every tuned arm against tuned CIK, over the pairs (seed, scenario) (the
same scenario in the same seed, so the comparison is paired; ``paper`` has one
scenario per seed). The same statistics compare each arm's tuned settings with
its defaults, and each tuned supervisor with its frozen gains, pooled over the
classes of a set:

* the median of the ratio ``J(arm) / J(tuned CIK)`` of the tune's metric (a
  diverged run counts as infinite: a ratio of inf when the arm diverged, 0
  when only CIK did, 1 when both did);
* its 95 % bootstrap interval: :data:`BOOTSTRAP` resamples of the seeds with
  replacement, then of the scenarios within each drawn seed (the percentile
  interval of the median);
* the win rate: the share of pairs in which the arm's ``J`` is lower;
* the two-sided Wilcoxon signed-rank p-value of ``log J(arm) - log J(cik)``
  (scipy; pairs where both diverged are zero differences and dropped;
  infinite differences keep their sign and rank above every finite one;
  differences are rounded to 12 decimals, so ratios equal to rounding tie).

A cell reads "better" or "worse" only where the interval excludes 1, and "no
difference found" elsewhere.
"""

from __future__ import annotations

import argparse
import csv
import gzip
import io
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import tuning_tables  # noqa: E402 (the sibling tool: its marker replacement)

BEGIN, END = "<!-- tuning-stats:begin -->", "<!-- tuning-stats:end -->"
#: The committed files of one robot (gzip: the held-out runs of ten seeds are ~8 MB as text).
HELDOUT, CURVES = "heldout.csv.gz", "curves.csv.gz"
#: Significant digits kept of every metric and objective (the tables show 3).
DIGITS = 7
#: Bootstrap resamples of the median ratio.
BOOTSTRAP = 2000
#: The held-out sets, in the order of the tables (``paper``: one scenario per seed).
SETS = ("test", "ood", "paper")
#: Evaluations at which the tuning-curve table reads the best objective so far.
CURVE_AT = (50, 100, 200, 400, 800, 1200, 1600)
#: The budgets the study was run with, in order: 400 first, then twice the last
#: one for every arm of a robot whenever the rule below said it was not enough.
#: The rule is applied to each (a run's first 400 evaluations are the same at
#: any larger budget).
TRIED = (400, 800, 1600)
#: The tuning-curve figure's y range starts after this many evaluations.
CURVE_ZOOM = 20
#: The budget counts as enough when, for every arm, the median best-so-far
#: objective improved by less than this share over the last quarter of the
#: evaluations (decided before the study's results were seen).
ENOUGH = 0.01
NO_RESULTS = (
    "No study results are committed yet (`study/tuning/` holds none): every table and "
    "figure of the study is generated here from them by `python tools/tuning_stats.py write "
    "study/tuning --doc docs/tuning.md --img docs/img`, and no number is written by hand."
)


# -- collect ----------------------------------------------------------------------
#: The settings in which the groups of one study may differ (each group is one tune file).
GROUP_KEYS = ("methods", "budget", "frozen")


def _groups(folders: list) -> tuple[dict, list, list]:
    """``(shared settings, groups, folders in collection order)``; each group a dict of its
    :data:`GROUP_KEYS`. Refuses folders whose shared settings differ, a seed given twice in
    a group, and a group that lacks a seed another has."""
    shared, groups, seeds = None, [], {}
    for f in folders:
        s = _tune_settings(f)
        rest = {k: v for k, v in s.items() if k not in ("seed", "command", *GROUP_KEYS)}
        if shared is not None and rest != shared:
            raise SystemExit(f"tuning_stats: {f}: other settings than the first folder")
        shared = rest
        group = {k: s.get(k) for k in GROUP_KEYS}
        if group not in groups:
            groups.append(group)
        g = groups.index(group)
        if s["seed"] in seeds.setdefault(g, []):
            raise SystemExit(f"tuning_stats: {f}: seed {s['seed']} twice in one group")
        seeds[g].append(s["seed"])
    if shared is None:
        raise SystemExit("tuning_stats: no tune folder given")
    every = sorted(seeds[0])
    for g, got in seeds.items():
        if sorted(got) != every:
            raise SystemExit(f"tuning_stats: group {groups[g]['methods']} has seeds "
                             f"{sorted(got)}, another {every}")  # fmt: skip
    order = sorted(folders, key=lambda f: (_tune_settings(f)["seed"], groups.index(
        {k: _tune_settings(f).get(k) for k in GROUP_KEYS})))  # fmt: skip
    return shared, groups, order


def collect(folders: list, out: Path) -> None:
    """Write ``out/heldout.csv.gz``, ``out/curves.csv.gz`` and ``out/settings.json``."""
    shared, groups, order = _groups(folders)
    seeds, held, curves = [], [], []
    for f in order:
        s = _tune_settings(f)
        if s["seed"] not in seeds:
            seeds.append(s["seed"])
        held += [{"seed": s["seed"], **r} for r in read_tune_heldout(f / "heldout.csv")]
        doc = read_tuning_json(f / "tuning.json", need=("methods",))
        for arm, m in doc["methods"].items():
            for e in m["evaluations"]:
                curves.append((arm, s["seed"], e["index"], e["objective"]))
    if len(groups) == 1:  # one tune file: the settings as they were
        settings = {**shared, **{k: v for k, v in groups[0].items() if v is not None}}
    else:
        budgets = {arm: g["budget"] for g in groups for arm in g["methods"]}
        settings = {**shared, "methods": list(budgets), "budget": max(budgets.values()),
                    "budgets": budgets, "groups": groups}  # fmt: skip
    out.mkdir(parents=True, exist_ok=True)
    cols = ["seed"] + [c for c in (held[0] if held else {}) if c != "seed"]
    rows = ([r[c] if c in LABELS else _short(r[c]) for c in cols] for r in held)
    write_csv(out / HELDOUT, cols, rows)
    write_csv(out / CURVES, ["arm", "seed", "evaluation", "objective"],
              ((a, s, i, f"{v:.{DIGITS}g}") for a, s, i, v in curves))  # fmt: skip
    doc = {**settings, "seeds": seeds}
    from afstik.io import write_text

    write_text(out / "settings.json", json.dumps(doc, indent=1, sort_keys=True) + "\n")


#: The columns of ``heldout.csv`` that are labels; every other one is a metric.
LABELS = ("seed", "set", "scenario", "method", "tuned", "status")


def _short(v: str) -> str:
    """A metric to :data:`DIGITS` significant digits (``inf`` and ``nan`` as they are)."""
    return f"{float(v):.{DIGITS}g}"


def write_csv(path: Path, header: list, rows) -> None:
    """A gzip-compressed CSV, byte for byte the same for the same rows (no time stamp)."""
    from afstik.io import write_bytes

    text = io.StringIO(newline="")
    w = csv.writer(text, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    write_bytes(path, gzip.compress(text.getvalue().encode(), mtime=0))


def read_csv(path: Path) -> list:
    """The rows (dicts of strings) of a study's ``heldout.csv.gz`` or ``curves.csv.gz``,
    checked (:mod:`afstik.files.study`: a damaged file is refused with one line)."""
    from afstik.files.study import read_study_curves, read_study_heldout

    read = read_study_curves if Path(path).name == CURVES else read_study_heldout
    return read(path)


def read_settings(robot_dir: Path) -> dict:
    """A study's ``settings.json``, its keys and types checked."""
    from afstik.files.study import read_study_settings

    return read_study_settings(Path(robot_dir) / "settings.json")


def read_tune_heldout(path: Path) -> list:
    """The rows of a tune folder's ``heldout.csv``, checked (:mod:`afstik.files.tune`)."""
    from afstik.files.tune import read_tune_heldout as read

    return read(path)


def read_tuning_json(path: Path, need: tuple = ()) -> dict:
    """A tune folder's ``tuning.json``, checked (:mod:`afstik.files.tune`); ``need``: the
    keys of ``best`` and ``methods`` used."""
    from afstik.files.tune import read_tuning_json as read

    return read(path, need)


def _tune_settings(folder: Path) -> dict:
    return read_tuning_json(Path(folder) / "tuning.json")["settings"]


# -- verify -----------------------------------------------------------------------
#: Relative tolerance of ``verify`` (of ``max(1, |metric|)``).
VERIFY_TOL = 1e-9


def _tune_folders(folder: Path) -> list:
    folder = Path(folder)
    if (folder / "tuning.json").is_file():
        return [folder]
    found = sorted(f for f in folder.glob("seed*") if (f / "tuning.json").is_file())
    if not found:
        raise SystemExit(f"tuning_stats: {folder}: no tuning.json there or in seed<S> folders "
                         "(verify needs an afstik tune folder)")  # fmt: skip
    return found


def _tune_spec(folder: Path):
    """The folder's tune spec: its ``tune.toml``, or (older folders) its settings."""
    from afstik.tuning.spec import read_tune_spec, tune_spec

    if (folder / "tune.toml").is_file():
        return read_tune_spec(folder / "tune.toml")
    s = _tune_settings(folder)
    keys = ("robot", "seed", "quick", "frozen", "inverse", "task", "plant")
    return tune_spec({"method": "cik", **{k: s[k] for k in keys if s.get(k) is not None}})


def _rerun(folder: Path, wanted: set) -> dict:
    """The held-out rows of ``wanted`` ``(set, scenario, method, tuned)`` run again."""
    from afstik.tuning.report import heldout_rows

    spec = _tune_spec(folder)
    best = read_tuning_json(folder / "tuning.json", need=("best",))["best"]
    labels = {w[2] for w in wanted}
    arms = {a.label: a for a in spec.arms()} if (folder / "tune.toml").is_file() else {}
    defaults = {m: arms[m].default_params() for m in labels if m in arms}
    rows = heldout_rows(spec.robot, {m: p for m, p in best.items() if m in labels},
                        seed=spec.seed, quick=spec.quick, frozen=spec.frozen,
                        inverse=spec.inverse, defaults=defaults, task=spec.task,
                        plant=spec.plant, keep=lambda *k: k in wanted)  # fmt: skip
    return {(r["set"], r["scenario"], r["method"], r["tuned"]): r for r in rows}


def _same(a: float, b: float) -> bool:
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= VERIFY_TOL * max(1.0, abs(b))


def verify(folder: Path, sample: int = 20, seed: int = 0) -> tuple:
    """Rerun ``sample`` random held-out rows of ``folder`` (module docstring): ``(rows rerun,
    the mismatches as lines of text)``, no mismatches when every row matches."""
    from afstik.tuning.report import HELDOUT_COLUMNS

    pool = []
    for f in _tune_folders(folder):
        pool += [(f, r) for r in read_tune_heldout(f / "heldout.csv")]
    rng = np.random.default_rng(seed)
    picked = sorted(rng.choice(len(pool), size=min(sample, len(pool)), replace=False).tolist())
    by_folder: dict = {}
    for i in picked:
        f, r = pool[i]
        by_folder.setdefault(f, []).append(r)
    bad = []
    metrics = HELDOUT_COLUMNS[5:]
    for f, rows in by_folder.items():
        keys = [(r["set"], r["scenario"], r["method"], r["tuned"]) for r in rows]
        again = _rerun(f, set(keys))
        for k, r in zip(keys, rows, strict=True):
            new = again[k]
            if new["status"] != r["status"]:
                bad.append(f"{f}: {','.join(k)}: status {r['status']} there, {new['status']} now")
            for m in metrics:
                if not _same(float(new[m]), float(r[m])):
                    bad.append(f"{f}: {','.join(k)}: {m} {r[m]} there, {new[m]!r} now")
    return len(picked), bad


# -- statistics -------------------------------------------------------------------
def _class(set_: str, scenario: str) -> str:
    """The class of a held-out scenario: ``test-delay-03`` -> ``delay``; the paper's: ``paper``."""
    if set_ == "paper":
        return "paper"
    parts = scenario.split("-")
    return "-".join(parts[1:-1]) if len(parts) > 2 else scenario


def load(robot_dir: Path) -> tuple:
    """Settings and ``values[(set, class, arm, tuned)][(seed, scenario)] = J``.

    ``J`` is inf for a run that is not ok (diverged, or degraded: held at the
    limits or off the path), as the tune's own ``heldout.md`` scores it.

    ``tuned`` is ``yes`` (the tuned settings), ``no`` (the defaults) or ``frozen``
    (the frozen-gains ablation of a tuned fuzzy arm), as in ``heldout.csv``.
    """
    settings = read_settings(robot_dir)
    metric = settings["metric"]
    values: dict = {}
    for r in read_csv(robot_dir / HELDOUT):
        if r["set"] not in SETS:
            continue
        v = float(r[metric]) if r["status"] == "ok" else math.inf
        v = v if math.isfinite(v) else math.inf
        key = (r["set"], _class(r["set"], r["scenario"]), r["method"], r["tuned"])
        values.setdefault(key, {})[(int(r["seed"]), r["scenario"])] = v
    return settings, values


def pooled(values: dict, st: str, arm: str, tuned: str) -> dict:
    """Every ``(seed, scenario) -> J`` of ``arm`` on set ``st``, over all its classes."""
    out: dict = {}
    for (s, _, m, t), d in values.items():
        if (s, m, t) == (st, arm, tuned):
            out.update(d)
    return out


def _ratio(a: float, c: float) -> float:
    if math.isinf(a) and math.isinf(c):
        return 1.0
    if math.isinf(c):
        return 0.0
    return math.inf if math.isinf(a) else a / c


def paired_stats(arm: dict, cik: dict, rng=None, resamples: int = BOOTSTRAP) -> dict:
    """Median ratio, its 95 % two-level bootstrap interval, win rate, Wilcoxon p (module doc)."""
    from scipy.stats import wilcoxon

    keys = sorted(set(arm) & set(cik))
    r = np.array([_ratio(arm[k], cik[k]) for k in keys])
    seeds = sorted({k[0] for k in keys})
    by_seed = [np.array([i for i, k in enumerate(keys) if k[0] == s]) for s in seeds]
    rng = np.random.default_rng(0) if rng is None else rng
    sizes = {b.size for b in by_seed}
    if len(sizes) == 1:  # the same scenarios in every seed: all resamples at once
        n = sizes.pop()
        table = np.stack(by_seed)
        pick = rng.integers(0, len(seeds), (resamples, len(seeds)))
        inner = rng.integers(0, n, (resamples, len(seeds), n))
        meds = np.median(r[table[pick[:, :, None], inner].reshape(resamples, -1)], axis=1)
    else:
        meds = np.empty(resamples)
        for b in range(resamples):
            pick = rng.integers(0, len(seeds), len(seeds))
            idx = np.concatenate([by_seed[p][rng.integers(0, by_seed[p].size, by_seed[p].size)]
                                  for p in pick])  # fmt: skip
            meds[b] = np.median(r[idx])
    lo, hi = np.percentile(meds, [2.5, 97.5])
    a = np.array([arm[k] for k in keys])
    c = np.array([cik[k] for k in keys])
    with np.errstate(invalid="ignore", divide="ignore"):
        d = np.log(a) - np.log(c)
    d[np.isinf(a) & np.isinf(c)] = 0.0
    finite = np.abs(d[np.isfinite(d)])
    big = (finite.max() if finite.size else 0.0) + 1.0
    # equal to rounding is equal: log(1.25) and -log(0.8) differ in the last bit
    d = np.round(np.where(np.isinf(d), np.sign(d) * big, d), 12)
    p = float(wilcoxon(d).pvalue) if np.any(d != 0) else 1.0
    return {"n": len(keys), "median": float(np.median(r)), "lo": float(lo), "hi": float(hi),
            "win": float(np.mean(a < c)), "p": p}  # fmt: skip


def verdict(st: dict) -> str:
    """``better`` / ``worse`` where the interval excludes 1, else ``no difference found``."""
    if st["hi"] < 1.0:
        return "better"
    if st["lo"] > 1.0:
        return "worse"
    return "no difference found"


def _g(v: float) -> str:
    return "inf" if math.isinf(v) else f"{v:.3g}"


def _p(p: float) -> str:
    return f"{p:.2g}" if p >= 1e-4 else "< 1e-4"


# -- tables and figures -----------------------------------------------------------
def _diverged(d: dict) -> int:
    return sum(math.isinf(v) for v in d.values())


def _not_ok(d: dict) -> str:
    """``k/n``: the runs of ``d`` that are not ok, of all."""
    return f"{_diverged(d)}/{len(d)}"


def divergence_table(values: dict, arms: list) -> list:
    """Held-out runs not ok (diverged or degraded) of every tuned arm: ``k / runs``.

    One row per set and class, then the set's total.
    """
    lines = ["| set | class | " + " | ".join(arms) + " |", "|---|---|" + "---|" * len(arms)]
    for st in SETS:
        classes = list(dict.fromkeys(c for (s, c, _, t) in values if s == st and t == "yes"))
        for c in classes if len(classes) > 1 else []:
            cells = [values.get((st, c, a, "yes"), {}) for a in arms]
            lines.append(f"| {st} | {c} | " + " | ".join(map(_not_ok, cells))
                         + " |")  # fmt: skip
        cells = [pooled(values, st, a, "yes") for a in arms]
        lines.append(f"| {st} | **all** | " + " | ".join(map(_not_ok, cells))
                     + " |")  # fmt: skip
    return lines


def _cells(x: dict) -> str:
    return (f"{_g(x['median'])} [{_g(x['lo'])}, {_g(x['hi'])}] | {x['win']:.0%} | "
            f"{_p(x['p'])} | {x['n']} | {verdict(x)}")  # fmt: skip


STATS_HEAD = "median ratio [95 % interval] | win rate | Wilcoxon p | pairs | verdict |"


def stats_table(values: dict, arms: list, st: str) -> list:
    """One row per class and arm of set ``st``: the arm against tuned CIK (module docstring)."""
    lines = ["| class | arm | " + STATS_HEAD, "|---|---|---|---:|---:|---:|---|"]
    classes = list(dict.fromkeys(c for (s, c, _, _) in values if s == st))
    for c in classes:
        ref = values.get((st, c, "cik", "yes"))
        for a in arms:
            if a == "cik" or ref is None or (st, c, a, "yes") not in values:
                continue
            x = paired_stats(values[(st, c, a, "yes")], ref)
            lines.append(f"| {c} | {a} | {_cells(x)} |")
    return lines


def against_table(values: dict, arms: list, other: str) -> list:
    """Each arm's tuned settings over its ``other`` ones (``no``: defaults, ``frozen``), per set.

    Pooled over the classes of each set; a ratio below 1 means tuning (``no``) or
    adaptation (``frozen``) helped.
    """
    lines = ["| set | arm | " + STATS_HEAD, "|---|---|---|---:|---:|---:|---|"]
    for st in SETS:
        for a in arms:
            base = pooled(values, st, a, other)
            if base:
                x = paired_stats(pooled(values, st, a, "yes"), base)
                lines.append(f"| {st} | {a} | {_cells(x)} |")
    return lines


def _budgets(n: int) -> list:
    """The budgets of :data:`TRIED` within ``n`` evaluations, and ``n`` itself."""
    return [b for b in TRIED if b < n] + [n]


def budget_table(best_so_far: dict) -> list:
    """The median best-so-far objective at :data:`CURVE_AT`, and its change over the
    last quarter of each budget tried."""
    n = min(a.shape[1] for a in best_so_far.values())
    at, budgets = [k for k in CURVE_AT if k <= n], _budgets(n)
    lines = ["| arm | " + " | ".join(f"after {k}" for k in at) + " | "
             + " | ".join(f"change over evaluations {b - b // 4 + 1}-{b}" for b in budgets)
             + " |", "|---|" + "---:|" * (len(at) + len(budgets))]  # fmt: skip
    for arm, a in best_so_far.items():
        med = np.median(a, axis=0)
        cells = [_g(med[k - 1]) for k in at]
        cells += [f"{change(med[:b]):.1%}".replace("-0.0%", "0.0%") for b in budgets]
        lines.append(f"| {arm} | " + " | ".join(cells) + " |")
    return lines


def change(median: np.ndarray) -> float:
    """Relative change of a best-so-far curve over its last quarter (<= 0)."""
    n = median.size
    return float(median[-1] / median[n - n // 4 - 1] - 1.0)


def budget_verdict(best_so_far: dict) -> str:
    """Whether each budget tried was enough, by the :data:`ENOUGH` rule."""
    n = min(a.shape[1] for a in best_so_far.values())
    rule = f"by {ENOUGH:.0%} or more over the last quarter of the budget"
    out = []
    for b in _budgets(n):
        slow = [a for a, x in best_so_far.items() if -change(np.median(x[:, :b], axis=0)) >= ENOUGH]
        if not slow:
            out.append(f"At {b} evaluations no arm's median best objective improved {rule}: "
                       f"the budget is enough.")  # fmt: skip
        else:
            which = "it" if len(slow) == 1 else "them"
            out.append(f"At {b} evaluations still improving {rule}: {', '.join(slow)}. "
                       f"The budget is not enough for {which}.")  # fmt: skip
    return " ".join(out)


def curves(robot_dir: Path) -> dict:
    """``{arm: array (seeds, evaluations)}`` of the best objective so far."""
    runs: dict = {}
    for r in read_csv(robot_dir / CURVES):
        runs.setdefault(r["arm"], {}).setdefault(int(r["seed"]), []).append(
            (int(r["evaluation"]), float(r["objective"]))
        )
    out = {}
    for arm, by_seed in runs.items():
        rows = [np.minimum.accumulate([v for _, v in sorted(ev)]) for ev in by_seed.values()]
        n = min(len(x) for x in rows)
        out[arm] = np.array([x[:n] for x in rows])
    return out


def curves_figure(robot: str, best_so_far: dict):
    """Best-so-far objective against evaluations: median and IQR over seeds, per arm.

    Both axes are logarithmic. The y axis shows the range after the first
    :data:`CURVE_ZOOM` evaluations (the defaults the search starts from can
    score up to the 1000 penalty); earlier points above it run off the top.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.4))
    ax = fig.add_subplot(1, 1, 1)
    lo, hi = math.inf, 0.0
    for arm, a in best_so_far.items():
        x = np.arange(1, a.shape[1] + 1)
        q1, med, q3 = np.percentile(a, [25, 50, 75], axis=0)
        (line,) = ax.plot(x, med, label=f"{arm} ({a.shape[0]} seeds)")
        ax.fill_between(x, q1, q3, color=line.get_color(), alpha=0.15, linewidth=0)
        lo, hi = min(lo, float(q1.min())), max(hi, float(q3[min(CURVE_ZOOM, x.size) - 1]))
    ax.set_xscale("log")
    ax.set_yscale("log")
    if 0 < lo < hi:
        ax.set_ylim(lo / 1.1, hi * 1.1)
    ax.set_xlabel("objective evaluations (1 = the default)")
    ax.set_ylabel("best training objective so far")
    ax.set_title(f"{robot}: median and interquartile range over seeds")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _budget_words(settings: dict) -> str:
    """``budget N per arm``, or each group's budget and arms for a study tuned in groups."""
    if "budgets" not in settings:
        return f"budget {settings['budget']} per arm"
    by: dict = {}
    for arm, b in settings["budgets"].items():
        by.setdefault(b, []).append(arm)
    return "budget " + "; ".join(f"{b} ({', '.join(arms)})" for b, arms in by.items())


def _axes_words(settings: dict) -> str:
    """The task axes the metric sums: the planar arms' x and y, a URDF position task's x, y, z."""
    if str(settings["robot"]).startswith("planar"):
        return "x and y"
    return {"position": "x, y and z", "pose": "x, y, z and the three rotations"}.get(
        settings.get("task") or "position", "the task's axes"
    )


def robot_section(robot_dir: Path, img_rel: str) -> str:
    settings, values = load(robot_dir)
    robot = settings["robot"]
    arms = list(dict.fromkeys(m for (_, _, m, _) in values))
    seeds = settings["seeds"]
    best = curves(robot_dir)
    out = [
        f"### {robot}",
        "",
        f"Files: `study/tuning/{robot_dir.name}/` ({len(seeds)} seeds: "
        f"{', '.join(map(str, seeds))}; "
        f"{_budget_words(settings)}, objective {settings['objective']}, aggregate "
        f"{settings.get('aggregate', 'mean')}; metric {settings['metric']} summed over "
        f"{_axes_words(settings)}).",
        "",
        "#### Held-out runs not ok, diverged or degraded (tuned settings)",
        "",
        *divergence_table(values, arms),
    ]
    for st in SETS:
        out += ["", f"#### `{st}`: each arm over tuned CIK", "", *stats_table(values, arms, st)]
    out += ["", "#### Tuned over default, per set (below 1: tuning helped)", "",
            *against_table(values, arms, "no")]  # fmt: skip
    if any(t == "frozen" for (_, _, _, t) in values):
        out += ["", "#### Adaptation: tuned supervisor over its frozen gains (below 1: "
                "adaptation helped)", "", *against_table(values, arms, "frozen")]  # fmt: skip
    out += ["", "#### Tuning curves", "",
            f"![tuning curves, {robot}]({img_rel}/tuning_curves_{robot}.png)", "",
            "Median over the seeds of the best training objective so far:", "",
            *budget_table(best), "", budget_verdict(best)]  # fmt: skip
    return "\n".join(out) + "\n"


def robot_summary(robot_dir: Path) -> str:
    """The README's table of one robot: per arm, divergences and the verdicts per set."""
    settings, values = load(robot_dir)
    arms = list(dict.fromkeys(m for (_, _, m, _) in values))
    head = (f"| {settings['robot']} ({len(settings['seeds'])} seeds) | held-out runs not ok "
            f"({' · '.join(SETS)}) | " + " | ".join(f"`{st}` against tuned CIK" for st in SETS)
            + " | tuned / default (`test`) |")  # fmt: skip
    lines = [head, "|---|---|" + "---|" * len(SETS) + "---|"]
    for a in arms:
        runs = [pooled(values, st, a, "yes") for st in SETS]
        div = " · ".join(map(_not_ok, runs))
        cells = [_verdict_counts(values, st, a) if a != "cik" else "reference" for st in SETS]
        base = pooled(values, "test", a, "no")
        gain = _g(paired_stats(pooled(values, "test", a, "yes"), base)["median"]) if base else "-"
        lines.append(f"| {a} | {div} | " + " | ".join(cells) + f" | {gain} |")
    return "\n".join(lines) + "\n"


def _verdict_counts(values: dict, st: str, arm: str) -> str:
    """``better in K, worse in M of N classes`` (the rest: no difference found)."""
    got = {"better": [], "worse": []}
    classes = [c for (s, c, m, t) in values if (s, m, t) == (st, arm, "yes")]
    for c in classes:
        ref = values.get((st, c, "cik", "yes"))
        if ref is not None:
            v = verdict(paired_stats(values[(st, c, arm, "yes")], ref))
            if v in got:
                got[v].append(c)
    parts = [f"{k} in {', '.join(v)}" for k, v in got.items() if v]
    if st == "paper":
        return next((k for k, v in got.items() if v), "no difference found")
    rest = len(classes) - sum(map(len, got.values()))
    if rest:
        parts.append(f"no difference in {rest} of {len(classes)} classes")
    return "; ".join(parts)


def robot_dirs(root: Path) -> list:
    return sorted(p.parent for p in Path(root).glob("*/settings.json"))


def section(root: Path, img_rel: str = "img") -> str:
    """The generated section (without the markers)."""
    dirs = robot_dirs(root)
    if not dirs:
        return NO_RESULTS + "\n"
    head = ("Generated by `python tools/tuning_stats.py write study/tuning --doc docs/tuning.md "
            "--img docs/img --readme README.md` from the committed files. Ratios are of the "
            "metric, arm over reference, on the same (seed, scenario) pairs; win rate: the "
            "share of pairs where the arm's metric is lower.\n")  # fmt: skip
    return "\n".join([head, *(robot_section(d, img_rel) for d in dirs)])


def summary(root: Path) -> str:
    """The README's summary of the study (without the markers)."""
    dirs = robot_dirs(root)
    if not dirs:
        return NO_RESULTS.replace("here", "in docs/tuning.md") + "\n"
    head = ("From the committed files under `study/tuning/` (`python tools/tuning_stats.py write "
            "study/tuning --doc docs/tuning.md --img docs/img --readme README.md`). A verdict "
            "is better or worse only where the 95 % bootstrap interval of the median ratio to "
            "tuned CIK excludes 1; the intervals, win rates, p-values, the ablations and the "
            "tuning curves are in [docs/tuning.md](docs/tuning.md#the-study).\n")  # fmt: skip
    return "\n".join([head, *(robot_summary(d) for d in dirs)])


def replace_between(text: str, body: str) -> str:
    """``text`` with the lines between this tool's markers replaced by ``body``."""
    return tuning_tables.replace_between(text, body, BEGIN, END)


def main(argv: list | None = None) -> int:
    from afstik.errors import InputError

    try:
        return _main(argv)
    except InputError as exc:  # a damaged file: one line, as the CLI prints it
        print(f"tuning_stats: {exc}", file=sys.stderr)
        return 2


def _main(argv: list | None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("collect")
    c.add_argument("dirs", nargs="+", type=Path)
    c.add_argument("--out", type=Path, required=True)
    for name in ("write", "check"):
        p = sub.add_parser(name)
        p.add_argument("root", type=Path)
        p.add_argument("--doc", type=Path, required=True)
        p.add_argument("--readme", type=Path, help="also the summary between the same markers")
        if name == "write":
            p.add_argument("--img", type=Path, required=True)
    v = sub.add_parser("verify")
    v.add_argument("dir", type=Path)
    v.add_argument("--sample", type=int, default=20, help="held-out rows to rerun (default 20)")
    v.add_argument("--seed", type=int, default=0, help="seed of the draw (default 0)")
    a = ap.parse_args(argv)
    if a.cmd == "collect":
        collect(a.dirs, a.out)
        return 0
    if a.cmd == "verify":
        n, bad = verify(a.dir, a.sample, a.seed)
        for line in bad:
            print(line, file=sys.stderr)
        print(
            f"tuning_stats: {n} held-out rows of {a.dir} rerun: "
            + (f"{len(bad)} mismatches" if bad else f"all match to {VERIFY_TOL:g}")
        )
        return 1 if bad else 0
    pages = {a.doc: section(a.root)}
    if a.readme is not None:
        pages[a.readme] = summary(a.root)
    texts = {f: f.read_text() for f in pages}
    new = {f: replace_between(texts[f], body) for f, body in pages.items()}
    if a.cmd == "check":
        stale = [str(f) for f in pages if new[f] != texts[f]]
        if stale:
            print(f"tuning_stats: {', '.join(stale)} differ(s) from the files under {a.root}",
                  file=sys.stderr)  # fmt: skip
            return 1
        return 0
    from afstik.io import write_bytes, write_text

    for d in robot_dirs(a.root):
        robot = read_settings(d)["robot"]
        buf = io.BytesIO()
        curves_figure(robot, curves(d)).savefig(buf, format="png", dpi=100)
        write_bytes(a.img / f"tuning_curves_{robot}.png", buf.getvalue())
    for f, text in new.items():
        write_text(f, text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
