"""The ``afstik`` command line.

    afstik run --robot planar2 --method rrbsi-afstik --out runs/demo
    afstik run --robot panda --task position --out runs/panda   (needs afstik[robots])
    afstik run --config experiment.toml --noise-std 0.001
    afstik batch --config sweep.json --out runs/sweep
    afstik batch --set duration=10 --grid method=cik;rrbsi-afstik \
                 --runs 100 --uniform q0=-0.1,2.7:0.1,3.0 --out runs/sweep
    afstik reproduce --out results
    afstik robustness --out robustness
    afstik tune --method all --robot planar2 --out runs/tune
    afstik rules
    afstik report results            (needs afstik[report])
    afstik animate runs/demo demo.gif --fps 20 --speed 4
    afstik export runs/panda panda_bag   (needs afstik[ros2])
    afstik --version

Bad input ends with one line on stderr and exit code 2, never a traceback.
A run that diverges writes what it computed, says so and exits with 1
(`EXIT_DIVERGED`); one that finishes degraded (off the path after the
transient, or held at its joint limits) exits with 3 (`EXIT_DEGRADED`).

One module per subcommand, each with ``NAME``, ``add_parser(subparsers)`` and
``cmd(args) -> int``; the option groups they share are in
[`afstik.cli.options`][afstik.cli.options]. A new subcommand is a new module listed in
`SUBCOMMANDS`.
"""

from __future__ import annotations

import argparse
import sys

from afstik.cli import animate, batch, export, report, reproduce, robustness, rules, run, tune
from afstik.cli.batch import batch_config
from afstik.cli.common import (
    EXIT_DEGRADED,
    EXIT_DIVERGED,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USAGE,
    Parser,
    simulate_and_save,
)
from afstik.errors import AfstikError
from afstik.parsing import parse_number, parse_vector

__all__ = [
    "main",
    "build_parser",
    "parse_number",
    "parse_vector",
    "SUBCOMMANDS",
    "COMMANDS",
    "simulate_and_save",
    "batch_config",
    "EXIT_OK",
    "EXIT_DIVERGED",
    "EXIT_DEGRADED",
    "EXIT_USAGE",
    "EXIT_INTERRUPTED",
]

#: The subcommand modules, in the order ``afstik --help`` lists them.
SUBCOMMANDS = (run, batch, reproduce, rules, robustness, tune, report, animate, export)
#: Subcommand name -> its ``cmd(args) -> int``.
COMMANDS = {m.NAME: m.cmd for m in SUBCOMMANDS}


def build_parser() -> argparse.ArgumentParser:
    """The ``afstik`` parser with every subcommand of `SUBCOMMANDS`."""
    from afstik import __version__

    p = Parser(prog="afstik", description="Fuzzy self-tuning closed-loop inverse kinematics.")
    p.add_argument("--version", action="version", version=f"afstik {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)
    for m in SUBCOMMANDS:
        m.add_parser(sub)
    return p


def _sigterm_as_ctrl_c(signum, frame):  # noqa: ARG001 - the signal handler signature
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code.

    The ``afstik`` command with no arguments (``main([])``, or ``argv`` None
    and nothing on ``sys.argv``) prints the help and returns 0.
    SIGTERM is handled like Ctrl-C: the command keeps what it finished, says
    where, and returns `EXIT_INTERRUPTED`.
    """
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return _main(argv)
    previous = signal.signal(signal.SIGTERM, _sigterm_as_ctrl_c)
    try:
        return _main(argv)
    finally:
        signal.signal(signal.SIGTERM, previous)


def _main(argv: list[str] | None) -> int:
    from afstik.files.lock import release_folders, set_command

    set_command(sys.argv[1:] if argv is None else list(argv))
    try:
        parser = build_parser()
        if not (sys.argv[1:] if argv is None else argv):
            parser.print_help()
            return EXIT_OK
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:  # --help and --version
            return int(exc.code or 0)
        return COMMANDS[args.command](args)
    except AfstikError as exc:
        print("afstik: error: " + " ".join(str(exc).splitlines()), file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("afstik: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as exc:  # e.g. an output folder that cannot be written
        where = f": {exc.filename}" if exc.filename else ""
        print(f"afstik: error: {exc.strerror or exc}{where}", file=sys.stderr)
        return EXIT_USAGE
    finally:
        release_folders()  # the folder locks of the command (afstik.files.lock)
