"""What every subcommand shares: the one-line-error parser, the exit codes, saving a run."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from afstik.errors import AfstikError

__all__ = [
    "EXIT_OK",
    "EXIT_DIVERGED",
    "EXIT_DEGRADED",
    "EXIT_USAGE",
    "EXIT_INTERRUPTED",
    "Parser",
    "simulate_and_save",
]

#: Exit codes: 0 finished ``ok``; 1 diverged (partial results saved); 2 bad input
#: (one line, no traceback); 3 finished but ``degraded`` (held at its limits on
#: most samples, or off the path after the transient; see
#: [`afstik.sim.result.degradation`][afstik.sim.result.degradation]); 130 interrupted (Ctrl-C or
#: SIGTERM).
EXIT_OK, EXIT_DIVERGED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130
EXIT_DEGRADED = 3


class Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line: ``afstik: error: ...``."""

    def error(self, message):  # noqa: D102
        if message.endswith("expected one argument"):
            message += " (write a negative value as --flag=-0.1)"
        raise AfstikError(f"{self.prog}: {message}") from None

    def exit(self, status=0, message=None):  # noqa: D102
        """Print ``message`` (help, version) and exit with ``status``."""
        if message:
            sys.stderr.write(message)
        raise SystemExit(status)


def simulate_and_save(out: Path, controller, trajectory, q0, **kwargs):
    """Run [`afstik.simulate`][afstik.sim.simulator.simulate] and write its files into ``out``,
    whatever happens.

    Returns ``(result, elapsed_s, exit_code)``; ``exit_code`` is None for a
    finished run, `EXIT_DIVERGED` after a divergence and
    `EXIT_DEGRADED` for a degraded run,
    `EXIT_INTERRUPTED` after Ctrl-C (the samples finished so far are saved
    and the message says where).
    """
    from afstik.sim.simulator import SimulationInterrupted, simulate

    t0 = time.perf_counter()
    try:
        res = simulate(controller, trajectory, q0, **kwargs)
    except SimulationInterrupted as exc:
        exc.result.save(out)
        print(
            f"afstik: interrupted at {exc.result.reason.split(' at ')[-1]}; the "
            f"{exc.result.n_samples} samples finished are saved in {out}",
            file=sys.stderr,
        )
        return exc.result, time.perf_counter() - t0, EXIT_INTERRUPTED
    elapsed = time.perf_counter() - t0
    res.save(out)
    if res.status == "degraded":
        print(f"afstik: run degraded ({res.reason}); results in {out}", file=sys.stderr)
        return res, elapsed, EXIT_DEGRADED
    if res.status != "ok":
        print(f"afstik: run diverged ({res.reason}); partial results in {out}", file=sys.stderr)
        return res, elapsed, EXIT_DIVERGED
    return res, elapsed, None
