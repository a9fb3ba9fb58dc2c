"""The built API pages show no raw reST role (``:class:`X```, ``:meth:`X```, ...).

    mkdocs build --strict --site-dir site && python tools/check_built_docs.py site

mkdocstrings renders docstrings as Markdown: a Sphinx role such as
``:func:`simulate``` would reach the page as the text ``:func:`` before a
code span. Docstrings cross-reference with autorefs links instead,
``[`simulate`][afstik.sim.simulator.simulate]``. Prints every page and role
found and exits 1 if there is any (or if the site has no API page at all).
Run by ``tests/test_docs_site.py`` and by ``.ci/run`` after the docs build.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROLES = ("meth", "class", "func", "mod", "data", "attr", "exc", "obj", "ref", "doc")
#: A role as Markdown leaves it: the role name, then the code span (or a backtick).
RAW_ROLE = re.compile(rf":(?:{'|'.join(ROLES)}):(?:<code>|`)")


def raw_roles(site: Path) -> list[str]:
    """One line per raw role on the API pages of the built ``site``."""
    pages = sorted((site / "api").rglob("*.html"))
    if not pages:
        return [f"{site}: no API page (site/api/**/*.html) was built"]
    out = []
    for page in pages:
        text = page.read_text(encoding="utf-8")
        for m in RAW_ROLE.finditer(text):
            context = re.sub(r"<[^>]+>", "", text[m.start() : m.end() + 60]).split("\n")[0]
            out.append(f"{page.relative_to(site)}: {context}")
    return out


if __name__ == "__main__":
    found = raw_roles(Path(sys.argv[1] if len(sys.argv) > 1 else "site"))
    print("\n".join(found) if found else "no raw reST role on the API pages")
    sys.exit(1 if found else 0)
