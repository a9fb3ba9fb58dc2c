"""The folder's tables as HTML: its Markdown documents and its CSV files.

afstik's Markdown documents (``tables.md``, ``robustness.md``,
``heldout.md``) are headings, paragraphs and pipe tables;
[`markdown_html`][afstik.report.tables.markdown_html] renders exactly that subset, cell for cell, so
a table on the page reads as it does in the file. Rows whose ``status`` cell is not ``ok``
(diverged, unreachable, refused, error) get the class ``bad`` and are drawn in red.
"""

from __future__ import annotations

import csv
import html
import io
import re

from afstik.report.folder import BAD_STATUSES

__all__ = ["markdown_html", "csv_html", "table_html", "markdown_tables"]

_CODE = re.compile(r"`([^`]+)`")


def _inline(text: str) -> str:
    out = html.escape(text)
    return _CODE.sub(lambda m: f"<code>{m.group(1)}</code>", out)


def _cells(line: str) -> list[str]:
    line = line.strip()
    if line.startswith("|"):
        line = line[1:]
    if line.endswith("|"):
        line = line[:-1]
    return [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line)]


def _is_rule(line: str) -> bool:
    return bool(re.fullmatch(r"\|?\s*:?-{3,}:?\s*(\|\s*:?-{3,}:?\s*)*\|?", line.strip()))


def markdown_tables(text: str) -> list[list[list[str]]]:
    """Every pipe table of a Markdown text as rows of cell strings (header first).

    >>> markdown_tables("| a | b |\\n|---|---|\\n| 1 | 2 |\\n")
    [[['a', 'b'], ['1', '2']]]
    """
    lines = text.splitlines()
    tables, i = [], 0
    while i < len(lines):
        if lines[i].lstrip().startswith("|") and i + 1 < len(lines) and _is_rule(lines[i + 1]):
            rows = [_cells(lines[i])]
            i += 2
            while i < len(lines) and lines[i].lstrip().startswith("|"):
                rows.append(_cells(lines[i]))
                i += 1
            tables.append(rows)
        else:
            i += 1
    return tables


def table_html(rows: list[list[str]], css: str = "data") -> str:
    """One HTML table; the first row is the header; bad-status rows get class ``bad``."""
    if not rows:
        return ""
    head = rows[0]
    col = next((k for k, h in enumerate(head) if h.strip().lower() == "status"), None)
    out = [f'<table class="{css}"><thead><tr>']
    out += [f"<th>{_inline(h)}</th>" for h in head]
    out.append("</tr></thead><tbody>")
    for r in rows[1:]:
        bad = col is not None and col < len(r) and r[col].strip().lower() in BAD_STATUSES
        out.append('<tr class="bad">' if bad else "<tr>")
        out += [f"<td>{_inline(c)}</td>" for c in r]
        out.append("</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def markdown_html(text: str) -> str:
    """Headings, paragraphs and pipe tables of afstik's Markdown documents as HTML.

    Headings are shifted down one level (``#`` becomes ``<h2>``) so they sit
    under the page title.

    >>> markdown_html("# T\\n\\nSome `x`.\\n")
    '<h2>T</h2>\\n<p>Some <code>x</code>.</p>'
    """
    lines = text.splitlines()
    out: list[str] = []
    para: list[str] = []

    def flush() -> None:
        if para:
            out.append("<p>" + _inline(" ".join(para)) + "</p>")
            para.clear()

    i = 0
    while i < len(lines):
        line = lines[i]
        m = re.match(r"^(#{1,5})\s+(.*)$", line)
        if m:
            flush()
            level = min(6, len(m.group(1)) + 1)
            out.append(f"<h{level}>{_inline(m.group(2))}</h{level}>")
            i += 1
        elif line.lstrip().startswith("|") and i + 1 < len(lines) and _is_rule(lines[i + 1]):
            flush()
            rows = [_cells(line)]
            i += 2
            while i < len(lines) and lines[i].lstrip().startswith("|"):
                rows.append(_cells(lines[i]))
                i += 1
            out.append(table_html(rows, "md"))
        elif not line.strip():
            flush()
            i += 1
        else:
            para.append(line.strip())
            i += 1
    flush()
    return "\n".join(out)


def csv_html(text: str, max_rows: int = 500) -> str:
    """A CSV file as an HTML table (at most ``max_rows`` data rows, then a note)."""
    rows = list(csv.reader(io.StringIO(text)))
    rows = [r for r in rows if r]
    if not rows:
        return ""
    more = len(rows) - 1 - max_rows
    body = table_html(rows[: max_rows + 1], "csv")
    if more > 0:
        body += f'<p class="note">{more} more rows in the file.</p>'
    return body
