"""Make docs/img/report.png: the report of a planar2 run, in headless chromium.

    python tools/report_screenshot.py [OUT.png]

Runs ``afstik run --robot planar2 --duration 60`` into a temporary folder,
writes its report, opens it in the system chromium (as the browser tests do),
moves the slider to t = 45 s and photographs the arm animation and the error plot.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

#: Headless chromium without the network, GPU or first-run work (the browser tests use these too).
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def main(out: str = "docs/img/report.png") -> None:
    from playwright.sync_api import sync_playwright

    from afstik.cli import main as afstik
    from afstik.report import build_report

    with tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp) / "run"
        assert afstik(["run", "--robot", "planar2", "--duration", "60", "--out", str(run)]) == 0
        page_path = build_report(run).save()
        with sync_playwright() as pw:
            ctx = pw.chromium.launch_persistent_context(
                str(Path(tmp) / "profile"),
                executable_path="/usr/bin/chromium",
                args=ARGS,
                headless=True,
                viewport={"width": 1000, "height": 1400},
            )
            page = ctx.new_page()
            page.goto(page_path.resolve().as_uri())
            page.wait_for_function("document.body.dataset.ready === '1'")
            page.evaluate("""() => {
                const s = document.querySelector('.anim-slider');
                s.value = Math.round(0.75 * s.max); s.dispatchEvent(new Event('input'));
            }""")
            page.wait_for_timeout(500)
            top = page.evaluate("document.getElementById('group-0').offsetTop")
            page.screenshot(path=out, clip={"x": 0, "y": top, "width": 1000, "height": 920})
            ctx.close()
    print(f"wrote {out}")


if __name__ == "__main__":
    main(*sys.argv[1:])
