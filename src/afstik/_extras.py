"""Imports of the optional extras, each with its one-line "install the extra" error.

The core of afstik needs only NumPy, matplotlib, numba and tqdm. URDF robots
(Pinocchio), the MuJoCo plant, Dask clusters, the HTML report (plotly) and
MP4 files (imageio-ffmpeg) come with extras; the modules that use them import
them when first needed, through `require_extra`, so that ``import
afstik`` stays light and a missing extra is one readable line, not a
traceback.

>>> require_extra("json", "none", "this example needs json").__name__
'json'
"""

from __future__ import annotations

import importlib
import sys
from types import ModuleType

from afstik.errors import AfstikError

__all__ = ["require_extra"]


def require_extra(module: str, extra: str, need: str, packages: str = "") -> ModuleType:
    """Import and return ``module``, or raise [`AfstikError`][afstik.errors.AfstikError] saying how
    to install it.

    ``need`` says who needs what ("URDF robots need Pinocchio"); the message
    adds ``pip install 'afstik[extra]'`` and, when given, the ``packages``
    the extra brings.
    """
    loaded = sys.modules.get(module)  # the fast path: some callers run once per step
    if loaded is not None:
        return loaded
    try:
        return importlib.import_module(module)
    except ImportError:
        hint = f" ({packages})" if packages else ""
        raise AfstikError(f"{need}: pip install 'afstik[{extra}]'{hint}") from None
