"""The documentation site builds (``mkdocs build --strict``) and its API pages
render the docstrings: no raw reST role reaches a page (tools/check_built_docs.py).

The build skips the reproduce report (``AFSTIK_DOCS_REPRODUCE=0``, see
tools/docs_hooks.py); CI's own docs build in ``.ci/run`` makes it.
"""

import os
import subprocess
import sys
from pathlib import Path

from repo_tools import load_tool

ROOT = Path(__file__).resolve().parents[1]
CHECK = load_tool("check_built_docs")


def test_the_check_finds_a_raw_role(tmp_path):
    page = tmp_path / "api" / "x" / "index.html"
    page.parent.mkdir(parents=True)
    page.write_text("<p>Run <code>a</code> then :func:<code>simulate</code>.</p>")
    found = CHECK.raw_roles(tmp_path)
    assert len(found) == 1 and "simulate" in found[0]
    page.write_text('<p>Run <a class="autorefs" href="#s"><code>simulate</code></a>.</p>')
    assert CHECK.raw_roles(tmp_path) == []


def test_the_check_needs_api_pages(tmp_path):
    assert CHECK.raw_roles(tmp_path) != []


def test_the_strict_build_renders_every_docstring(tmp_path):
    env = dict(os.environ, AFSTIK_DOCS_REPRODUCE="0", NO_MKDOCS_2_WARNING="1")
    src = str(ROOT / "src")
    env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    site = tmp_path / "site"
    build = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert build.returncode == 0, build.stderr[-4000:]
    assert (site / "index.html").is_file()
    assert CHECK.raw_roles(site) == []
