"""The study tables of docs/tuning.md, from the output folders of ``afstik tune``.

    python tools/tuning_tables.py DIR [DIR ...]            # print the section
    python tools/tuning_tables.py DIR [DIR ...] --write docs/tuning.md

Each DIR is the ``--out`` of one ``afstik tune --method all`` run (its
``tuning.json``, ``heldout.csv`` and ``heldout.md``); several DIRs may hold
the same robot tuned with other ``--seed`` values. The section holds:

* when a robot was tuned with several seeds: per scenario class and method,
  the method's held-out mean over the same seed's tuned CIK mean, as the
  median and range over the seeds, and in how many seeds the method had
  the lowest mean of the class (how much of a ranking survives another
  optimizer run);
* a summary of the lowest seed of each robot: per scenario class, the best
  tuned method (lowest mean of the tune's metric over the held-out
  scenarios), its mean over tuned CIK's, and the best fuzzy method's mean
  over tuned CIK's (the question "does gain adaptation pay against the best
  fixed gains?");
* the lowest seed's ``heldout.md`` of each robot, its headings moved under
  the robot's, with the command that made it (``--out`` written as
  ``study/ROBOT``, or ``study/seedS/ROBOT`` with several seeds).

``--write FILE`` replaces the text between the lines ``<!-- tuning-tables:begin -->``
and ``<!-- tuning-tables:end -->`` of FILE (both must be there).
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

from afstik.tuning.report import ratio_text, winners

BEGIN, END = "<!-- tuning-tables:begin -->", "<!-- tuning-tables:end -->"
FUZZY = ("afstik", "rrb-afstik", "rrbsi-afstik")


def _class_of(set_name: str, scenario: str) -> str:
    if set_name == "paper":
        return "paper"
    m = re.match(r"(test|ood)-(.+)-\d+$", scenario)
    if not m:
        return scenario
    return m.group(2) if m.group(1) == "test" else f"ood {m.group(2)}"


def means(folder: Path, metric: str) -> dict:
    """``{(class, method): mean}`` of the tuned rows of ``heldout.csv`` (diverged = inf)."""
    groups: dict = {}
    from afstik.files.tune import read_tune_heldout

    for r in read_tune_heldout(folder / "heldout.csv"):  # checked: damage is one line
        if r["tuned"] != "yes":
            continue
        v = float(r[metric]) if r["status"] == "ok" else math.inf
        v = v if math.isfinite(v) else math.inf
        groups.setdefault((_class_of(r["set"], r["scenario"]), r["method"]), []).append(v)
    return {k: sum(v) / len(v) for k, v in groups.items()}


def _g(v: float) -> str:
    return "diverged" if not math.isfinite(v) else f"{v:.3g}"


def _ratio(value: float, cik: float) -> str:
    """``value / cik`` with 3 digits; ``diverged (tuned cik)`` when the reference diverged."""
    return ratio_text(value, cik, digits=3, ref_name="tuned cik")


def _settings(folder: Path) -> dict:
    from afstik.files.tune import read_tuning_json

    return read_tuning_json(folder / "tuning.json")["settings"]


def _by_robot(folders: list) -> dict:
    """``{robot: [folders, lowest seed first]}`` in the order the robots first appear."""
    out: dict = {}
    for f in folders:
        out.setdefault(_settings(f)["robot"], []).append(f)
    for fs in out.values():
        fs.sort(key=lambda f: _settings(f)["seed"])
    return out


def _study_dir(folder: Path, several: bool) -> str:
    s = _settings(folder)
    return f"study/seed{s['seed']}/{s['robot']}" if several else f"study/{s['robot']}"


def across_seeds(robot: str, folders: list) -> str:
    """Per class and method: median [range] of mean / tuned CIK mean over the seeds, and wins."""
    cols = [means(f, _settings(f)["metric"]) for f in folders]
    classes = list(dict.fromkeys(c for col in cols for c, _ in col))
    methods = list(dict.fromkeys(m for col in cols for _, m in col))
    n = len(cols)
    lines = [
        f"#### {robot}: {n} seeds ({', '.join(str(_settings(f)['seed']) for f in folders)})",
        "",
        "Each cell: the method's held-out mean over tuned CIK's mean of the same seed, as "
        "median (lowest to highest) over the seeds in which tuned CIK's mean is finite, then "
        'in how many seeds the method had the lowest mean of the class ("diverged": a '
        "diverged held-out run).",
        "",
        "| class | " + " | ".join(methods) + " |",
        "|---|" + "---|" * len(methods),
    ]
    for c in classes:
        ratios: dict = {m: [] for m in methods}
        wins = dict.fromkeys(methods, 0)
        ties = dict.fromkeys(methods, 0)
        cik_diverged = 0
        for col in cols:
            row = {m: v for (cc, m), v in col.items() if cc == c}
            best = winners(row)
            for m in best:
                if len(best) == 1:
                    wins[m] += 1
                else:
                    ties[m] += 1
            if not math.isfinite(row["cik"]):
                cik_diverged += 1
                continue
            for m in methods:
                ratios[m].append(row[m] / row["cik"])
        cells = []
        for m in methods:
            r = sorted(ratios[m])
            won = f"{wins[m]}/{n}" + (f" (+{ties[m]} tied)" if ties[m] else "")
            if m == "cik":
                note = f" (diverged in {cik_diverged})" if cik_diverged else ""
                cells.append(f"1{note}, {won}")
            elif not r:
                cells.append(f"-, {won}")
            else:
                k = len(r)
                med = r[k // 2] if k % 2 else 0.5 * (r[k // 2 - 1] + r[k // 2])
                cells.append(f"{_g(med)} ({_g(r[0])} to {_g(r[-1])}), {won}")
        lines.append(f"| {c} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def summary(folders: list) -> str:
    """The winner table over every folder (one column group per robot)."""
    heads, cols = [], []
    for f in folders:
        s = _settings(f)
        heads.append(s["robot"])
        cols.append(means(f, s["metric"]))
    classes = list(dict.fromkeys(c for col in cols for c, _ in col))
    lines = [
        "| class | "
        + " | ".join(
            f"{r}: best tuned | {r}: best / tuned cik | {r}: best fuzzy / tuned cik" for r in heads
        )
        + " |",
        "|---|" + "---|---|---|" * len(heads),
    ]
    for c in classes:
        cells = []
        for col in cols:
            row = {m: v for (cc, m), v in col.items() if cc == c}
            win = winners(row)
            cik = row.get("cik", math.nan)
            fz = winners({m: v for m, v in row.items() if m in FUZZY})
            best_fz = f"{_ratio(row[fz[0]], cik)} ({' = '.join(fz)})" if fz else "-"
            cells += [" = ".join(win), _ratio(row[win[0]], cik), best_fz]
        lines.append(f"| {c} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def robot_section(folder: Path, several: bool = False) -> str:
    """One folder's ``heldout.md`` under a ``### ROBOT`` heading."""
    s = _settings(folder)
    robot, where = s["robot"], _study_dir(folder, several)
    cmd = re.sub(r"--out \S+", f"--out {where}", s["command"])
    seed = f" (seed {s['seed']})" if several else ""
    out = [f"### {robot}{seed}", "", "```", cmd, "```", "",
           f"Tables: `{where}/heldout.md` as that command writes it.", ""]  # fmt: skip
    for line in (folder / "heldout.md").read_text().splitlines()[1:]:
        if line.startswith("Command:"):
            continue
        if line.startswith("## "):
            line = f"#### {robot}: {line[3:]}"
        if line.strip() or (out and out[-1].strip()):
            out.append(line)
    return "\n".join(out).strip() + "\n"


def section(folders: list) -> str:
    """The whole generated section (across seeds, summary, then one part per robot)."""
    robots = _by_robot(folders)
    several = any(len(fs) > 1 for fs in robots.values())
    first = [fs[0] for fs in robots.values()]
    cmd = "python tools/tuning_tables.py " + " ".join(
        _study_dir(f, several) for fs in robots.values() for f in fs
    )
    parts = [f"Generated by `{cmd} --write docs/tuning.md`.", ""]
    if several:
        parts += ["### Across seeds", ""]
        parts += [across_seeds(r, fs) for r, fs in robots.items() if len(fs) > 1]
    seed = " (lowest seed of each robot)" if several else ""
    parts += [
        f"### Summary: who wins, by class{seed}",
        "",
        "Best tuned method per class (lowest mean over the held-out scenarios), its "
        "mean over tuned CIK's, and the best fuzzy method's mean over tuned CIK's "
        "(below 1: better than the best fixed gains found with the same budget; "
        "`a = b`: a tie; `diverged (tuned cik)`: tuned CIK diverged, no ratio).",
        "",
        summary(first),
    ]
    parts += [robot_section(f, several) for f in first]
    return "\n".join(parts)


def replace_between(text: str, body: str, begin: str = BEGIN, end: str = END) -> str:
    """``text`` with the lines between the markers ``begin`` and ``end`` replaced by ``body``."""
    if text.count(begin) != 1 or text.count(end) != 1 or text.index(begin) > text.index(end):
        raise SystemExit(f"the file needs one {begin} line and one {end} after it")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    return f"{head}{begin}\n\n{body.strip()}\n\n{end}{tail}"


def main(argv: list | None = None) -> int:
    from afstik.errors import InputError

    try:
        return _main(argv)
    except InputError as exc:  # a damaged file: one line, as the CLI prints it
        print(f"tuning_tables: {exc}", file=sys.stderr)
        return 2


def _main(argv: list | None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dirs", nargs="+", type=Path, help="afstik tune --out folders")
    ap.add_argument("--write", type=Path, help="replace the marked section of this file")
    args = ap.parse_args(argv)
    for d in args.dirs:
        for name in ("tuning.json", "heldout.csv", "heldout.md"):
            if not (d / name).is_file():
                print(f"tuning_tables: {d / name}: missing (an unfinished tune?)", file=sys.stderr)
                return 2
    body = section(args.dirs)
    if args.write is None:
        sys.stdout.write(body)
        return 0
    args.write.write_text(replace_between(args.write.read_text(), body))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
