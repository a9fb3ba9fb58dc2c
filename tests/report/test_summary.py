"""The report's headline metrics and its readable settings."""

import numpy as np

from afstik.report.folder import read_run
from afstik.report.summary import headline_html, headline_metrics, readable, settings_html
from afstik.sim.metrics import gain_metrics


def test_headline_metrics_are_the_errors_after_the_transient(planar_run):
    run = read_run(planar_run)
    rows = headline_metrics(run, transient=1.0)
    assert rows[0][:3] == ["axis", "unit", "IAE (unit·s)"] and [r[0] for r in rows[1:]] == [
        "x",
        "y",
    ]
    late = run.t >= 1.0
    for row, a in zip(rows[1:], ["x", "y"], strict=True):
        e = run.column(f"e_{a}")[late]
        assert row[1] == "m"
        assert float(row[3]) == float(f"{np.abs(e).max():.4g}")
        assert float(row[4]) == float(f"{np.sqrt(np.mean(e**2)):.4g}")
        assert float(row[2]) == float(f"{run.metrics['IAE'][a]:.4g}")
    assert rows[0][5:] == ["kp sd (1/s²)", "kp TV/s", "kd sd (1/s)", "kd TV/s"]
    g = gain_metrics(run.t, run.block(["kp_x", "kp_y"]), run.block(["kd_x", "kd_y"]), "xy", 1.0)
    assert float(rows[1][5]) == float(f"{g['kp_sd']['x']:.4g}")
    assert float(rows[2][8]) == float(f"{g['kd_tv_per_s']['y']:.4g}")
    # 1.5 s run: nothing after the 2 s transient (errors and gains)
    assert headline_html(run).count("—") == 12
    assert "shorter than the 2 s transient" in headline_html(run)


def test_settings_are_words_and_numbers_not_json():
    m = {
        "robot": "panda",
        "joint_limits": {"handling": "enforce", "clamps": 0, "by_kind": {"lower": 0}, "first": []},
        "IAE": {"x": 1.0},
        "settings": {
            "joint_names": ["j1", "j2"],
            "q0": [0.0, -0.785398],
            "joint_limits": "enforce",
            "R_ref": [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]],
        },
    }
    text = settings_html(m)
    assert text.startswith('<details class="settings">') and "<details open" not in text
    assert "{" not in text and '"' not in text.split(">", 1)[1].replace('class="settings"', "")
    assert "handling enforce · clamps 0 · by_kind (lower 0) · first none" in text
    assert "j1 0, j2 -0.7854" in text and "IAE" not in text
    assert "rotation of 180.00° about (1.000, 0.000, 0.000)" in text
    assert readable([[1, 2], [3, 4]]) == "[1, 2; 3, 4]"
