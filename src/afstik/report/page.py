"""The report page: one self-contained HTML file for any afstik output folder.

[`build_report`][afstik.report.page.build_report] reads a folder
([`afstik.report.folder`][afstik.report.folder]) and assembles, in this order: the results (for one
run its status and headline metrics per axis, [`afstik.report.summary`][afstik.report.summary]; for
a study its runs by status, diverged and refused ones marked), its tables (Markdown documents
such as ``tables.md``, where ours stand beside the paper's, and its CSV
tables), for every group of runs the path plot, the errors, the arm
animation and the other time plots, and last the settings, folded. plotly's
JavaScript bundle is inlined, as are the styles and the small script that
drives the animations, so the page makes no network request when it opens.
"""

from __future__ import annotations

import html
from dataclasses import dataclass, field
from pathlib import Path

from afstik.errors import InputError
from afstik.report.animation import ANIMATION_JS, arm_animation
from afstik.report.folder import BAD_STATUSES, Folder, RunData, read_folder, read_run
from afstik.report.summary import headline_html, settings_html
from afstik.report.tables import csv_html, markdown_html, table_html
from afstik.report.timeplots import path_figure, time_figures

__all__ = ["Report", "build_report", "write_report", "REPORT_NAME"]

#: File name of the report inside the folder.
REPORT_NAME = "report.html"

#: Markdown and CSV documents shown, per kind of folder, in this order.
DOCUMENTS = {
    "reproduce": (["tables.md"], ["table4.csv", "table5.csv"]),
    "robustness": (["robustness.md"], ["robustness.csv"]),
    "batch": ([], ["runs.csv"]),
    "tune": (["heldout.md"], ["heldout.csv"]),
    "run": ([], []),
}

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;margin:1.5em auto;
max-width:1200px;padding:0 1em;color:#222}
h1{font-size:1.6em}h2{font-size:1.3em;border-bottom:1px solid #ddd;padding-bottom:.2em}
h3{font-size:1.1em}table{border-collapse:collapse;margin:.6em 0 1.2em;font-size:.85em}
th,td{border:1px solid #ccc;padding:.2em .5em;text-align:right}th{background:#f3f3f3}
td:first-child,th:first-child{text-align:left}tr.bad td{background:#fde8e8;color:#a00}
.status-bad{color:#a00;font-weight:bold}.status-ok{color:#070}
.note{color:#666;font-size:.9em}.controls{margin:.4em 0}
.anim-slider{width:50%;vertical-align:middle}
details{margin:.5em 0}summary{cursor:pointer;font-weight:bold}
.headline{font-size:1.05em}table.metrics{font-size:.95em}
details.settings{margin-top:2em}
table.settings td:last-child,table.settings th:last-child{text-align:left}
.plot{margin:.3em 0;overflow:hidden}
"""


@dataclass
class Report:
    """A finished report page.

    ``html`` is the whole page; ``folder`` the folder it describes, ``kind``
    its kind and ``runs`` the number of runs plotted.
    """

    html: str
    folder: Path
    kind: str
    runs: int = 0
    notes: list[str] = field(default_factory=list)

    def save(self, out_dir=None) -> Path:
        """Write ``report.html`` into ``out_dir`` (default: the folder) atomically."""
        from afstik.io import write_text

        out = Path(out_dir) if out_dir is not None else self.folder
        return write_text(out / REPORT_NAME, self.html)


def _fig_html(fig, div_id: str) -> str:
    return fig.to_html(
        full_html=False,
        include_plotlyjs=False,
        div_id=div_id,
        config={"displaylogo": False, "scrollZoom": True, "responsive": True},
    )


def _status(s: str) -> str:
    cls = "status-bad" if s in BAD_STATUSES else "status-ok"
    return f'<span class="{cls}">{html.escape(s)}</span>'


def _metric_row(r: RunData) -> list[str]:
    m = r.metrics
    iae = m.get("IAE") or {}
    iae_s = ", ".join(f"{a} {v:.4g}" for a, v in iae.items() if isinstance(v, int | float))
    reason = m.get("reason") or ""
    return [r.group or "-", r.name, str(m.get("method", "")), r.status, reason, iae_s]


def _group_of(folder: Folder, p: Path) -> str:
    rel = p.relative_to(folder.path)
    parts = rel.parts
    if folder.kind == "run":
        return ""
    if parts and parts[0] == "runs":
        parts = parts[1:]
    return "/".join(parts[:-1]) if len(parts) > 1 else ""


def build_report(
    folder, *, max_runs: int = 40, max_points: int = 1500, max_frames: int = 300
) -> Report:
    """Build the report of the output folder ``folder`` (not yet written; see
    [`Report.save`][afstik.report.page.Report.save]).

    The page leads with the results (a run's status and per-axis metrics,
    [`afstik.report.summary`][afstik.report.summary]; a study's runs by status), then the
    folder's tables, then per group of runs the path, the errors, the arm
    animation and the other time plots; the settings come last, folded.

    Parameters
    ----------
    folder : path
        Any folder written by ``afstik run``, ``reproduce``, ``robustness``,
        ``batch`` or ``tune``.
    max_runs : int
        Runs whose time series are plotted (the first ones, in folder order);
        all runs appear in the status table.
    max_points : int
        Displayed samples per trace (min/max preserving decimation).
    max_frames : int
        Animation frames per run.
    """
    from afstik.errors import check_positive

    check_positive("max_runs", max_runs)
    f = read_folder(folder)
    notes: list[str] = []
    title = f"afstik {f.kind}: {f.path.name or f.path.resolve().name}"
    body = [
        f"<h1>{html.escape(title)}</h1>",
        f'<p class="note">Folder <code>{html.escape(str(f.path))}</code>.</p>',
    ]
    runs = [read_run(p, name=p.name, group=_group_of(f, p)) for p in f.runs[:max_runs]]
    if len(f.runs) > max_runs:
        notes.append(f"{len(f.runs) - max_runs} more runs are not plotted (max_runs={max_runs}).")
    if f.kind == "run" and runs:
        body.append("<h2>Results</h2>" + headline_html(runs[0]))
    else:
        body.append("<h2>Status</h2>" + _study_status(f, runs, notes))
    tables = _tables(f)
    if tables:
        body.append("<h2>Tables</h2>" + tables)
    groups: dict[str, list[RunData]] = {}
    for r in runs:
        groups.setdefault(r.group, []).append(r)
    for gi, (g, members) in enumerate(groups.items()):
        head = g or (members[0].name if f.kind != "run" else "the run")
        body.append(f'<h2 id="group-{gi}">Runs: {html.escape(head)}</h2>')
        body.append(_group_html(gi, members, max_points, max_frames))
    if notes:
        body.append(
            "<h2>Notes</h2>" + "".join(f'<p class="note">{html.escape(n)}</p>' for n in notes)
        )
    if f.kind == "run" and runs:
        body.append(settings_html(runs[0].metrics))
    elif "settings" in f.summary:
        body.append(settings_html({"settings": f.summary["settings"]}))
    return Report(_page(title, body), f.path, f.kind, len(runs), notes)


def _study_status(f: Folder, runs: list[RunData], notes: list[str]) -> str:
    """Runs by status and the table of the runs plotted (every kind but ``run``)."""
    out = []
    counts = f.summary.get("counts")
    if isinstance(counts, dict):
        out.append(
            "<p>Runs by status: "
            + ", ".join(f"{_status(k)} {v}" for k, v in counts.items() if v)
            + "</p>"
        )
    if runs:
        rows = [["group", "run", "method", "status", "reason", "IAE"]]
        rows += [_metric_row(r) for r in runs]
        out.append("<h3>Runs plotted</h3>" + table_html(rows, "runs"))
    else:
        notes.append(
            "No run time series in this folder (reproduce: --save-timeseries "
            "or --report; batch: --timeseries), so no plots or animation."
        )
    return "".join(out)


def _tables(f: Folder) -> str:
    """The folder's Markdown documents and CSV tables (`DOCUMENTS`)."""
    mds, csvs = DOCUMENTS[f.kind]
    out = []
    for name in mds:
        t = f.text(name)
        if t:
            out.append(f'<section class="doc" data-file="{name}">{markdown_html(t)}</section>')
    for name in csvs:
        t = f.text(name)
        if t:
            _check_csv(f.path / name)
            out.append(
                f'<details class="csv" data-file="{name}"><summary>{name}</summary>'
                f"{csv_html(t)}</details>"
            )
    return "\n".join(out)


def _check_csv(path: Path) -> None:
    """A CSV shown on the page, read through its checked reader where afstik has one (a
    damaged file is one line of [`InputError`][afstik.errors.InputError], not a traceback)."""
    import csv

    from afstik.files.batch import read_runs_csv
    from afstik.files.tune import read_tune_heldout

    readers = {"runs.csv": read_runs_csv, "heldout.csv": read_tune_heldout}
    if path.name in readers:
        readers[path.name](path)
        return
    try:
        list(csv.reader(path.read_text().splitlines(), strict=True))
    except csv.Error as exc:
        raise InputError(
            str(path), f"not CSV ({exc})", f"{path.name} as afstik writes it"
        ) from None


def _group_html(gi: int, members: list[RunData], max_points: int, max_frames: int) -> str:
    """One group's plots: path and errors first, then the arm animation and the rest."""
    out = []
    bad = [r.name for r in members if r.status in BAD_STATUSES]
    if bad:
        out.append(
            '<p class="status-bad">Not finished normally: ' + html.escape(", ".join(bad)) + "</p>"
        )
    first = []
    path = path_figure(members, max_points)
    if path is not None:
        first.append(_fig_html(path, f"path-{gi}"))
    times = [
        _fig_html(fig, f"time-{gi}-{k}") for k, fig in enumerate(time_figures(members, max_points))
    ]
    first += times[:1]
    out.append("".join(f'<div class="plot">{p}</div>' for p in first))
    anim = arm_animation(members, f"anim-{gi}", max_frames=max_frames)
    if anim:
        out.append(anim)
    out.append("".join(f'<div class="plot">{p}</div>' for p in times[1:]))
    return "".join(out)


def _page(title: str, body: list[str]) -> str:
    """The whole HTML document, plotly's bundle and the animation script inlined."""
    import plotly.offline

    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(title)}</title><style>{_CSS}</style>"
        f"<script>{plotly.offline.get_plotlyjs()}</script>"
        f"<script>{ANIMATION_JS}</script></head><body>" + "\n".join(body) + "</body></html>\n"
    )


def write_report(folder, **kw) -> Path:
    """Build and save the report of ``folder``; returns the path of ``report.html``."""
    return build_report(folder, **kw).save()
