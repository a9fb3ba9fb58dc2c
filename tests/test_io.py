import json

import numpy as np
import pytest

from afstik.io import atomic_path, write_csv, write_json, write_text


def test_write_json_replaces_nan_with_null(tmp_path):
    p = write_json(tmp_path / "a" / "m.json", {"x": np.float64(np.nan), "y": np.arange(2)})
    assert json.loads(p.read_text()) == {"x": None, "y": [0, 1]}


def test_failed_write_leaves_old_file_and_no_temp(tmp_path):
    target = tmp_path / "t.txt"
    write_text(target, "old")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("killed")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["t.txt"]


def test_write_csv(tmp_path):
    p = write_csv(tmp_path / "c.csv", ["a", "b"], np.array([[1.0, 2.0], [3.0, 4.5]]))
    assert p.read_text().splitlines() == ["a,b", "1,2", "3,4.5"]
