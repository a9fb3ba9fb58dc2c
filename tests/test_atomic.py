"""Atomic output: a failed or interrupted write leaves the old file and no temp file."""

import os
import stat

import numpy as np
import pytest

from afstik.io import (
    atomic_path,
    is_temp_file,
    remove_stale_temp_files,
    write_bytes,
    write_csv,
    write_json,
    write_text,
)


def test_interrupted_write_keeps_the_old_file(tmp_path):
    f = tmp_path / "summary.json"
    write_json(f, {"a": 1})
    for exc in (RuntimeError, KeyboardInterrupt):
        with pytest.raises(exc), atomic_path(f) as tmp:
            tmp.write_text('{"a": 2, "half')
            raise exc
        assert f.read_text() == '{\n  "a": 1\n}\n'
    assert os.listdir(tmp_path) == ["summary.json"]


def test_writers_round_trip_and_leave_no_temp(tmp_path):
    write_text(tmp_path / "a.md", "# x\n")
    write_bytes(tmp_path / "b.bin", b"\x00\x01")
    write_json(tmp_path / "c.json", {"x": float("nan"), "y": np.float64(2.0), "z": np.arange(2)})
    write_csv(tmp_path / "d.csv", ["t", "x"], np.array([[0.0, 1.0], [1.0, 2.0]]))
    assert sorted(os.listdir(tmp_path)) == ["a.md", "b.bin", "c.json", "d.csv"]
    assert (tmp_path / "c.json").read_text().replace(" ", "").replace("\n", "") == (
        '{"x":null,"y":2.0,"z":[0,1]}'
    )


def test_final_files_follow_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        import importlib

        import afstik.io

        importlib.reload(afstik.io)
        afstik.io.write_text(tmp_path / "f.txt", "x")
    finally:
        os.umask(old)
    mode = stat.S_IMODE((tmp_path / "f.txt").stat().st_mode)
    assert mode == 0o644


def test_stale_temp_files_are_recognised_and_removed(tmp_path):
    (tmp_path / "sub").mkdir()
    stale = [tmp_path / ".summary.json.abc123.tmp", tmp_path / "sub" / ".fig.png.x1.tmp.png"]
    keep = [tmp_path / "summary.json", tmp_path / ".hidden", tmp_path / "sub" / "x.tmp"]
    for p in stale + keep:
        p.write_text("x")
    assert all(is_temp_file(p) for p in stale)
    assert not any(is_temp_file(p) for p in keep)
    assert sorted(remove_stale_temp_files(tmp_path)) == sorted(stale)
    assert all(p.exists() for p in keep) and not any(p.exists() for p in stale)
