"""``afstik export RUN_DIR OUT`` through the command line's entry point."""

from rosbags.highlevel import AnyReader

from afstik.cli import main
from afstik.report.folder import read_run
from afstik.ros2 import TOPICS


def test_export_writes_the_bag(planar_run, tmp_path, capsys):
    out = tmp_path / "bag"
    assert main(["export", str(planar_run), str(out)]) == 0
    n = len(read_run(planar_run).t)
    assert f"{7 * n} messages on 7 topics written to {out}" in capsys.readouterr().out
    with AnyReader([out]) as r:
        assert {c.topic: c.msgtype for c in r.connections} == TOPICS
        assert r.message_count == 7 * n


def test_export_errors_are_one_line_and_exit_2(planar_run, tmp_path, capsys):
    (tmp_path / "taken").mkdir()
    for argv in (
        ["export", str(planar_run), str(tmp_path / "taken")],
        ["export", str(tmp_path / "nothing"), str(tmp_path / "new")],
    ):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("afstik: error: ") and err.count("\n") == 1, err
    assert not (tmp_path / "new").exists()
