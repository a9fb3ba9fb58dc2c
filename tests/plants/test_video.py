"""Videos: a real offscreen render and MP4 encode, and the one-line error without OpenGL."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("imageio_ffmpeg")

from afstik import make_controller, planar2  # noqa: E402
from afstik.errors import InputError  # noqa: E402
from afstik.paths.planar import FigureEight  # noqa: E402
from afstik.plants.mujoco import MujocoPlant  # noqa: E402
from afstik.plants.video import VideoError, gl_backends, render_frame, render_video  # noqa: E402
from afstik.sim.simulator import simulate  # noqa: E402


@pytest.fixture(scope="module")
def run():
    arm = planar2()
    plant = MujocoPlant(arm)
    res = simulate(
        make_controller("cik", arm), FigureEight(), [0.0, 0.9 * np.pi], duration=0.4, plant=plant
    )
    return plant, res


def test_mp4_has_one_frame_per_thirtieth_of_a_second(run, tmp_path):
    import imageio_ffmpeg

    plant, res = run
    out = render_video(plant, res, tmp_path / "run.mp4", width=160, height=128)
    meta = next(imageio_ffmpeg.read_frames(str(out)))
    assert meta["size"] == (160, 128) and meta["fps"] == pytest.approx(30.0)
    frames = sum(1 for _ in imageio_ffmpeg.read_frames(str(out))) - 1
    assert frames == 13  # t = 0, 1/30, ..., 0.4 s
    assert [p.name for p in tmp_path.iterdir()] == ["run.mp4"]  # no temporary left


def test_png_frame_shows_the_arm(run, tmp_path):
    import matplotlib.image as mpimg

    plant, res = run
    png = render_frame(plant, res, tmp_path / "frame.png", width=64, height=48)
    img = mpimg.imread(png)
    assert img.shape[:2] == (48, 64) and img[..., :3].std() > 0.01  # not a blank image


def test_without_an_opengl_backend_one_line(run, tmp_path, monkeypatch):
    plant, res = run
    # glx needs an X display; without one no backend can start.
    monkeypatch.setenv("MUJOCO_GL", "glx")
    monkeypatch.delenv("DISPLAY", raising=False)
    assert gl_backends() == ["glx"]
    with pytest.raises(VideoError) as exc:
        render_video(plant, res, tmp_path / "run.mp4", width=32, height=32)
    msg = str(exc.value)
    assert msg.startswith("video: no offscreen OpenGL backend") and "glx" in msg
    assert "\n" not in msg and not (tmp_path / "run.mp4").exists()


def test_bad_video_settings(run, tmp_path):
    plant, res = run
    with pytest.raises(InputError):
        render_video(plant, res, tmp_path / "a.mp4", fps=0)
    with pytest.raises(InputError):
        render_video(plant, res, tmp_path / "a.mp4", width=8)


def test_urdf_frame_has_floor_sky_and_the_arm_in_view(tmp_path):
    """A Panda frame: sky at the top, the lit floor at the bottom, nothing pure black."""
    import matplotlib.image as mpimg

    from afstik.kinematics import load_robot
    from afstik.paths.spatial import path_for_robot

    robot = load_robot("panda")
    plant = MujocoPlant(robot)
    path = path_for_robot(robot, robot.q_ref, "figure-eight")
    ctrl = make_controller("rrbsi-afstik", robot)
    res = simulate(ctrl, path, robot.q_ref, duration=0.05, dt=0.005, plant=plant, backend="python")
    img = mpimg.imread(render_frame(plant, res, tmp_path / "f.png", width=96, height=72))[..., :3]
    top, bottom = img[:8].mean(axis=(0, 1)), img[-8:].mean(axis=(0, 1))
    assert top.sum() > 0.15 and bottom.sum() > 0.3, (top, bottom)  # sky and floor, not a void
    assert bottom.std() > 0 and np.abs(img[-8:] - bottom).max() > 0.05  # the floor's grid
    grey = (np.ptp(img, axis=2) < 0.06) & (img.mean(axis=2) > 0.45)  # the light-grey arm
    ys, xs = np.nonzero(grey)
    assert ys.size > 50 and 10 < xs.mean() < 86 and 8 < ys.mean() < 64  # in the frame


def test_a_runs_obstacles_are_drawn_in_orange(tmp_path):
    """The pole of examples/scenes/pole.toml in the frame: orange pixels that are not there
    without the scene."""
    import matplotlib.image as mpimg

    from afstik.kinematics import load_robot
    from afstik.paths.spatial import path_for_robot
    from afstik.scene import read_scene

    robot = load_robot("panda")
    plant = MujocoPlant(robot)
    path = path_for_robot(robot, robot.q_ref, "figure-eight")
    res = simulate(make_controller("cik", robot), path, robot.q_ref, duration=0.05, dt=0.005,
                   plant=plant)  # fmt: skip
    scene = read_scene(Path(__file__).parents[2] / "examples/scenes/pole.toml")

    def orange(**kw):
        img = mpimg.imread(render_frame(plant, res, tmp_path / "f.png", width=96, height=72,
                                        **kw))[..., :3]  # fmt: skip
        r, g, b = img[..., 0], img[..., 1], img[..., 2]
        return int(np.count_nonzero((r > 0.5) & (r > g + 0.15) & (g > b + 0.1)))

    assert orange() == 0 and orange(scene=scene) > 30
