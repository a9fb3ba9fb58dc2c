"""Static figures (matplotlib, PNG): the paper's figures and 3-D path plots.

* [`afstik.plots.paper`][afstik.plots.paper]: the paper's figures (paths, errors, gains);
* [`afstik.plots.path3d`][afstik.plots.path3d]: the 3-D path figure of a spatial-robot run
  (``python -m afstik.plots.path3d RUN_DIR OUT.png``).
"""

from afstik.plots.paper import plot_results, save_figure

__all__ = ["plot_results", "save_figure"]
