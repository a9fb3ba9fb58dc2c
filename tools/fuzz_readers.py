"""Damage every kind of file afstik reads back and count how each reader ends.

    python tools/fuzz_readers.py --cases 10000            # ~ a few minutes on 2 cores
    python tools/fuzz_readers.py --cases 200 --reader timeseries.csv

For each reader it builds a valid file once (with afstik itself: a short run, a
quick tune, a small batch, the built-in supervisor in its three formats, a tuning
study's files collected from the tune by ``tools/tuning_stats.py``, ...), then
tries ``--cases`` damaged copies spread over the readers: truncation at a random
byte, a dropped or repeated column or line, a cell replaced by text, NaN, inf or a
huge number, a wrong type in a JSON/TOML value, a missing or extra key, an empty
file, random bytes, and a valid file of another kind (for a gzip file: truncation,
random or flipped bytes of the gzip data, or the CSV damages inside it). Each case ends in one of

* ``InputError``: refused with one line (what afstik promises);
* ``recovered``: a documented recovery (a damaged chunk of a study is dropped
  and computed again);
* ``still valid``: the damage left a file the reader accepts as whole (e.g. a
  number replaced by another number) and reads without error;
* ``other``: any other exception, a bug; the first few are printed.

The table is Markdown (for ``docs/robustness.md``); the exit code is 1 when a
case ended in ``other``. ``tests/files/test_fuzz_readers.py`` runs the same
cases, fewer, under hypothesis.
"""

from __future__ import annotations

import argparse
import contextlib
import gzip
import io
import json
import math
import random
import re
import shutil
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

from afstik.errors import InputError

TRACE = False
OUTCOMES = ("InputError", "recovered", "still valid", "other")
MUTATIONS = (
    "truncate",
    "drop column",
    "repeat column",
    "drop line",
    "repeat line",
    "cell text",
    "cell nan",
    "cell inf",
    "cell huge",
    "wrong type",
    "missing key",
    "extra key",
    "empty",
    "random bytes",
    "flip bytes",
    "other kind",
)
_NUMBER = re.compile(rb"(?<![A-Za-z_0-9.])-?\d+(\.\d+)?([eE][-+]?\d+)?")
_REPLACE = {
    "cell text": b"abc",
    "cell nan": b"nan",
    "cell inf": b"inf",
    "cell huge": b"1e999",
}
_JSON_REPLACE: dict[str, object] = {
    "cell text": "abc",
    "cell nan": math.nan,
    "cell inf": math.inf,
    "cell huge": 10**400,
}
_WRONG = ('"abc"', "[1, 2]", "true", "{}", "-1", "1.5", "null")


#: The readers, in the table's order.
NAMES = (
    "timeseries.csv",
    "metrics.json",
    "run.toml",
    "supervisor .toml",
    "supervisor .fll",
    "supervisor .fis",
    "waypoints .csv",
    "tune best_cik.toml",
    "tune state/settings.json",
    "tune state/cik.pkl",
    "batch chunk",
    "batch summary.json",
    "batch runs.csv",
    "tune tuning.json",
    "tune heldout.csv",
    "study heldout.csv.gz",
    "study curves.csv.gz",
    "study settings.json",
    "experiment .json",
    "bag .mcap",
    "bag metadata.yaml",
)


class Reader(NamedTuple):
    """One kind of file: where its valid copy is, its format, and the afstik call that reads it.

    ``read(folder)`` reads the copy in ``folder`` (a copy of the valid fixture's folder with
    ``file`` damaged) and returns ``"recovered"`` for a documented recovery, else None.
    """

    name: str
    folder: Path
    file: str
    fmt: str  # csv, csv.gz, json, toml, lines, binary
    read: Callable[[Path], str | None]


# -- the valid fixtures, made with afstik itself -----------------------------------


def build(root: Path) -> list[Reader]:
    """Write one valid file of every kind under ``root``; their readers."""
    from afstik.cli import main

    def quiet(argv):
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            code = main(argv)
        if code != 0:
            raise RuntimeError(f"afstik {' '.join(argv)} exited {code}")

    run = root / "run"
    quiet(["run", "--robot", "planar2", "--method", "cik", "--duration", "0.05", "--out", str(run)])
    tune = root / "tune"
    quiet(["tune", "--quick", "--method", "cik", "--budget", "10", "--out", str(tune)])
    batch = root / "batch"
    quiet(["batch", "--set", "duration=0.2", "--grid", "method=cik;rrbsi-afstik", "--runs", "1",
           "--out", str(batch)])  # fmt: skip

    from afstik.fuzzy import formats

    sup = root / "supervisor"
    sup.mkdir()
    spec = next(iter(formats.PAPER_SPECS.values()))
    for fmt in ("toml", "fll", "fis"):
        (sup / f"spec.{fmt}").write_text(formats.dumps(spec, fmt))
    wp = root / "waypoints"
    wp.mkdir()
    (wp / "path.csv").write_text("t,x,y,z\n0,0.4,0,0.5\n1,0.45,0.05,0.5\n2,0.4,0.1,0.55\n")
    study = root / "study" / "planar2"
    _tuning_stats().collect([tune], study)  # a tuning study's files, of one seed
    conf = root / "experiment"
    conf.mkdir()
    (conf / "sweep.json").write_text('{"robot": "planar2", "method": "cik", "duration": 0.2}\n')
    quiet(["export", str(run), str(root / "bag")])  # a rosbag2 (MCAP) folder
    return readers(run, tune, batch, sup, wp, study, conf, root / "bag")


def _tuning_stats():
    """The sibling tool ``tools/tuning_stats.py`` (the study files' writer and reader)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import tuning_stats

    return tuning_stats


def readers(  # noqa: PLR0913 - one folder per kind of fixture
    run: Path, tune: Path, batch: Path, sup: Path, wp: Path, study: Path, conf: Path, bag: Path
) -> list[Reader]:
    """The readers of the fixtures in those folders."""
    from afstik.report.folder import read_folder, read_run

    def run_folder(d: Path) -> None:
        read_run(d)  # as afstik report, animate and export do

    def config(name: str) -> Callable[[Path], None]:
        def read(d: Path) -> None:
            from afstik.spec.config import load_config

            load_config(d / name)  # as afstik run --config does

        return read

    def supervisor(name: str) -> Callable[[Path], None]:
        def read(d: Path) -> None:
            from afstik.fuzzy import formats

            formats.load(d / name)

        return read

    def waypoints(d: Path) -> None:
        from afstik.paths.spatial import Waypoints

        Waypoints.from_csv(d / "path.csv")

    def tune_settings(d: Path) -> None:
        from afstik.tuning import optimizer as opt
        from afstik.tuning.spec import read_tune_spec

        spec = read_tune_spec(tune / "tune.toml")
        opt._check_resume(d, spec, opt._settings(spec))  # as a resume does

    def tune_state(d: Path) -> None:
        from afstik.tuning.optimizer import load_state

        load_state(d / "state", "cik")

    keys = json.loads((batch / "chunks" / "manifest.json").read_text())["keys"]
    chunk_name = sorted(p.name for p in (batch / "chunks").glob("chunk-*"))[0]

    def chunk(d: Path) -> str | None:
        from afstik.distributed.store import ChunkStore

        store = ChunkStore(d, "batch", keys)  # as a resumed study opens its chunks
        if 0 not in store.done():
            return "recovered"  # dropped: the study computes it again
        store.read(0)
        return None

    def summary(d: Path) -> None:
        read_folder(d)  # as afstik report does

    stats = _tuning_stats()

    def batch_tables(d: Path) -> None:
        from afstik.report.page import _tables

        _tables(read_folder(d))  # the CSV tables afstik report shows

    def tune_results(d: Path) -> None:
        with tempfile.TemporaryDirectory() as out:  # as tuning_stats collect does
            stats.collect([d], Path(out) / "study")

    def bag_target(d: Path) -> None:
        from afstik.ros2 import read_topic

        read_topic(d, "/target_pose")  # as afstik run --bag does

    def study_tables(d: Path) -> None:
        stats.load(d)  # as tuning_stats write and check do (settings.json, heldout.csv.gz)
        stats.curves(d)

    found = [
        Reader("timeseries.csv", run, "timeseries.csv", "csv", run_folder),
        Reader("metrics.json", run, "metrics.json", "json", run_folder),
        Reader("run.toml", run, "run.toml", "toml", config("run.toml")),
        Reader("supervisor .toml", sup, "spec.toml", "toml", supervisor("spec.toml")),
        Reader("supervisor .fll", sup, "spec.fll", "lines", supervisor("spec.fll")),
        Reader("supervisor .fis", sup, "spec.fis", "lines", supervisor("spec.fis")),
        Reader("waypoints .csv", wp, "path.csv", "csv", waypoints),
        Reader("tune best_cik.toml", tune, "best_cik.toml", "toml", config("best_cik.toml")),
        Reader("tune state/settings.json", tune, "state/settings.json", "json", tune_settings),
        Reader("tune state/cik.pkl", tune, "state/cik.pkl", "binary", tune_state),
        Reader("batch chunk", batch, f"chunks/{chunk_name}", "json", chunk),
        Reader("batch summary.json", batch, "summary.json", "json", summary),
        Reader("batch runs.csv", batch, "runs.csv", "csv", batch_tables),
        Reader("tune tuning.json", tune, "tuning.json", "json", tune_results),
        Reader("tune heldout.csv", tune, "heldout.csv", "csv", tune_results),
        Reader("study heldout.csv.gz", study, "heldout.csv.gz", "csv.gz", study_tables),
        Reader("study curves.csv.gz", study, "curves.csv.gz", "csv.gz", study_tables),
        Reader("study settings.json", study, "settings.json", "json", study_tables),
        Reader("experiment .json", conf, "sweep.json", "json", config("sweep.json")),
        Reader("bag .mcap", bag, "bag.mcap", "binary", bag_target),
        Reader("bag metadata.yaml", bag, "metadata.yaml", "lines", bag_target),
    ]
    assert tuple(x.name for x in found) == NAMES
    return found


# -- damage ------------------------------------------------------------------------


def applicable(fmt: str) -> tuple[str, ...]:
    """The mutations that mean something for files of format ``fmt``."""
    common = ("truncate", "empty", "random bytes", "flip bytes", "other kind")
    cells = ("cell text", "cell nan", "cell inf", "cell huge")
    if fmt in ("csv", "csv.gz"):
        return (*common, "drop column", "repeat column", "drop line", "repeat line", *cells)
    if fmt == "json":
        return (*common, *cells, "wrong type", "missing key", "extra key")
    if fmt in ("toml", "lines"):
        return (*common, *cells, "wrong type", "missing key", "extra key", "repeat line")
    return common


def damage(data: bytes, fmt: str, mutation: str, r: random.Random, other: bytes) -> bytes:
    """``data`` (a valid file of format ``fmt``) damaged by ``mutation``."""
    if fmt == "csv.gz":  # the gzip bytes themselves, or the CSV inside compressed again
        if mutation in ("empty", "random bytes", "flip bytes", "other kind") or (
            mutation == "truncate" and r.random() < 0.5
        ):
            return damage(data, "binary", mutation, r, other)
        text = damage(gzip.decompress(data), "csv", mutation, r, other)
        return gzip.compress(text, mtime=0)
    if mutation == "truncate":
        return data[: r.randrange(len(data))]
    if mutation == "empty":
        return b""
    if mutation == "random bytes":
        return bytes(r.randrange(256) for _ in range(r.randrange(1, 200)))
    if mutation == "flip bytes":
        b = bytearray(data)
        for _ in range(r.randrange(1, 4)):
            b[r.randrange(len(b))] = r.randrange(256)
        return bytes(b)
    if mutation == "other kind":
        return other
    if fmt == "json":
        return _damage_json(data, mutation, r)
    lines = data.split(b"\n")
    body = [i for i, line in enumerate(lines) if line.strip()]
    if fmt == "csv" and mutation in ("drop column", "repeat column"):
        width = lines[0].count(b",") + 1
        c = r.randrange(width)
        out = []
        for line in lines:
            cells = line.split(b",") if line else []
            if len(cells) > c:
                if mutation == "drop column":
                    del cells[c]
                else:
                    cells.insert(c, cells[c])
            out.append(b",".join(cells))
        return b"\n".join(out)
    if mutation in ("drop line", "missing key"):
        del lines[r.choice(body)]
        return b"\n".join(lines)
    if mutation == "repeat line":
        i = r.choice(body)
        lines.insert(i, lines[i])
        return b"\n".join(lines)
    if mutation == "extra key":
        line = b"zzz = 1" if fmt == "toml" else b"Zzz: 1"
        lines.insert(r.choice(body), line)
        return b"\n".join(lines)
    if mutation in _REPLACE or mutation == "wrong type":
        found = list(_NUMBER.finditer(data))
        if mutation == "wrong type" and fmt == "toml":
            found = list(re.finditer(rb"(?<== ).+$", data, re.M))
        if not found:
            return data + b"abc"
        m = r.choice(found)
        new = _REPLACE.get(mutation) or r.choice(_WRONG).encode()
        return data[: m.start()] + new + data[m.end() :]
    raise ValueError(f"{mutation} does not apply to {fmt}")


def _damage_json(data: bytes, mutation: str, r: random.Random) -> bytes:
    doc = json.loads(data)
    spots: list[tuple[object, object]] = []  # (container, key) of every value

    def walk(x):
        if isinstance(x, dict):
            for k, v in x.items():
                spots.append((x, k))
                walk(v)
        elif isinstance(x, list):
            for i, v in enumerate(x):
                spots.append((x, i))
                walk(v)

    walk(doc)
    dicts = [doc] + [c[k] for c, k in spots if isinstance(c[k], dict)]  # type: ignore[index]
    if mutation == "extra key":
        r.choice(dicts)[f"zzz{r.randrange(100)}"] = 1
    elif not spots:
        return data + b"x"
    elif mutation == "missing key":
        keyed = [(c, k) for c, k in spots if isinstance(c, dict)] or spots
        c, k = r.choice(keyed)
        del c[k]  # type: ignore[attr-defined]
    else:
        c, k = r.choice(spots)
        if mutation == "wrong type":
            c[k] = json.loads(r.choice(_WRONG))  # type: ignore[index]
        else:
            c[k] = _JSON_REPLACE[mutation]  # type: ignore[index]
    return json.dumps(doc, indent=2).encode() + b"\n"


# -- one case ----------------------------------------------------------------------


def checksums(folder: Path) -> dict[str, str]:
    """SHA-256 of every file under ``folder``, by relative path."""
    import hashlib

    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def run_case(reader: Reader, mutation: str, r: random.Random, others: list[Reader], work: Path):
    """Damage a copy of ``reader``'s fixture and read it: ``(outcome, detail)``."""
    case = Path(tempfile.mkdtemp(dir=work))
    try:
        copy = case / reader.folder.name
        shutil.copytree(reader.folder, copy)
        target = copy / reader.file
        other = r.choice([o for o in others if o.name != reader.name])
        new = damage(
            target.read_bytes(), reader.fmt, mutation, r, (other.folder / other.file).read_bytes()
        )
        target.write_bytes(new)
        before = checksums(copy)
        unraisable: list[str] = []  # e.g. an error in a destructor, printed by Python
        hook = sys.unraisablehook
        sys.unraisablehook = lambda u: unraisable.append(repr(u.exc_value))
        printed = io.StringIO()  # what the reader printed itself (CPython's PyErr_Print, ...)
        try:
            with contextlib.redirect_stderr(printed):
                outcome = _read(reader, copy, before)
        finally:
            sys.unraisablehook = hook
        if unraisable or printed.getvalue().strip():
            extra = unraisable[0] if unraisable else printed.getvalue().strip()
            return "other", f"{outcome[0]}, but a line was printed besides: {extra}"
        return outcome
    finally:
        shutil.rmtree(case, ignore_errors=True)


def _read(reader: Reader, copy: Path, before: dict[str, str]) -> tuple[str, str]:
    try:
        got = reader.read(copy)
    except InputError as exc:
        text = str(exc)
        if "\n" in text:
            return "other", f"a message of several lines: {text!r}"
        if checksums(copy) != before:
            return "other", f"refused, but the folder changed: {text}"
        return "InputError", text
    except Exception as exc:  # noqa: BLE001 - the point: anything else is a bug
        import traceback

        if TRACE:
            return "other", traceback.format_exc()
        return "other", "".join(traceback.format_exception_only(type(exc), exc)).strip()
    return ("recovered", "") if got == "recovered" else ("still valid", "")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=2000, help="cases in all (default 2000)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--reader", action="append", help="only this reader (repeatable)")
    ap.add_argument("--still-valid", action="store_true", help="those cases by mutation")
    ap.add_argument("--traceback", action="store_true", help="print a bug's whole traceback")
    a = ap.parse_args(argv)
    global TRACE
    TRACE = a.traceback
    r = random.Random(a.seed)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="afstik-fuzz-") as tmp:
        root = Path(tmp)
        all_readers = build(root / "valid")
        chosen = [x for x in all_readers if not a.reader or x.name in a.reader]
        work = root / "cases"
        work.mkdir()
        counts = {x.name: Counter() for x in chosen}
        valid: Counter = Counter()
        bugs: list[str] = []
        for i in range(a.cases):
            reader = chosen[i % len(chosen)]
            mutation = r.choice(applicable(reader.fmt))
            outcome, detail = run_case(reader, mutation, r, all_readers, work)
            counts[reader.name][outcome] += 1
            if outcome == "still valid":
                valid[(reader.name, mutation)] += 1
            if outcome == "other" and len(bugs) < 20:
                bugs.append(f"{reader.name} / {mutation}: {detail}")
    elapsed = time.perf_counter() - t0
    print(f"`python tools/fuzz_readers.py --cases {a.cases} --seed {a.seed}`: "
          f"{a.cases} cases in {elapsed:.0f} s\n")  # fmt: skip
    print("| reader | cases | " + " | ".join(OUTCOMES) + " |")
    print("|---|" + "---:|" * (len(OUTCOMES) + 1))
    for name, c in counts.items():
        print(f"| {name} | {sum(c.values())} | " + " | ".join(str(c[o]) for o in OUTCOMES) + " |")
    if a.still_valid:
        print("\n| reader | mutation | still valid |\n|---|---|---:|")
        for (name, mutation), n in sorted(valid.items()):
            print(f"| {name} | {mutation} | {n} |")
    for b in bugs:
        print(f"\nBUG {b}", file=sys.stderr)
    return 1 if bugs else 0


if __name__ == "__main__":
    sys.exit(main())
