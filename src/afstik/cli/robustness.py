"""``afstik robustness``: all five methods over the named robustness scenarios.

afstik robustness --out robustness
afstik robustness --list
"""

from __future__ import annotations

import argparse
import sys

from afstik.cli import options as opt
from afstik.cli.common import EXIT_INTERRUPTED, EXIT_OK
from afstik.controllers import METHODS
from afstik.controllers.inverse import INVERSES
from afstik.errors import AfstikError, InputError, check_choice, check_positive
from afstik.parsing import parse_number

__all__ = ["NAME", "add_parser", "cmd"]

NAME = "robustness"


def add_parser(sub) -> argparse.ArgumentParser:
    """Add ``afstik robustness`` to the subparsers ``sub``."""
    rb = sub.add_parser(
        NAME,
        help="all five methods over the named robustness scenarios: table and figures",
    )
    opt.add_out(rb, required=False, help="output folder (required unless --list)")
    rb.add_argument(
        "--scenarios",
        help="comma-separated scenario names (default: all); see --list",
    )
    rb.add_argument(
        "--methods", help=f"comma-separated methods (default: all of {', '.join(METHODS)})"
    )
    rb.add_argument(
        "--duration",
        help="run every scenario for this many s instead of its own duration (a quick check)",
    )
    opt.add_dt(rb)
    rb.add_argument(
        "--inverse",
        help="comma-separated inverses among " + ", ".join(INVERSES) + " run on every scenario "
        "instead of its own (dls, and exact on singular paths); qp runs compiled",
    )
    rb.add_argument("--no-figures", action="store_true", help="skip the figures")
    opt.add_report_flags(rb)
    rb.add_argument("--list", action="store_true", help="describe the scenarios and exit")
    opt.add_actuator_flags(rb)
    for action in rb._actions:  # say how the group acts here
        if action.dest in ("qd_max", "qdd_max", "delay_steps"):
            action.help += "; replaces the scenarios' own setting"
    opt.add_cluster(rb, chunks=False)
    return rb


def _names(field: str, text, allowed) -> list[str] | None:
    if text is None:
        return None
    names = [p.strip() for p in str(text).split(",")]
    if not names or any(not p for p in names):
        raise InputError(field, text, "comma-separated names: " + ", ".join(allowed))
    for p in names:
        check_choice(field, p, allowed)
    if len(set(names)) != len(names):
        raise InputError(field, text, "each name once")
    return names


def cmd(a) -> int:
    """Run ``afstik robustness``; returns the exit code."""
    from afstik.cli.report import require_report_extra, write_if_asked
    from afstik.progress import Progress
    from afstik.studies.robustness import run_study
    from afstik.studies.scenarios import SCENARIOS, describe_scenarios

    if a.list:
        print(describe_scenarios())
        return EXIT_OK
    if a.out is None:
        raise AfstikError("--out is required (or give --list)")
    scenarios = _names("--scenarios", a.scenarios, SCENARIOS)
    methods = _names("--methods", a.methods, METHODS)
    inverses = _names("--inverse", a.inverse, INVERSES)
    dt = check_positive("--dt", parse_number("--dt", a.dt))
    duration = None
    if a.duration is not None:
        duration = check_positive("--duration", parse_number("--duration", a.duration))
        from afstik.sim.simulator import sample_times

        sample_times(dt, duration)  # rejects a duration shorter than one step now
    actuators = opt.actuator_fields(a)
    if a.report:
        require_report_extra()
    out = opt.check_out_dir("--out", a.out)
    bar = Progress(desc="robustness", quiet=a.quiet)
    with opt.cluster_engine(a) as eng, bar:
        summary = run_study(
            out,
            scenarios=scenarios,
            methods=methods,
            dt=dt,
            duration=duration,
            figures=not a.no_figures,
            progress=None if a.quiet else bar.write,
            client=eng.client,
            actuators=actuators if any(actuators.values()) else None,
            bar=bar,
            inverses=inverses,
        )
    counts = ", ".join(f"{v} {k}" for k, v in summary["counts"].items() if v)
    if summary["interrupted"]:
        print(
            f"afstik: interrupted; {summary['finished']} of {summary['planned']} runs finished "
            f"({counts}), saved in {out}",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    ch = summary["chunks"]
    print(
        f"robustness study: {summary['finished']} runs ({counts}); {ch['reused']} reused, "
        f"{ch['computed']} computed; table and figures in {out}"
    )
    return write_if_asked(a, out)
