"""One reader per kind of file afstik reads back, and one writer per folder.

Every reader checks a file's structure before anything uses it and raises
[`InputError`][afstik.errors.InputError] naming the file and, where known, the
line and column; the CLI prints that one line and exits with 2.

============================== =====================================================
file                           reader
============================== =====================================================
any text file                  [`read_text`][afstik.files.text.read_text]
a numeric CSV table            [`read_numeric_csv`][afstik.files.table.read_numeric_csv]
a JSON document                [`read_json`][afstik.files.jsondoc.read_json]
a run folder                   [`read_run_folder`][afstik.files.run.read_run_folder]
                               (``timeseries.csv``, ``metrics.json``)
a tuning study's files         [`afstik.files.study`][afstik.files.study]
                               (``heldout.csv.gz``, ``curves.csv.gz``,
                               ``settings.json`` of ``study/tuning/ROBOT``)
a batch's ``runs.csv``         [`read_runs_csv`][afstik.files.batch.read_runs_csv]
                               (as ``afstik report`` shows it)
a tune folder's results       [`afstik.files.tune`][afstik.files.tune]
                               (``tuning.json``, ``heldout.csv``)
a tune folder's ``state``      [`load_state`][afstik.tuning.optimizer.load_state] and
                               ``settings.json`` through
                               [`read_json`][afstik.files.jsondoc.read_json]
============================== =====================================================

The readers that already validated where they stand (experiment and run
configs in [`afstik.spec.config`][afstik.spec.config], supervisor specs in
[`afstik.fuzzy.formats`][afstik.fuzzy.formats], waypoint CSVs in
[`afstik.paths.spatial`][afstik.paths.spatial], batch chunks in
[`afstik.distributed.store`][afstik.distributed.store]) stay there; ``tools/fuzz_readers.py``
damages files of every kind and checks that each reader refuses them with one line.

[`FolderLock`][afstik.files.lock.FolderLock] is the one-writer-per-folder lock that every
command writing a folder takes.
"""

from afstik.files.jsondoc import read_json
from afstik.files.lock import LOCK_NAME, FolderLock, hold_folder, release_folders
from afstik.files.run import RunFiles, read_run_folder, timeseries_header
from afstik.files.table import Table, read_numeric_csv
from afstik.files.text import read_text

__all__ = [
    "read_text",
    "read_numeric_csv",
    "Table",
    "read_json",
    "read_run_folder",
    "RunFiles",
    "timeseries_header",
    "FolderLock",
    "hold_folder",
    "release_folders",
    "LOCK_NAME",
]
