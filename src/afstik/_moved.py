"""Old module paths, from before the modules were grouped into subpackages.

afstik 0.1 had its modules side by side (``afstik.trajectories``,
``afstik.simulator``, ...). They now live in the subpackages named in
`MOVED`. Code that imports an old path keeps working: the import
returns the new module and warns once (``DeprecationWarning``) where it
lives now. The shim goes away in a later release.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

#: old module path -> new module path
MOVED = {
    "afstik.actuators": "afstik.sim.actuators",
    "afstik.batch": "afstik.studies.batch",
    "afstik.config": "afstik.spec.config",
    "afstik.experiments": "afstik.studies.experiments",
    "afstik.inverse": "afstik.controllers.inverse",
    "afstik.limits": "afstik.sim.limits",
    "afstik.metrics": "afstik.sim.metrics",
    "afstik.nullspace": "afstik.controllers.nullspace",
    "afstik.orientations": "afstik.paths.orientation",
    "afstik.paths3d": "afstik.paths.spatial",
    "afstik.plots3d": "afstik.plots.path3d",
    "afstik.result": "afstik.sim.result",
    "afstik.robustness": "afstik.studies.robustness",
    "afstik.scenarios": "afstik.studies.scenarios",
    "afstik.simulator": "afstik.sim.simulator",
    "afstik.trajectories": "afstik.paths.planar",
    "afstik.uncertainty": "afstik.sim.uncertainty",
}


class MovedModuleFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Resolves an old module path to the module that now holds its code."""

    def find_spec(self, fullname, path=None, target=None):
        if fullname not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec):
        new = MOVED[spec.name]
        warnings.warn(
            f"{spec.name} has moved to {new}; import it from there",
            DeprecationWarning,
            stacklevel=2,
        )
        return importlib.import_module(new)

    def exec_module(self, module) -> None:
        """The module returned by ``create_module`` is already executed."""


def install() -> None:
    """Put the finder on ``sys.meta_path`` once."""
    if not any(isinstance(f, MovedModuleFinder) for f in sys.meta_path):
        sys.meta_path.append(MovedModuleFinder())
