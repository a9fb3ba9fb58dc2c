"""``afstik reproduce``: the paper's two experiments, tables and figures.

    afstik reproduce --out results
    afstik reproduce --out results --report     (also results/report.html)

A progress bar on stderr counts the runs when stderr is a terminal;
``--report`` also saves every run's time series (as ``--save-timeseries``),
which the page plots and animates.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from afstik.cli import options as opt
from afstik.cli.common import EXIT_INTERRUPTED
from afstik.errors import check_positive
from afstik.parsing import parse_number

__all__ = ["NAME", "add_parser", "cmd"]

NAME = "reproduce"


def add_parser(sub) -> argparse.ArgumentParser:
    """Add ``afstik reproduce`` to the subparsers ``sub``."""
    rp = sub.add_parser(NAME, help="the paper's two experiments, tables and figures")
    opt.add_out(rp)
    opt.add_dt(rp)
    rp.add_argument("--duration", help="shorten both experiments to this many s (quick look)")
    rp.add_argument(
        "--save-timeseries",
        action="store_true",
        help="also write every run's timeseries.csv and metrics.json",
    )
    opt.add_report_flags(rp)
    opt.add_backend(rp)
    return rp


def cmd(a) -> int:
    """Run ``afstik reproduce``; returns the exit code."""
    from afstik.cli.report import require_report_extra, write_if_asked
    from afstik.progress import Progress
    from afstik.studies.experiments import reproduce

    dt = check_positive("--dt", parse_number("--dt", a.dt))
    if a.report:
        require_report_extra()
    backend = opt.backend(a)
    duration = (
        check_positive("--duration", parse_number("--duration", a.duration)) if a.duration else None
    )
    out = opt.check_out_dir("--out", a.out)
    bar = Progress(desc="reproduce", quiet=a.quiet)
    try:
        reproduce(
            out,
            dt=dt,
            duration=duration,
            progress=None if a.quiet else bar.write,
            save_timeseries=a.save_timeseries or a.report,
            backend=backend,
            bar=bar,
        )
    except KeyboardInterrupt:
        bar.close()
        from afstik.files.lock import LOCK_NAME
        from afstik.io import remove_stale_temp_files

        remove_stale_temp_files(out)
        done = sorted(p.name for p in Path(out).glob("*") if p.is_file() and p.name != LOCK_NAME)
        print(
            f"afstik: interrupted; {len(done)} finished files are in {out}"
            + (f" ({', '.join(done)})" if done else ""),
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    finally:
        bar.close()
    print(f"tables, figures and notes written to {out}")
    return write_if_asked(a, out)
