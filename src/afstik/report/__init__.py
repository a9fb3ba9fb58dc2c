"""Reports of afstik output folders: one self-contained HTML page, and file animations.

>>> from afstik.report import build_report        # doctest: +SKIP
>>> build_report("results").save()                # writes results/report.html

[`build_report`][afstik.report.page.build_report] works on any folder that ``afstik run``,
``reproduce``, ``robustness``, ``batch`` or ``tune`` wrote; [`animate`][afstik.report.animate]
writes one run as a GIF or MP4. Needs the ``report`` extra (plotly; pillow and
imageio-ffmpeg for the file animations).
"""

from afstik.report.decimate import decimate, minmax_indices
from afstik.report.page import REPORT_NAME, Report, build_report, write_report

__all__ = [
    "Report",
    "build_report",
    "write_report",
    "REPORT_NAME",
    "minmax_indices",
    "decimate",
    "animate",
]


def animate(run_dir, out, fps: float = 20.0, speed: float = 1.0):
    """Write the run in ``run_dir`` as a GIF or MP4 (see
    [`afstik.report.movie.animate`][afstik.report.movie.animate])."""
    from afstik.report.movie import animate as _animate

    return _animate(run_dir, out, fps=fps, speed=speed)
