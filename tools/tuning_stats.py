"""The tuning study's statistics, tables and figures, from committed result files.

    python tools/tuning_stats.py collect DIR [DIR ...] --out study/tuning/ROBOT
    python tools/tuning_stats.py write study/tuning --doc docs/tuning.md --img docs/img
    python tools/tuning_stats.py check study/tuning --doc docs/tuning.md

``collect`` turns the ``--out`` folders of ``afstik tune`` (one per seed, the
same settings otherwise, e.g. ``afstik tune --seeds 0-9 --out study/planar2``
makes ``study/planar2/seed0`` ... ``seed9``) into the compact files that are
committed: ``heldout.csv`` (every held-out run of every seed, with a ``seed``
column), ``curves.csv`` (``arm,seed,evaluation,objective``: every objective
evaluation, in order) and ``settings.json`` (the tune's settings without the
seed, and the seeds).

``write`` regenerates every table of the study in the file ``--doc`` (between
``<!-- tuning-stats:begin -->`` and ``<!-- tuning-stats:end -->``) and the
tuning-curve figures ``--img/tuning_curves_ROBOT.png`` from those files
alone; ``check`` exits 1 if the file's section differs from what ``write``
would put there (``tests/tuning/test_tuning_stats_tool.py`` runs it on
docs/tuning.md).

Statistics, per robot, held-out set (``test``, ``ood``) and class, for every
tuned arm against tuned CIK, over the pairs (seed, scenario) (the same
scenario in the same seed, so the comparison is paired):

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
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import tuning_tables  # noqa: E402 (the sibling tool: its marker replacement)

BEGIN, END = "<!-- tuning-stats:begin -->", "<!-- tuning-stats:end -->"
#: Bootstrap resamples of the median ratio.
BOOTSTRAP = 2000
HELDOUT_SETS = ("test", "ood")
NO_RESULTS = (
    "No study results are committed yet (`study/tuning/` holds none): every table and "
    "figure of the study is generated here from them by `python tools/tuning_stats.py write "
    "study/tuning --doc docs/tuning.md --img docs/img`, and no number is written by hand."
)


# -- collect ----------------------------------------------------------------------
def collect(folders: list, out: Path) -> None:
    """Write ``out/heldout.csv``, ``out/curves.csv`` and ``out/settings.json`` from tune folders."""
    settings, seeds, held, curves = None, [], [], []
    for f in sorted(folders, key=lambda f: _tune_settings(f)["seed"]):
        s = _tune_settings(f)
        rest = {k: v for k, v in s.items() if k not in ("seed", "command")}
        if settings is not None and rest != settings:
            raise SystemExit(f"tuning_stats: {f}: other settings than the first folder")
        settings = rest
        seeds.append(s["seed"])
        with open(f / "heldout.csv", newline="") as fh:
            for r in csv.DictReader(fh):
                held.append({"seed": s["seed"], **r})
        doc = json.loads((f / "tuning.json").read_text())
        for arm, m in doc["methods"].items():
            for e in m["evaluations"]:
                curves.append((arm, s["seed"], e["index"], e["objective"]))
    if settings is None:
        raise SystemExit("tuning_stats: no tune folder given")
    out.mkdir(parents=True, exist_ok=True)
    cols = ["seed"] + [c for c in (held[0] if held else {}) if c != "seed"]
    with open(out / "heldout.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, cols)
        w.writeheader()
        w.writerows(held)
    with open(out / "curves.csv", "w", newline="") as fh:
        w2 = csv.writer(fh)
        w2.writerow(["arm", "seed", "evaluation", "objective"])
        w2.writerows((a, s, i, f"{v:.10g}") for a, s, i, v in curves)
    doc = {**settings, "seeds": seeds}
    (out / "settings.json").write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n")


def _tune_settings(folder: Path) -> dict:
    return json.loads((Path(folder) / "tuning.json").read_text())["settings"]


# -- statistics -------------------------------------------------------------------
def _class(scenario: str) -> str:
    parts = scenario.split("-")
    return "-".join(parts[1:-1]) if len(parts) > 2 else scenario


def load(robot_dir: Path) -> tuple:
    """Settings and ``values[(set, class, arm)][(seed, scenario)] = J`` (inf: diverged)."""
    settings = json.loads((robot_dir / "settings.json").read_text())
    metric = settings["metric"]
    values: dict = {}
    with open(robot_dir / "heldout.csv", newline="") as fh:
        for r in csv.DictReader(fh):
            if r["tuned"] != "yes" or r["set"] not in HELDOUT_SETS:
                continue
            v = float(r[metric]) if r["status"] == "ok" else math.inf
            v = v if math.isfinite(v) else math.inf
            key = (r["set"], _class(r["scenario"]), r["method"])
            values.setdefault(key, {})[(int(r["seed"]), r["scenario"])] = v
    return settings, values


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
def divergence_table(values: dict, arms: list) -> list:
    """Held-out divergences of every tuned arm, per set: ``diverged / runs (seeds x scenarios)``."""
    lines = ["| set | " + " | ".join(arms) + " |", "|---|" + "---|" * len(arms)]
    for st in HELDOUT_SETS:
        cells = []
        for a in arms:
            vs = [v for (s, _, m), d in values.items() if s == st and m == a for v in d.values()]
            cells.append(f"{sum(math.isinf(v) for v in vs)}/{len(vs)}")
        lines.append(f"| {st} | " + " | ".join(cells) + " |")
    return lines


def stats_table(values: dict, arms: list, st: str) -> list:
    """One row per class of set ``st``: each arm against tuned CIK (module docstring)."""
    others = [a for a in arms if a != "cik"]
    lines = ["| class | " + " | ".join(others) + " |", "|---|" + "---|" * len(others)]
    classes = list(dict.fromkeys(c for (s, c, _) in values if s == st))
    for c in classes:
        cells = []
        for a in others:
            if (st, c, a) not in values or (st, c, "cik") not in values:
                cells.append("-")
                continue
            x = paired_stats(values[(st, c, a)], values[(st, c, "cik")])
            cells.append(f"{_g(x['median'])} [{_g(x['lo'])}, {_g(x['hi'])}], win "
                         f"{x['win']:.0%}, p {_p(x['p'])}, n {x['n']}: {verdict(x)}")  # fmt: skip
        lines.append(f"| {c} | " + " | ".join(cells) + " |")
    return lines


def curves(robot_dir: Path) -> dict:
    """``{arm: array (seeds, evaluations)}`` of the best objective so far."""
    runs: dict = {}
    with open(robot_dir / "curves.csv", newline="") as fh:
        for r in csv.DictReader(fh):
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
    """Best-so-far objective against evaluations: median and IQR over seeds, per arm."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.0))
    ax = fig.add_subplot(1, 1, 1)
    for arm, a in best_so_far.items():
        x = np.arange(1, a.shape[1] + 1)
        q1, med, q3 = np.percentile(a, [25, 50, 75], axis=0)
        (line,) = ax.plot(x, med, label=f"{arm} ({a.shape[0]} seeds)")
        ax.fill_between(x, q1, q3, color=line.get_color(), alpha=0.2, linewidth=0)
    ax.set_xlabel("objective evaluations")
    ax.set_ylabel("best training objective so far")
    ax.set_yscale("log")
    ax.set_title(f"{robot}: median and interquartile range over seeds")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def robot_section(robot_dir: Path, img_rel: str) -> str:
    settings, values = load(robot_dir)
    robot = settings["robot"]
    arms = list(dict.fromkeys(m for (_, _, m) in values))
    seeds = settings["seeds"]
    out = [
        f"### {robot}",
        "",
        f"Files: `study/tuning/{robot_dir.name}/` ({len(seeds)} seeds: "
        f"{', '.join(map(str, seeds))}; "
        f"budget {settings['budget']} per arm, objective {settings['objective']}, aggregate "
        f"{settings.get('aggregate', 'mean')}; metric {settings['metric']} summed over x and y).",
        "",
        "#### Held-out divergences (tuned settings)",
        "",
        *divergence_table(values, arms),
    ]
    for st in HELDOUT_SETS:
        out += ["", f"#### `{st}`: each arm over tuned CIK", "", *stats_table(values, arms, st)]
    out += ["", f"![tuning curves, {robot}]({img_rel}/tuning_curves_{robot}.png)"]
    return "\n".join(out) + "\n"


def robot_dirs(root: Path) -> list:
    return sorted(p.parent for p in Path(root).glob("*/settings.json"))


def section(root: Path, img_rel: str = "img") -> str:
    """The generated section (without the markers)."""
    dirs = robot_dirs(root)
    if not dirs:
        return NO_RESULTS + "\n"
    head = ("Generated by `python tools/tuning_stats.py write study/tuning --doc docs/tuning.md "
            "--img docs/img` from the committed files; cells: median ratio [95 % bootstrap "
            "interval], win rate, Wilcoxon p, pairs, verdict.\n")  # fmt: skip
    return "\n".join([head, *(robot_section(d, img_rel) for d in dirs)])


def replace_between(text: str, body: str) -> str:
    """``text`` with the lines between this tool's markers replaced by ``body``."""
    return tuning_tables.replace_between(text, body, BEGIN, END)


def main(argv: list | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("collect")
    c.add_argument("dirs", nargs="+", type=Path)
    c.add_argument("--out", type=Path, required=True)
    for name in ("write", "check"):
        p = sub.add_parser(name)
        p.add_argument("root", type=Path)
        p.add_argument("--doc", type=Path, required=True)
        if name == "write":
            p.add_argument("--img", type=Path, required=True)
    a = ap.parse_args(argv)
    if a.cmd == "collect":
        collect(a.dirs, a.out)
        return 0
    text = a.doc.read_text()
    new = replace_between(text, section(a.root))
    if a.cmd == "check":
        if new != text:
            print(f"tuning_stats: {a.doc} differs from the files under {a.root}", file=sys.stderr)
            return 1
        return 0
    for d in robot_dirs(a.root):
        robot = json.loads((d / "settings.json").read_text())["robot"]
        curves_figure(robot, curves(d)).savefig(a.img / f"tuning_curves_{robot}.png", dpi=100)
    a.doc.write_text(new)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
