"""mkdocs hooks of the documentation site (mkdocs.yml: ``hooks``).

* ``on_pre_build``: fails the build if a public name (in a module's
  ``__all__``) has no docstring, or a public module has no API page
  (``tools/check_api_docs.py``).
* ``on_files``: runs ``afstik reproduce --report`` into a temporary folder and
  adds its ``report.html`` to the site as ``reports/reproduce.html``, so the
  site links a real report without one being committed. The environment
  variable ``AFSTIK_DOCS_REPRODUCE_DURATION`` (s) shortens the runs for a
  quick local build; the default is the paper's full experiments.
  ``AFSTIK_DOCS_REPRODUCE=0`` skips the runs altogether: the page then says
  that this build has no report (the test of the built pages,
  ``tests/test_docs_site.py``, builds that way; CI's real build does not).
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
SKIPPED = (
    "<!doctype html><title>afstik reproduce</title><p>This build of the site skipped "
    "the runs (AFSTIK_DOCS_REPRODUCE=0); <code>afstik reproduce --report --out results</code> "
    "writes the report.</p>"
)


def on_pre_build(config, **kwargs):
    sys.path.insert(0, str(HERE))
    from check_api_docs import problems

    found = problems(Path(config["docs_dir"]) / "api")
    if found:
        from mkdocs.exceptions import PluginError

        raise PluginError("undocumented public API:\n  " + "\n  ".join(found))


def on_files(files, config, **kwargs):
    from mkdocs.structure.files import File

    from afstik.report import build_report
    from afstik.studies.experiments import reproduce

    if os.environ.get("AFSTIK_DOCS_REPRODUCE") == "0":
        page = SKIPPED
    else:
        duration = os.environ.get("AFSTIK_DOCS_REPRODUCE_DURATION")
        with tempfile.TemporaryDirectory() as tmp:
            reproduce(tmp, duration=float(duration) if duration else None, save_timeseries=True)
            page = build_report(tmp).html
    files.append(File.generated(config, "reports/reproduce.html", content=page))
    return files
