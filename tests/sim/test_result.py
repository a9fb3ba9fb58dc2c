import numpy as np
import pytest

from afstik.controllers import make_controller
from afstik.kinematics import planar2
from afstik.paths.planar import FigureEight
from afstik.sim.simulator import simulate


@pytest.fixture(scope="module")
def res():
    return simulate(
        make_controller("rrbsi-afstik", planar2()), FigureEight(), [0, 0.9 * np.pi], duration=0.3
    )


def test_metrics_and_summary(res):
    m = res.metrics()
    assert set(m["IAE"]) == {"x", "y"}
    s = res.summary()
    assert s["status"] == "ok" and s["samples"] == 301 and s["axes"] == ["x", "y"]


@pytest.mark.parametrize("kind", ["errors", "path", "kp", "kd", "desired"])
def test_plot_kinds(res, kind, tmp_path):
    from afstik.plots.paper import save_figure

    fig = res.plot(kind)
    assert fig.axes
    p = save_figure(fig, tmp_path / f"{kind}.png")
    assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_rejects_unknown_kind(res):
    with pytest.raises(ValueError, match="kind"):
        res.plot("bode")


def test_save_round_trip(res, tmp_path):
    csv_path, _ = res.save(tmp_path)
    data = np.loadtxt(csv_path, delimiter=",", skiprows=1)
    assert data.shape == (301, 15)
    assert np.allclose(data[:, 0], res.t) and np.allclose(data[:, 7], res.e[:, 0], atol=1e-9)
