"""The readers of a tune folder's results (``afstik tune --out DIR``).

* ``heldout.csv``: the columns of
  ``afstik.tuning.report.HELDOUT_COLUMNS`` (labels, a status, metrics that
  are numbers, ``nan``/``inf`` allowed as a diverged run writes them), one row per set,
  scenario, method and tuned;
* ``tuning.json``: ``settings`` (the tune's settings: ``robot`` and ``seed`` required, the
  others of the types afstik writes, no unknown key) and, where present (afstik
  writes both; a reader needing one names it missing), ``best`` (each tuned arm's
  parameters, an object) and ``methods`` (per arm, its ``evaluations``, objects with a
  whole ``index`` numbered 0, 1, 2, ... and a finite ``objective``, and their ``count``).

The tools that read tune folders back (``tools/tuning_stats.py``, ``tuning_tables.py``,
``tuning_adaptation.py``) read them through these; damage is refused with one line of
[`InputError`][afstik.errors.InputError] naming the file, line or key.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

from afstik.errors import InputError
from afstik.files.jsondoc import Keys, count, mapping, number, read_json, text
from afstik.files.study import (
    HELDOUT_COLUMNS,
    SETTINGS_ALLOWED,
    SETTINGS_OPTIONAL,
    a_number,
    csv_rows,
    label,
    one_of,
)
from afstik.files.table import where
from afstik.files.text import read_text

__all__ = ["read_tune_heldout", "read_tuning_json"]

_STATUSES = ("ok", "degraded", "diverged", "unreachable", "refused", "error", "interrupted")


def read_tune_heldout(path: str | os.PathLike) -> list[dict[str, str]]:
    """The rows (dicts of the file's strings) of a tune folder's ``heldout.csv``, checked."""
    what = "a tune folder's heldout.csv"
    columns: dict[str, Callable[[str], bool]] = {
        "set": label, "scenario": label, "method": label,
        "tuned": one_of("yes", "no", "frozen"), "status": one_of(*_STATUSES),
        **{m: a_number for m in HELDOUT_COLUMNS[6:]},
    }  # fmt: skip
    allowed = {"tuned": "yes, no or frozen", "status": ", ".join(_STATUSES)}
    rows = csv_rows(read_text(path, what), path, what, columns, allowed=allowed)
    seen: set[tuple[str, ...]] = set()
    for n, r in enumerate(rows, start=2):
        key = tuple(r[c] for c in HELDOUT_COLUMNS[1:5])
        if key in seen:
            raise InputError(where(path, n), ",".join(key), "one row per set, scenario, "
                             "method and tuned (a line repeated?)")  # fmt: skip
        seen.add(key)
    return rows


_TUNE_SETTINGS = Keys(
    required={"robot": text, "seed": count},
    optional={"metric": lambda v: v in HELDOUT_COLUMNS[6:], "budget": count, "objective": text,
              **SETTINGS_OPTIONAL},
    allowed=SETTINGS_ALLOWED,
)  # fmt: skip
_EVALUATION = Keys(required={"index": count, "objective": number}, extra=r".")
_METHOD = Keys(required={"evaluations": lambda v: isinstance(v, list)}, optional={"count": count})
_DOC = Keys(required={"settings": mapping}, optional={"best": mapping, "methods": mapping})


def read_tuning_json(path: str | os.PathLike, need: tuple[str, ...] = ()) -> dict[str, Any]:
    """A tune folder's ``tuning.json`` (module docstring), its shape checked; ``need``:
    the keys of ``best`` and ``methods`` the caller uses, refused when missing."""
    what = "a tune folder's tuning.json"
    doc = _DOC.check(read_json(path, what), path, what)
    for key in need:
        if key not in doc:
            raise InputError(f"{path}: key {key}", "missing", "a key afstik tune writes")
    _TUNE_SETTINGS.check(doc["settings"], f"{path}: key settings", "a tune's settings")
    for arm, params in doc.get("best", {}).items():
        if not isinstance(params, dict):
            raise InputError(f"{path}: key best.{arm}", params, "an object of parameters")
    for arm, m in doc.get("methods", {}).items():
        at = f"{path}: key methods.{arm}"
        _METHOD.check(m, at, "an arm's evaluations")
        for i, e in enumerate(m["evaluations"]):
            _EVALUATION.check(e, f"{at}.evaluations[{i}]", "an evaluation")
            if e["index"] != i:
                raise InputError(f"{at}.evaluations[{i}]: key index", e["index"],
                                 f"{i}: the evaluations in order from 0")  # fmt: skip
        if m.get("count", len(m["evaluations"])) != len(m["evaluations"]):
            raise InputError(f"{at}: key count", m["count"],
                             f"{len(m['evaluations'])}, the number of evaluations")  # fmt: skip
    return doc
