"""The report in a real browser: Debian's chromium, headless, driven by playwright.

Never ``playwright install``: the tests point playwright at the system
chromium (``.ci/run`` installs it with apt-get). Each page must load with no
console error and no request but its own file; its tables must equal
``tables.md``; moving the slider must move the arm to the forward kinematics
of the run's q at that sample (1e-6 m); a screenshot must not be blank.
"""

import importlib.util
import io
import shutil
from pathlib import Path

import numpy as np
import pytest

from afstik.report import REPORT_NAME
from afstik.report.folder import read_run

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"


def _screenshot_tool():
    path = Path(__file__).resolve().parents[2] / "tools" / "report_screenshot.py"
    spec = importlib.util.spec_from_file_location("report_screenshot", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


#: The headless chromium flags, one list for these tests and tools/report_screenshot.py.
ARGS = _screenshot_tool().ARGS


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        ctx = pw.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")),
            executable_path=CHROMIUM,
            args=ARGS,
            headless=True,
            viewport={"width": 1200, "height": 900},
        )
        yield ctx
        ctx.close()


def _open(browser, path):
    """Open ``path``; returns (page, console errors, requested URLs)."""
    page = browser.new_page()
    errors, requests = [], []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("request", lambda r: requests.append(r.url))
    page.goto(path.resolve().as_uri(), timeout=180_000)
    page.wait_for_function("document.body.dataset.ready === '1'", timeout=180_000)
    page.wait_for_timeout(200)
    return page, errors, requests


def _tables_md(text):
    """The pipe tables of tables.md, read independently of afstik.report.tables."""
    tables, cur = [], None
    for line in text.splitlines():
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if all(set(c) <= set("-:") and c for c in cells):
                continue
            cur = cur if cur is not None else []
            cur.append(cells)
        elif cur is not None:
            tables.append(cur)
            cur = None
    if cur:
        tables.append(cur)
    return tables


def _move_slider(page, anim, k):
    """Set the slider of the animation ``anim`` to frame k as a user would (input event)."""
    return page.evaluate(
        """([id, k]) => {
            const root = document.querySelector(`.anim[data-plot="${id}"]`);
            const s = root.querySelector('.anim-slider');
            s.value = k; s.dispatchEvent(new Event('input', {bubbles: true}));
            const gd = document.getElementById(id), arm = gd.data[2];
            return {sample: +root.dataset.sample, run: +root.dataset.run,
                    x: Array.from(arm.x), y: Array.from(arm.y),
                    z: arm.z ? Array.from(arm.z) : null, n: +s.max + 1};
        }""",
        [anim, k],
    )


def _not_blank(page):
    from PIL import Image

    img = np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("L"), dtype=float)
    assert img.std() > 10, "screenshot is blank"


def _planar_points(q):
    """Base, elbow(s), tip of a unit-link planar arm, written out here."""
    theta = np.cumsum(q)
    pts = [np.zeros(2)]
    for th in theta:
        pts.append(pts[-1] + [np.cos(th), np.sin(th)])
    return np.array(pts)


def test_reproduce_report_in_chromium(browser, reproduce_dir):
    page, errors, requests = _open(browser, reproduce_dir / REPORT_NAME)
    try:
        assert errors == []
        assert requests == [(reproduce_dir / REPORT_NAME).resolve().as_uri()]
        shown = page.evaluate(
            """() => Array.from(document.querySelectorAll('section[data-file="tables.md"] table'))
                 .map(t => Array.from(t.rows).map(r => Array.from(r.cells)
                 .map(c => c.textContent.trim())))"""
        )
        expected = _tables_md((reproduce_dir / "tables.md").read_text())
        assert len(expected) == 2 and shown == expected
        for anim, group in (("anim-0", "planar2"), ("anim-1", "planar3")):
            first = _move_slider(page, anim, 0)
            k = first["n"] // 2
            mid = _move_slider(page, anim, k)
            assert mid["x"] != first["x"]  # the arm moved
            names = sorted(p.name for p in (reproduce_dir / "runs" / group).iterdir())
            run = read_run(reproduce_dir / "runs" / group / names[mid["run"]])
            want = _planar_points(run.q[mid["sample"]])
            np.testing.assert_allclose(mid["x"], want[:, 0], atol=1e-6)
            np.testing.assert_allclose(mid["y"], want[:, 1], atol=1e-6)
        page.locator("#group-0").scroll_into_view_if_needed()
        _not_blank(page)
    finally:
        page.close()


def test_panda_report_in_chromium(browser, panda_dir):
    import pinocchio as pin

    from afstik.kinematics import load_robot

    page, errors, requests = _open(browser, panda_dir / REPORT_NAME)
    try:
        assert errors == []
        assert requests == [(panda_dir / REPORT_NAME).resolve().as_uri()]
        first = _move_slider(page, "anim-0", 0)
        k = 2 * first["n"] // 3
        got = _move_slider(page, "anim-0", k)
        assert got["x"] != first["x"]
        # Independent forward kinematics: Pinocchio's frame placements of the joints.
        robot = load_robot("panda")
        model = robot.model
        data = model.createData()
        q = read_run(panda_dir).q[got["sample"]]
        pin.framesForwardKinematics(model, data, q)
        joint_frames = [
            model.getFrameId(model.names[j], pin.FrameType.JOINT) for j in range(1, model.njoints)
        ]
        want = [np.zeros(3)] + [data.oMf[f].translation.copy() for f in joint_frames]
        want.append(data.oMf[model.getFrameId("panda_hand_tcp")].translation.copy())
        want = np.array(want)
        drawn = np.array([got["x"], got["y"], got["z"]]).T
        np.testing.assert_allclose(drawn, want, atol=1e-6)
        _not_blank(page)
    finally:
        page.close()


#: The path's bounding box on screen spans at least this share of the 3-D scene's
#: smaller side (its larger dimension), and lies inside the scene.
PATH_SHARE = 0.4


def _scene_rect(page, div_id):
    """The 3-D scene of the plotly figure ``div_id`` in viewport pixels, and its traces' colours."""
    return page.evaluate(
        """(id) => {
            const gd = document.getElementById(id), fl = gd._fullLayout, s = fl._size;
            const d = fl.scene.domain, r = gd.getBoundingClientRect();
            return {x: r.left + s.l + d.x[0] * s.w, y: r.top + s.t + (1 - d.y[1]) * s.h,
                    w: (d.x[1] - d.x[0]) * s.w, h: (d.y[1] - d.y[0]) * s.h,
                    colors: gd._fullData.map(t => t.line.color), bottom: r.bottom,
                    viewport: window.innerHeight};
        }""",
        div_id,
    )


def _rgb(color):
    color = {"black": "#000000", "red": "#ff0000"}.get(color.strip(), color.strip())
    if color.startswith("#"):
        return np.array([int(color[i : i + 2], 16) for i in (1, 3, 5)], dtype=float)
    return np.array([float(v) for v in color[color.index("(") + 1 : -1].split(",")[:3]])


def test_panda_report_leads_with_results_and_fits_the_path(browser, panda_eight):
    from PIL import Image

    page, errors, _ = _open(browser, panda_eight / REPORT_NAME)
    try:
        assert errors == []
        order = page.evaluate(
            """() => {
                const all = Array.from(document.body.querySelectorAll('*'));
                const at = (sel) => all.indexOf(document.querySelector(sel));
                const plots = Array.from(document.querySelectorAll('.plot, .anim'))
                    .map(e => all.indexOf(e));
                const s = document.querySelector('details.settings');
                return {metrics: at('table.metrics'), headline: at('p.headline'),
                        first_plot: Math.min(...plots), last_plot: Math.max(...plots),
                        settings: at('details.settings'), open: s.open, text: s.textContent};
            }"""
        )
        assert 0 <= order["headline"] < order["metrics"] < order["first_plot"]
        assert order["last_plot"] < order["settings"] and not order["open"]
        assert (
            '{"' not in order["text"] and "rotation of" in order["text"]
        )  # no raw JSON, R_ref read
        rows = page.evaluate(
            "() => Array.from(document.querySelectorAll('table.metrics tr')).map("
            "r => Array.from(r.cells).map(c => c.textContent))"
        )
        assert [r[0] for r in rows[1:]] == ["x", "y", "z"]
        # The path plot is on the first screen, under the metrics.
        sc = _scene_rect(page, "path-0")
        assert sc["bottom"] <= sc["viewport"], "the 3-D path is below the first screen"
        png = page.screenshot(
            clip={"x": sc["x"], "y": sc["y"], "width": sc["w"], "height": sc["h"]}
        )
        img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)
        hit = np.zeros(img.shape[:2], dtype=bool)
        for c in sc["colors"]:
            hit |= np.linalg.norm(img - _rgb(c), axis=2) < 40
        ys, xs = np.nonzero(hit)
        assert xs.size > 200, "the path is not drawn"
        w, h = xs.max() - xs.min(), ys.max() - ys.min()
        side = min(img.shape[0], img.shape[1])
        assert max(w, h) >= PATH_SHARE * side, (w, h, img.shape)
        margin = 3
        assert xs.min() > margin and ys.min() > margin, "the path is cut by the scene"
        assert xs.max() < img.shape[1] - margin and ys.max() < img.shape[0] - margin
    finally:
        page.close()
