"""Videos of MuJoCo-plant runs, rendered offscreen, with the desired path drawn.

[`render_video`][afstik.plants.video.render_video] replays a finished run's joint trajectory in the
plant's MuJoCo model and writes an MP4 (H.264, via the ffmpeg binary that
``imageio-ffmpeg`` ships) at ``fps`` frames per second of simulated time
(default `FPS` = 30, so the video plays in real time): frame ``i``
shows the sample nearest ``t = i / fps``. The desired path (the task's
position axes, over the run's duration) is drawn as a green line, the end
effector's path so far as a red one, and a run's obstacles
([`afstik.scene`][afstik.scene], ``scene=``) as translucent orange geoms.
[`render_frame`][afstik.plants.video.render_frame] writes one such frame as a PNG.

URDF robots are shown as MuJoCo's model gallery shows its arms
([`dressed_xml`][afstik.plants.video.dressed_xml]): a gradient sky, a chequered floor with grid
lines under the robot's base, a directional key light from above and a fill
light, and a camera ([`camera_for`][afstik.plants.video.camera_for]) aimed at the middle of the arm
and its path, looking at the path's plane from its front and a little to the
side, from far enough that both fit in the frame. Planar arms keep the
top-down view of their own model (which has its floor and light).

Rendering needs an offscreen OpenGL backend. MuJoCo chooses it once per
process from the ``MUJOCO_GL`` environment variable, so afstik renders in a
child process and tries ``MUJOCO_GL=egl``, then ``osmesa`` (or only the
value already set in ``MUJOCO_GL``). When none works it raises
[`VideoError`][afstik.plants.video.VideoError], whose one-line message names what was tried.
On Debian/Ubuntu, ``apt-get install libegl1 libgl1 libosmesa6`` provides both.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from afstik.errors import AfstikError, InputError
from afstik.io import atomic_path
from afstik.kinematics.planar import PlanarArm

__all__ = [
    "FPS",
    "VideoError",
    "render_video",
    "render_frame",
    "gl_backends",
    "probe_gl",
    "dressed_xml",
    "camera_for",
]

#: Default frames per second of simulated time.
FPS = 30
#: Exit code of the child when its OpenGL backend cannot start.
_NO_GL = 3


class VideoError(AfstikError):
    """The run cannot be rendered (no OpenGL backend, no encoder)."""


def gl_backends() -> list[str]:
    """The ``MUJOCO_GL`` values to try, in order: the one set, else egl then osmesa."""
    chosen = os.environ.get("MUJOCO_GL", "").strip().lower()
    return [chosen] if chosen else ["egl", "osmesa"]


_WORKING: dict[tuple[str, ...], str] = {}  # candidates -> the backend that started


def _run_child(backend: str, args: list[str]) -> tuple[int, str]:
    env = dict(os.environ, MUJOCO_GL=backend, PYOPENGL_PLATFORM=backend)
    if backend not in ("egl", "osmesa"):
        env.pop("PYOPENGL_PLATFORM")
    proc = subprocess.run(
        [sys.executable, "-m", "afstik.plants.video", *args],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    lines = [ln for ln in proc.stderr.strip().splitlines() if ln.strip()]
    return proc.returncode, lines[-1].strip() if lines else f"exit code {proc.returncode}"


def _no_backend(tried: list[str]) -> VideoError:
    return VideoError(
        "video: no offscreen OpenGL backend for MuJoCo works (tried "
        + "; ".join(tried)
        + "); install libegl1 and libgl1, or libosmesa6"
    )


def probe_gl() -> str:
    """The first of [`gl_backends`][afstik.plants.video.gl_backends] that renders a tiny scene;
    [`VideoError`][afstik.plants.video.VideoError] if none."""
    cands = tuple(gl_backends())
    if cands in _WORKING:
        return _WORKING[cands]
    tried = []
    for backend in cands:
        code, last = _run_child(backend, ["-", "-", "probe"])
        if code == 0:
            _WORKING[cands] = backend
            return backend
        tried.append(f"{backend}: {last}")
    raise _no_backend(tried)


def _task_points(robot, x: np.ndarray) -> np.ndarray | None:
    """World positions (m) of task coordinates ``x`` (N, m), or None without position axes."""
    axes = list(robot.axes)
    if all(a in axes for a in ("x", "y", "z")):
        return x[:, [axes.index("x"), axes.index("y"), axes.index("z")]]
    if "x" in axes and "y" in axes and isinstance(robot, PlanarArm):
        p = x[:, [axes.index("x"), axes.index("y")]]
        return np.hstack([p, np.zeros((len(p), 1))])
    return None


#: Colour of the obstacles in a video (translucent orange).
OBSTACLE_RGBA = (0.95, 0.55, 0.1, 0.6)


def _with_scene(xml: str, scene) -> str:
    """The MJCF ``xml`` with ``scene``'s obstacles as geoms (`afstik.scene.mujoco`), coloured."""
    import mujoco

    from afstik.scene.mujoco import OBSTACLE_PREFIX, add_obstacles

    spec = mujoco.MjSpec.from_string(xml)
    add_obstacles(spec, scene)
    for g in spec.geoms:
        if g.name.startswith(OBSTACLE_PREFIX):
            g.rgba = OBSTACLE_RGBA
    return spec.to_xml()


def _spec(plant, result, fps: float, width: int, height: int, times, scene=None) -> dict:
    if result.n_samples < 1:
        raise InputError("video", result.n_samples, "a run with at least one sample")
    dt = float(result.meta.get("dt", result.t[1] - result.t[0] if result.n_samples > 1 else 1.0))
    idx = np.clip(np.round(np.asarray(times) / dt).astype(int), 0, result.n_samples - 1)
    order = plant.joint_index
    qpos = np.zeros((len(idx), plant.model.nq))
    qpos[:, order] = result.q[idx]
    robot = plant.robot
    want = _task_points(robot, result.x_d)
    got = _task_points(robot, result.x)
    planar = isinstance(robot, PlanarArm)
    bodies = None
    if not planar:
        import mujoco

        data = mujoco.MjData(plant.model)
        data.qpos[:] = qpos[0]
        mujoco.mj_kinematics(plant.model, data)
        bodies = np.array(data.xpos)
    camera = camera_for(want, bodies, float(np.sum(robot.a)) if planar else None)
    xml = plant.xml
    if not planar:
        pts = np.vstack([p for p in (want, bodies) if p is not None])
        if scene is not None:  # the obstacles as geoms (MuJoCo writes a URDF out as MJCF)
            xml = _with_scene(xml, scene)
        elif not xml.lstrip().startswith("<mujoco"):  # a URDF: MuJoCo writes it out as MJCF
            xml = mujoco.MjSpec.from_string(xml).to_xml()
        xml = dressed_xml(xml, floor_z=min(0.0, float(pts[:, 2].min())), size=3 * camera["radius"])
    camera.pop("radius")
    step = max(1, int(np.ceil(result.n_samples / 600)))
    return {
        "xml": np.array(xml),
        "qpos": qpos,
        "want": np.zeros((0, 3)) if want is None else want[::step],
        "got": np.zeros((0, 3)) if got is None else got,
        "got_idx": idx,
        "got_step": np.array(step),
        "width": np.array(int(width)),
        "height": np.array(int(height)),
        "fps": np.array(float(fps)),
        **{f"cam_{k}": np.asarray(v, dtype=float) for k, v in camera.items()},
    }


#: Vertical field of view of MuJoCo's free camera (degrees), for the framing distance.
_FOVY = 45.0


def camera_for(want, bodies, planar_reach: float | None = None) -> dict:
    """MuJoCo free-camera settings framing the desired path ``want`` (N, 3) m and the ``bodies``.

    ``lookat`` is the middle of the bounding box of the path, the base and
    the bodies (their positions at the first sample); ``distance`` fits a
    sphere around that box (radius ``r``, with a 15 % margin) in the
    camera's 45 degree field of view, ``r / sin(22.5 deg)``. The camera looks
    at the path's best-fit plane from the side away from the base, turned 35
    degrees to the side and 20 degrees from above (a horizontal or missing
    path: azimuth 140 degrees). Planar arms (``planar_reach`` m): straight
    down on the whole workspace.

    >>> import numpy as np
    >>> t = np.linspace(0, 2 * np.pi, 40)
    >>> want = np.c_[np.full(40, 0.5), 0.2 * np.sin(t), 0.5 + 0.1 * np.sin(2 * t)]
    >>> cam = camera_for(want, np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.8]]))
    >>> round(cam["azimuth"], 1), cam["elevation"]
    (145.0, -20.0)
    """
    pts = [np.zeros((1, 3))] + [p for p in (want, bodies) if p is not None and len(p)]
    span = np.vstack(pts)
    lo, hi = span.min(axis=0), span.max(axis=0)
    if planar_reach is not None:
        radius = max(planar_reach, 0.2)
        return {"lookat": np.zeros(3), "distance": 2.3 * radius, "azimuth": 90.0,
                "elevation": -89.9, "radius": radius}  # fmt: skip
    radius = max(float(np.linalg.norm(hi - lo)) / 2, 0.2) * 1.15
    azimuth = 140.0
    if want is not None and len(want) >= 3:
        centred = want - want.mean(axis=0)
        _, sv, Vt = np.linalg.svd(centred, full_matrices=False)
        n = Vt[-1] if sv.size == 3 and sv[1] > 1e-9 else None
        if n is not None and abs(n[2]) < 0.9:
            if n @ want.mean(axis=0) < 0:
                n = -n
            # MuJoCo's camera looks along (cos el cos az, cos el sin az, sin el)
            azimuth = float(np.degrees(np.arctan2(-n[1], -n[0]))) - 35.0
    return {
        "lookat": (lo + hi) / 2,
        "distance": radius / np.sin(np.radians(_FOVY / 2)),
        "azimuth": azimuth % 360.0,
        "elevation": -20.0,
        "radius": radius,
    }


def dressed_xml(xml: str, floor_z: float = 0.0, size: float = 3.0) -> str:
    """The MJCF ``xml`` with a sky, a grid floor at height ``floor_z`` (m) and lights.

    The floor is a plane of half-size ``size`` (m) that collides with
    nothing (the video replays recorded joints, it simulates nothing), with
    0.1 m chequers edged by grid lines. The sky is a gradient from light
    blue-grey to black, the key light directional from above, the headlight a
    dim fill.

    >>> x = dressed_xml('<mujoco model="m"><worldbody/></mujoco>')
    >>> x.count('name="afstik_floor"'), x.count("<light")
    (1, 2)
    """
    head = xml.index(">", xml.index("<mujoco")) + 1
    extra = (
        '<visual><headlight ambient="0.25 0.25 0.25" diffuse="0.45 0.45 0.45" '
        'specular="0.1 0.1 0.1"/><rgba haze="0.15 0.25 0.35 1"/></visual>'
        '<asset><texture name="afstik_sky" type="skybox" builtin="gradient" '
        'rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="3072"/>'
        '<texture name="afstik_grid" type="2d" builtin="checker" mark="edge" '
        'rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3" markrgb="0.8 0.8 0.8" width="300" height="300"/>'
        '<material name="afstik_grid" texture="afstik_grid" texrepeat="5 5" '
        'texuniform="true" reflectance="0.2"/></asset>'
    )
    xml = xml[:head] + extra + xml[head:]
    world = xml.index("<worldbody")
    close = xml.index(">", world)
    lights = (
        f'<light name="afstik_key" pos="0 0 {floor_z + 3:.6g}" dir="0 0 -1" directional="true" '
        'diffuse="0.7 0.7 0.7" specular="0.3 0.3 0.3"/>'
        f'<light name="afstik_fill" pos="2 -2 {floor_z + 2:.6g}" dir="-1 1 -1" '
        'directional="true" diffuse="0.3 0.3 0.3" specular="0 0 0"/>'
        f'<geom name="afstik_floor" type="plane" size="{size:.6g} {size:.6g} 0.05" '
        f'pos="0 0 {floor_z:.6g}" material="afstik_grid" contype="0" conaffinity="0"/>'
    )
    if xml[close - 1] == "/":  # an empty <worldbody/>
        return xml[:world] + "<worldbody>" + lights + "</worldbody>" + xml[close + 1 :]
    return xml[: close + 1] + lights + xml[close + 1 :]


def _render(spec: dict, out: Path, kind: str) -> None:
    """Run the child renderer with each OpenGL backend in turn until one works."""
    tried = []
    cands = tuple(gl_backends())
    order = [_WORKING[cands]] if cands in _WORKING else list(cands)
    with tempfile.TemporaryDirectory(prefix="afstik-video-") as tmp:
        spec_path = Path(tmp) / "spec.npz"
        np.savez(spec_path, **spec)
        for backend in order:
            code, last = _run_child(backend, [str(spec_path), str(out), kind])
            if code == 0:
                _WORKING[cands] = backend
                return
            if code != _NO_GL:
                raise VideoError(f"video: rendering with MUJOCO_GL={backend} failed: {last}")
            tried.append(f"{backend}: {last}")
    raise _no_backend(tried)


def render_video(
    plant, result, path, *, fps: float = FPS, width: int = 640, height: int = 480, scene=None
) -> Path:
    """Write the run ``result`` of ``plant`` as an MP4 at ``path`` (atomically); return the path.

    Parameters
    ----------
    plant : MujocoPlant
        The plant the run used (its model is replayed).
    result : SimulationResult
        The run; its ``q`` (rad) is shown at ``fps`` frames per simulated second.
    fps : float
        Frames per second of simulated time (> 0).
    width, height : int
        Frame size in pixels (multiples of 16 encode without resizing).
    scene : Scene, optional
        Obstacles to draw ([`afstik.scene`][afstik.scene]; a URDF robot's run).
    """
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:  # pragma: no cover - part of the mujoco extra
        raise VideoError("video: needs imageio-ffmpeg: pip install 'afstik[mujoco]'") from None
    if not (np.isfinite(fps) and fps > 0):
        raise InputError("fps", fps, "frames per second > 0")
    for name, v in (("width", width), ("height", height)):
        if not isinstance(v, int) or not 16 <= v <= 1280:
            raise InputError(name, v, "an integer number of pixels in [16, 1280]")
    times = np.arange(0.0, float(result.t[-1]) + 1e-12, 1.0 / fps)
    spec = _spec(plant, result, fps, width, height, times, scene)
    path = Path(path)
    with atomic_path(path, suffix=".tmp.mp4") as tmp:
        _render(spec, tmp, "mp4")
    return path


def render_frame(
    plant, result, path, *, t: float | None = None, width: int = 480, height: int = 360, scene=None
) -> Path:
    """Write one frame of the run (at time ``t`` s, default the end) as a PNG, with ``scene``'s
    obstacles if given; return the path."""
    t = float(result.t[-1]) if t is None else float(t)
    spec = _spec(plant, result, FPS, width, height, [t], scene)
    path = Path(path)
    with atomic_path(path, suffix=".tmp.png") as tmp:
        _render(spec, tmp, "png")
    return path


# -- the child process -------------------------------------------------------
def _probe() -> int:
    try:
        import mujoco

        model = mujoco.MjModel.from_xml_string(
            '<mujoco><worldbody><geom type="sphere" size="0.1"/></worldbody></mujoco>'
        )
        renderer = mujoco.Renderer(model, 16, 16)
        renderer.update_scene(mujoco.MjData(model))
        renderer.render()
        renderer.close()
    except Exception as exc:  # noqa: BLE001 - reported as one line to the parent
        print(" ".join(str(exc).split()) or type(exc).__name__, file=sys.stderr)
        return _NO_GL
    return 0


def _child(spec_path: str, out: str, kind: str) -> int:
    if kind == "probe":
        return _probe()
    try:
        import mujoco

        s = dict(np.load(spec_path))
        model = mujoco.MjModel.from_xml_string(str(s["xml"]))
        w, h = int(s["width"]), int(s["height"])
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, w)
        model.vis.global_.offheight = max(model.vis.global_.offheight, h)
        data = mujoco.MjData(model)
    except Exception as exc:  # noqa: BLE001 - reported as one line to the parent
        print(f"cannot load the model: {' '.join(str(exc).split())}", file=sys.stderr)
        return 1
    try:
        renderer = mujoco.Renderer(model, h, w, max_geom=20000)
    except Exception as exc:  # noqa: BLE001
        print(" ".join(str(exc).split()) or type(exc).__name__, file=sys.stderr)
        return _NO_GL
    cam = mujoco.MjvCamera()
    cam.lookat[:] = s["cam_lookat"]
    cam.distance, cam.azimuth = float(s["cam_distance"]), float(s["cam_azimuth"])
    cam.elevation = float(s["cam_elevation"])
    green = np.array([0.1, 0.7, 0.2, 1.0], dtype=np.float32)
    red = np.array([0.85, 0.1, 0.1, 1.0], dtype=np.float32)
    want, got, idx, step = s["want"], s["got"], s["got_idx"], int(s["got_step"])
    line = mujoco.mjtGeom.mjGEOM_LINE  # width in pixels; far cheaper than tubes

    def segments(scene, pts, rgba):
        for a, b in zip(pts[:-1], pts[1:], strict=True):
            if scene.ngeom >= scene.maxgeom:
                return
            g = scene.geoms[scene.ngeom]
            mujoco.mjv_initGeom(g, line, np.zeros(3), np.zeros(3), np.eye(3).ravel(), rgba)
            mujoco.mjv_connector(g, line, 3.0, a, b)
            scene.ngeom += 1

    def frame(i):
        data.qpos[:] = s["qpos"][i]
        mujoco.mj_forward(model, data)
        renderer.update_scene(data, camera=cam)
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        segments(renderer.scene, want, green)
        if len(got):
            segments(renderer.scene, got[: idx[i] + 1 : step], red)
        return renderer.render()

    try:
        if kind == "png":
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt

            plt.imsave(out, frame(0), format="png")
        else:
            import imageio_ffmpeg

            writer = imageio_ffmpeg.write_frames(
                out,
                (w, h),
                fps=float(s["fps"]),
                codec="libx264",
                pix_fmt_out="yuv420p",
                macro_block_size=16,
                output_params=["-f", "mp4"],
            )
            writer.send(None)
            for i in range(len(s["qpos"])):
                writer.send(np.ascontiguousarray(frame(i)))
            writer.close()
    except Exception as exc:  # noqa: BLE001
        print(f"{type(exc).__name__}: {' '.join(str(exc).split())}", file=sys.stderr)
        return 1
    finally:
        renderer.close()
    return 0


if __name__ == "__main__":  # pragma: no cover - run as the child process
    sys.exit(_child(*sys.argv[1:4]))
