"""Through the real CLI: a damaged run folder is one line on stderr and exit 2, nothing written.

``afstik export``, ``report`` and ``animate`` read a run folder through
[`read_run_folder`][afstik.files.run.read_run_folder]; a ``timeseries.csv`` cut short or with a
cell that is not a number used to end in a numpy traceback. A few subprocess cases (the real
entry point, as a user runs it); the many damaged files are in test_fuzz_readers.py.
"""

import shutil
from pathlib import Path

import pytest
from cli_process import start
from repo_tools import load_tool

from afstik.cli import main
from afstik.errors import InputError
from afstik.files.run import read_run_folder

checksums = load_tool("fuzz_readers").checksums


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "r"
    assert main(["run", "--robot", "planar2", "--method", "cik", "--duration", "0.2",
                 "--out", str(out)]) == 0  # fmt: skip
    return out


def _cut(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    csv = dst / "timeseries.csv"
    csv.write_bytes(csv.read_bytes()[:200])  # cut inside the second row
    return dst


def _abc(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    csv = dst / "timeseries.csv"
    lines = csv.read_text().splitlines(keepends=True)
    cells = lines[3].split(",")
    cells[1] = "abc"
    lines[3] = ",".join(cells)
    csv.write_text("".join(lines))
    return dst


def _cli(*args):
    p = start(list(args))
    p.stdout_text, p.stderr_text = p.communicate(timeout=600)
    return p


@pytest.mark.parametrize("damage, match", [(_cut, "does not end in a newline"),
                                           (_abc, r"line 4, column q1: got 'abc'")])  # fmt: skip
def test_export_report_animate_refuse_a_damaged_run(run_dir, tmp_path, damage, match):
    bad = damage(run_dir, tmp_path / "bad")
    before = checksums(tmp_path)
    for args, made in (
        (["export", str(bad), str(tmp_path / "bag")], tmp_path / "bag"),
        (["report", str(bad)], bad / "report.html"),
        (["animate", str(bad), str(tmp_path / "a.gif")], tmp_path / "a.gif"),
    ):
        p = _cli(*args)
        err = p.stderr_text
        assert p.returncode == 2, (args, err)
        assert err.count("\n") == 1 and err.startswith("afstik: error: ")
        assert "Traceback" not in err and p.stdout_text == ""
        assert str(bad / "timeseries.csv") in err
        assert not made.exists()
    import re

    assert re.search(match, err)
    assert checksums(tmp_path) == before  # nothing written, nothing changed


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda d: (d / "metrics.json").write_text("{}\n"), "key robot: got 'missing'"),
        (lambda d: (d / "metrics.json").write_text('{"axes": ["x"],'), r"line 1: got 'not JSON"),
        (lambda d: (d / "timeseries.csv").write_bytes(b"\xff\xfe"), "not UTF-8"),
        (lambda d: (d / "timeseries.csv").write_text(""), "an empty file"),
        (lambda d: (d / "timeseries.csv").write_text("t,q1\n0,1\n"), r"column 3: got '\(no"),
    ],
)
def test_the_run_reader_names_what_is_wrong(run_dir, tmp_path, edit, match):
    bad = tmp_path / "bad"
    shutil.copytree(run_dir, bad)
    edit(bad)
    with pytest.raises(InputError, match=match) as info:
        read_run_folder(bad)
    assert "\n" not in str(info.value)


def test_a_whole_run_reads_back_as_written(run_dir):
    run = read_run_folder(run_dir)
    assert run.data.shape == (run.metrics["samples"], len(run.header))
    assert run.header[:3] == ["t", "q1", "q2"]


def test_an_export_into_a_bag_being_written_is_refused(run_dir, tmp_path, capsys):
    from afstik.files.lock import LOCK_NAME, FolderLock

    out = tmp_path / "bag"
    holder = FolderLock(tmp_path / f".bag{LOCK_NAME}", "OUT", str(out)).acquire()
    try:
        assert main(["export", str(run_dir), str(out)]) == 2
    finally:
        holder.release()
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "writes it now" in err and not out.exists()
    assert main(["export", str(run_dir), str(out)]) == 0
    assert (out / "bag.mcap").is_file() and sorted(p.name for p in tmp_path.iterdir()) == ["bag"]
