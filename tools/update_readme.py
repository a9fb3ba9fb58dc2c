"""Paste the numbers of ``afstik reproduce`` (and ``afstik robustness``) into the README and docs.

    afstik reproduce --out results && afstik robustness --out robustness
    python tools/update_readme.py results robustness

Replaces the blocks between ``<!-- begin:NAME -->`` and ``<!-- end:NAME -->``
and the inline values ``<!-- v:NAME -->...<!-- /v -->`` wherever they stand in
README.md and the pages of docs/ (the README carries the headline numbers,
docs/paper.md the whole tables), so that every number there comes from a
command anyone can rerun. A block or value that no file carries is an error.
The speed block comes from ``benchmarks/results/results.md``
(``python benchmarks/run.py``) when that file exists.
"""

from __future__ import annotations

import csv
import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The paper's five methods, in the order of the headline table.
METHODS = ("cik", "csosm-aik", "afstik", "rrb-afstik", "rrbsi-afstik")
#: Text of the generated tables that names a place which has moved.
MOVED_TEXT = {"(README, interpretation 16)": "(interpretation 16 above)"}


def pages(root: Path) -> list[Path]:
    """The files whose blocks and values this tool fills."""
    return [root / "README.md", *sorted((root / "docs").glob("*.md"))]


def _block(texts: dict[Path, str], name: str, body: str) -> None:
    pat = re.compile(rf"(<!-- begin:{name} -->\n).*?(<!-- end:{name} -->)", re.S)
    hits = [p for p, t in texts.items() if pat.search(t)]
    if not hits:
        raise SystemExit(f"no page has the block {name!r}")
    for p in hits:
        texts[p] = pat.sub(lambda m: m.group(1) + body.rstrip() + "\n" + m.group(2), texts[p])


def _value(texts: dict[Path, str], name: str, value: str) -> None:
    pat = re.compile(rf"(<!-- v:{name} -->).*?(<!-- /v -->)")
    hits = [p for p, t in texts.items() if pat.search(t)]
    if not hits:
        raise SystemExit(f"no page has the value {name!r}")
    for p in hits:
        texts[p] = pat.sub(lambda m: m.group(1) + value + m.group(2), texts[p])


def _bench_sections(md: str, numbers) -> str:
    """The title line and the sections ``## N.`` of benchmarks/results/results.md."""
    parts = md.split("\n## ")
    title = parts[0].splitlines()[0].lstrip("# ").strip()
    keep = [p for p in parts[1:] if p.split(" ", 1)[0] in numbers]
    body = "\n".join("#### " + p.rstrip() + "\n" for p in keep)
    body = re.sub(r" \((?:issue|Issue) \d+\)", "", body)
    return (
        f"From `python benchmarks/run.py`, {title}; the whole output, machine included, is in "
        f"[docs/performance.md](docs/performance.md).\n\n{body}"
    )


def _robustness_winners(md: str) -> str:
    """The "who wins where" table of an ``afstik robustness`` robustness.md."""
    part = md.split("## Who wins where", 1)[1]
    head, _, rest = part.partition("\n\n")
    table = rest.split("\n\n", 1)[0]
    return f"#### Who wins where{head}\n\n{table}\n"


def _headline(res: Path) -> str:
    """IAE and late RMS of the paper's five methods in both experiments (table4/5.csv)."""
    rows = {}
    for table in ("table4", "table5"):
        with open(res / f"{table}.csv", newline="") as f:
            rows[table] = {r["method"]: r for r in csv.DictReader(f)}
    lines = [
        "| method | planar2 IAE x, y (m·s) | RMS x, y after 2 s (mm) "
        "| planar3 IAE x, y (m·s) | RMS x, y after 2 s (mm) |",
        "|---|---|---|---|---|",
    ]
    for m in METHODS:
        cells = []
        for table in ("table4", "table5"):
            r = rows[table][m]
            iae = (float(r["IAE_x"]), float(r["IAE_y"]))
            rms = (1e3 * float(r["rms_after_transient_x"]), 1e3 * float(r["rms_after_transient_y"]))
            cells += [f"{iae[0]:.4g}, {iae[1]:.4g}", f"{rms[0]:.3g}, {rms[1]:.3g}"]
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(folder: str, robustness: str | None = None, root: Path = ROOT) -> None:
    res = Path(folder)
    texts = {p: p.read_text() for p in pages(root) if p.is_file()}
    before = dict(texts)
    md = (res / "tables.md").read_text()
    tables, _, crossing = md.partition("### The singular crossing")
    tables = tables.split("\n", 2)[2] if tables.startswith("# ") else tables
    for old, new in MOVED_TEXT.items():
        tables = tables.replace(old, new)
    _block(texts, "tables", tables.replace("### ", "#### "))
    if crossing:
        _block(texts, "crossing", "####" + " The singular crossing" + crossing)
    _block(texts, "headline", _headline(res))
    rules = json.loads((res / "rule_bases.json").read_text())
    _value(texts, "rule_product", f"{rules['product']['max_abs_diff_7_vs_49']:.1e}")
    _value(texts, "rule_min", f"{rules['min']['max_abs_diff_7_vs_49']:.1f}")
    _value(texts, "rule16_min", f"{rules['min']['max_abs_diff_16_vs_49']:.1e}")
    poles = json.loads((res / "error_dynamics.json").read_text())
    tau = [p for p in poles if p["K"] == 1000.0][0]["slow_time_constant_s"]
    _value(texts, "pole_tau", f"{tau:.3f}")
    bench = root / "benchmarks" / "results" / "results.md"
    if bench.is_file():
        _block(texts, "bench", _bench_sections(bench.read_text(), ("3.",)))
    if robustness:
        rob = (Path(robustness) / "robustness.md").read_text()
        _block(texts, "robustness", _robustness_winners(rob))
    for path, text in texts.items():
        if text != before[path]:
            path.write_text(text)
            print(f"{path.relative_to(root)} updated from {res}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results", *sys.argv[2:3])
