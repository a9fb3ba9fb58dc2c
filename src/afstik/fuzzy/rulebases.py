"""The paper's three rule bases (Tables 1-3), kept as data.

Each table is stored as printed, as label strings, and parsed into an array of
consequent indices (``VVL = 0 .. VVH = 6``). The parsed arrays are indexed in
ascending label order of each input, e.g. ``TABLE1.consequents[i_edot, i_e]``.

* Table 1 (AFSTIK, 49 rules): rows ``e_dot``, columns ``e``. With labels
  numbered -3..3, the consequent is ``3 + |i_e| - |i_edot|``.
* Table 2 (RRB-AFSTIK, 16 rules): inputs ``|e|`` and ``|e_dot|`` on
  ``[0, 0.1]``. Its printed header names ``|e|`` for the rows, which would
  contradict Table 1; afstik reads it as Table 1's quadrant, rows ``|e_dot|``
  (PL at the top), columns ``|e|``: consequent ``3 + j_e - j_edot``.
* Table 3 (RRBSI-AFSTIK, 7 rules): one input ``d = |e| - |e_dot|``; label k
  of ``d`` gives gain label k.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from afstik.fuzzy.membership import GAIN_LABELS, INPUT_LABELS, MAGNITUDE_LABELS

__all__ = ["RuleTable", "TABLE1", "TABLE2", "TABLE3", "RULE_TABLES"]


@dataclass(frozen=True)
class RuleTable:
    """A rule table as printed in the paper.

    ``inputs`` names the inputs in index order (rows first). ``row_labels``
    and ``col_labels`` give the printed order; ``cells`` the printed gain
    labels. For a single-input table ``row_labels`` is empty.
    """

    name: str
    title: str
    inputs: tuple[str, ...]
    row_labels: tuple[str, ...]
    col_labels: tuple[str, ...]
    cells: tuple[tuple[str, ...], ...]
    input_labels: tuple[tuple[str, ...], ...]

    @property
    def n_rules(self) -> int:
        return sum(len(r) for r in self.cells)

    @property
    def consequents(self) -> np.ndarray:
        """Consequent gain indices, indexed by ascending input labels."""
        idx = np.array([[GAIN_LABELS.index(c) for c in row] for row in self.cells])
        cols = [self.col_labels.index(lab) for lab in self.input_labels[-1]]
        if len(self.inputs) == 1:
            return idx[0, cols]
        rows = [self.row_labels.index(lab) for lab in self.input_labels[0]]
        return idx[np.ix_(rows, cols)]

    def to_markdown(self) -> str:
        """Render the table as printed, in Markdown."""
        if len(self.inputs) == 1:
            head = f"| {self.inputs[0]} | " + " | ".join(self.col_labels) + " |"
            sep = "|" + "---|" * (len(self.col_labels) + 1)
            body = "| (Kp, Kd) | " + " | ".join(self.cells[0]) + " |"
            return "\n".join([head, sep, body])
        corner = f"{self.inputs[0]} \\ {self.inputs[1]}"
        lines = [f"| {corner} | " + " | ".join(self.col_labels) + " |"]
        lines.append("|" + "---|" * (len(self.col_labels) + 1))
        for lab, row in zip(self.row_labels, self.cells, strict=True):
            lines.append(f"| {lab} | " + " | ".join(row) + " |")
        return "\n".join(lines)


def _rows(text: str) -> tuple[tuple[str, ...], ...]:
    return tuple(tuple(line.split()) for line in text.strip().splitlines())


_T1 = _rows(
    """
    M   L   VL  VVL VL  L   M
    H   M   L   VL  L   M   H
    VH  H   M   L   M   H   VH
    VVH VH  H   M   H   VH  VVH
    VH  H   M   L   M   H   VH
    H   M   L   VL  L   M   H
    M   L   VL  VVL VL  L   M
    """
)

_T2 = _rows(
    """
    VVL VL  L   M
    VL  L   M   H
    L   M   H   VH
    M   H   VH  VVH
    """
)

TABLE1 = RuleTable(
    name="afstik",
    title="Table 1: 49 rules on (e, e_dot), rows e_dot, columns e",
    inputs=("e_dot", "e"),
    row_labels=INPUT_LABELS,
    col_labels=INPUT_LABELS,
    cells=_T1,
    input_labels=(INPUT_LABELS, INPUT_LABELS),
)

TABLE2 = RuleTable(
    name="rrb-afstik",
    title="Table 2: 16 rules on (|e|, |e_dot|), rows |e_dot| (PL on top), columns |e|",
    inputs=("|e_dot|", "|e|"),
    row_labels=("PL", "PM", "PS", "Z"),
    col_labels=MAGNITUDE_LABELS,
    cells=_T2,
    input_labels=(MAGNITUDE_LABELS, MAGNITUDE_LABELS),
)

TABLE3 = RuleTable(
    name="rrbsi-afstik",
    title="Table 3: 7 rules on d = |e| - |e_dot|",
    inputs=("d",),
    row_labels=(),
    col_labels=INPUT_LABELS,
    cells=(GAIN_LABELS,),
    input_labels=(INPUT_LABELS,),
)

RULE_TABLES = {t.name: t for t in (TABLE1, TABLE2, TABLE3)}
