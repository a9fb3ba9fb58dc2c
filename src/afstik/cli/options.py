"""The option groups that several subcommands share, each defined once with its checks.

An ``add_*`` function puts flags on a subcommand's parser; the function next to it
turns their text into checked values (one-line [`InputError`][afstik.errors.InputError]
naming the flag, the value and what is allowed).

* time step and backend: [`add_dt`][afstik.cli.options.add_dt],
  [`add_backend`][afstik.cli.options.add_backend] / [`backend`][afstik.cli.options.backend];
* output folder: [`add_out`][afstik.cli.options.add_out] /
  [`check_out_dir`][afstik.cli.options.check_out_dir] (which locks the folder for this command
  and clears the temporary files a killed earlier run left there);
* where a study runs: [`add_cluster`][afstik.cli.options.add_cluster] /
  [`cluster_engine`][afstik.cli.options.cluster_engine] (in-process, a LocalCluster, or a Dask
  scheduler);
* controller: [`add_gain_flags`][afstik.cli.options.add_gain_flags],
  [`add_inverse_flags`][afstik.cli.options.add_inverse_flags],
  [`add_fuzzy_flags`][afstik.cli.options.add_fuzzy_flags] (checked when the run spec is built,
  [`controller_kwargs`][afstik.spec.build.controller_kwargs]);
* plant vs model (uncertainty) and the experiment file:
  [`add_uncertainty_flags`][afstik.cli.options.add_uncertainty_flags],
  [`make_config_aware`][afstik.cli.options.make_config_aware];
* actuator limits and measurement delay:
  [`add_actuator_flags`][afstik.cli.options.add_actuator_flags] /
  [`actuator_fields`][afstik.cli.options.actuator_fields];
* the report and the progress bar: [`add_report_flags`][afstik.cli.options.add_report_flags].
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from afstik.controllers.inverse import INVERSES
from afstik.errors import InputError, check_choice
from afstik.fast import BACKENDS
from afstik.parsing import parse_number, parse_vector
from afstik.spec.defaults import DEFAULTS, FUZZY_DEFAULTS, KD_MODES, TNORMS

__all__ = [
    "add_dt",
    "add_backend",
    "add_out",
    "add_gain_flags",
    "add_inverse_flags",
    "add_fuzzy_flags",
    "add_uncertainty_flags",
    "make_config_aware",
    "backend",
    "check_out_dir",
    "add_cluster",
    "cluster_engine",
    "chunk_size",
    "REQUIRED",
    "add_actuator_flags",
    "actuator_fields",
    "add_report_flags",
]


# -- time step, backend, output folder ------------------------------------------


def add_dt(p: argparse.ArgumentParser) -> None:
    """``--dt``: the time step in s."""
    dt = DEFAULTS["run.dt"]
    p.add_argument("--dt", default=repr(dt), help=f"time step in s (default {dt:g})")


def add_backend(p: argparse.ArgumentParser, help: str = "auto (default), fast or python") -> None:
    """``--backend``: compiled kernels or the readable Python loop."""
    p.add_argument("--backend", default=DEFAULTS["run.backend"], help=help)


def backend(a: argparse.Namespace) -> str:
    """The checked ``--backend``: one of `afstik.fast.BACKENDS`."""
    return check_choice("--backend", a.backend, BACKENDS)


def add_out(p: argparse.ArgumentParser, required: bool = True, help: str = "output folder") -> None:
    """``--out``: the output folder."""
    p.add_argument("--out", required=required, help=help)


def check_out_dir(field: str, path) -> Path:
    """Create the output folder now, so a bad --out fails before any computing; lock it.

    The folder is locked for this command ([`hold_folder`][afstik.files.lock.hold_folder]):
    a second command writing it stops here with one line naming the first, before
    anything in the folder changes.
    """
    text = str(path)
    if not text.strip() or "\x00" in text:
        raise InputError(field, text, "a folder path")
    out = Path(text)
    if out.exists() and not out.is_dir():
        raise InputError(field, text, "a folder (this path is a file)")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(field, text, f"a folder that can be created ({exc.strerror})") from None
    from afstik.files.lock import hold_folder
    from afstik.io import clean_stale_temps

    hold_folder(out, field)
    clean_stale_temps(out)  # what a run killed earlier (SIGKILL) left in this folder
    return out


# -- where a study runs: in-process, a LocalCluster, a Dask scheduler -----------


def add_cluster(p: argparse.ArgumentParser, chunks: bool = True) -> None:
    """``--scheduler ADDRESS`` or ``--workers N`` (not both), and ``--chunk-size``."""
    g = p.add_argument_group(
        "distributed (needs afstik[distributed])",
        "run the study in chunks on Dask; without these flags it runs in this process. "
        "Finished chunks are kept in OUT/chunks, and the same command run again into "
        "the same folder resumes from them",
    )
    x = g.add_mutually_exclusive_group()
    x.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="address of a running Dask scheduler (dask scheduler / dask worker), "
        "e.g. tcp://10.0.0.5:8786",
    )
    x.add_argument(
        "--workers", metavar="N", help="start a local Dask cluster of N worker processes"
    )
    if not chunks:
        return
    g.add_argument(
        "--chunk-size",
        metavar="RUNS",
        help="runs per task (default: chosen so the per-task overhead stays under 5 %%)",
    )


def cluster_engine(a: argparse.Namespace, say=None):
    """The checked ``--scheduler`` / ``--workers`` as an open-able engine.

    Returns a context manager ([`open_engine`][afstik.distributed.engine.open_engine]) that
    prints the Dask dashboard address, when there is one, through ``say``
    (default: stderr) once connected.
    """
    import contextlib
    import sys

    from afstik.distributed.engine import open_engine

    workers = None
    if a.workers is not None:
        n = parse_number("--workers", a.workers)
        if n != int(n) or n < 1:
            raise InputError("--workers", a.workers, "a whole number >= 1")
        workers = int(n)
    scheduler = a.scheduler
    if scheduler is not None and not scheduler.strip():
        raise InputError("--scheduler", scheduler, "a scheduler address such as tcp://host:8786")
    say = say or (lambda msg: print(msg, file=sys.stderr, flush=True))

    @contextlib.contextmanager
    def engine():
        with open_engine(scheduler=scheduler, workers=workers) as eng:
            if eng.client is not None:
                n = len(eng.workers)
                say(
                    f"afstik: running on {eng.description}, {n} worker{'s' * (n != 1)}; "
                    f"Dask dashboard: {eng.dashboard or 'none (started without one)'}"
                )
            yield eng

    return engine()


def chunk_size(a: argparse.Namespace) -> int | None:
    """The checked ``--chunk-size`` (runs per task), or None for the automatic choice."""
    if getattr(a, "chunk_size", None) is None:
        return None
    n = parse_number("--chunk-size", a.chunk_size)
    if n != int(n) or n < 1:
        raise InputError("--chunk-size", a.chunk_size, "a whole number of runs >= 1")
    return int(n)


# -- the controller: fixed gains, inverse, fuzzy supervisor ---------------------


def add_gain_flags(p: argparse.ArgumentParser) -> None:
    """``--kp``, ``--kd``: the fixed gains of the conventional methods."""
    d = DEFAULTS
    p.add_argument(
        "--kp", help=f"fixed Kp of cik (default {d['cik.kp']:g}) or csosm-aik ({d['csosm.kp']:g})"
    )
    p.add_argument(
        "--kd", help=f"fixed Kd of cik (default {d['cik.kd']:g}) or csosm-aik ({d['csosm.kd']:g})"
    )
    p.add_argument("--ki", help=f"integral gain Ki of csosm-aik (default {d['csosm.ki']:g})")
    p.add_argument("--k1", help=f"root gain K1 of csosm-aik (default {d['csosm.k1']:g})")


def add_inverse_flags(p: argparse.ArgumentParser) -> None:
    """``--inverse``, ``--dls-eps``, ``--dls-lambda-max``: the Jacobian inverse."""
    d = DEFAULTS
    p.add_argument("--inverse", help=f"one of {', '.join(INVERSES)} (default {d['inverse.name']})")
    p.add_argument("--dls-eps", help=f"DLS threshold on sigma_min (default {d['inverse.dls_eps']})")
    p.add_argument(
        "--dls-lambda-max", help=f"DLS largest damping (default {d['inverse.dls_lambda_max']})"
    )


def add_fuzzy_flags(p: argparse.ArgumentParser) -> None:
    """``--tnorm``, ``--kp-range``, ``--kd-range``, ``--input-range``, ``--kd-mode``,
    ``--output``, ``--tau-in``, ``--tau-gain`` and ``--supervisor``."""
    p.add_argument(
        "--supervisor",
        default=None,
        help="fuzzy supervisor spec: a .toml, .fll or .fis file (docs/supervisors.md); "
        "replaces the method's rule base and the other fuzzy flags",
    )
    f = FUZZY_DEFAULTS
    p.add_argument(
        "--output",
        help=f"fuzzy output: absolute (K = dK, default {f['output']}) or increment "
        "(K = K0 + dK, K0 = kp, kd)",
    )
    p.add_argument("--tnorm", help=f"one of {', '.join(TNORMS)} (default {f['tnorm']})")
    kp_lo, kp_hi = f["kp_range"]
    kd_lo, kd_hi = f["kd_range"]
    p.add_argument(
        "--kp-range", help=f"fuzzy Kp universe min,max (1/s^2; default {kp_lo:g},{kp_hi:g})"
    )
    p.add_argument(
        "--kd-range", help=f"fuzzy Kd universe min,max (1/s; default {kd_lo:g},{kd_hi:g})"
    )
    p.add_argument(
        "--input-range",
        help=f"fuzzy input half-width r (task units; default {f['input_range']:g})",
    )
    p.add_argument(
        "--kd-mode",
        help=f"one of {', '.join(KD_MODES)} (default {f['kd_mode']}); critical "
        "(kd = 2 sqrt(kp)) is an extension",
    )
    p.add_argument(
        "--tau-in",
        help="time constant (s) of a low-pass on the supervisor's inputs e, e_dot "
        f"(default {f['tau_in']:g}: off, the paper's)",
    )
    p.add_argument(
        "--tau-gain",
        help=f"time constant (s) of a low-pass on the supervisor's gains (default "
        f"{f['tau_gain']:g}: off)",
    )


# -- plant vs model, and the experiment file -------------------------------------


def add_uncertainty_flags(p: argparse.ArgumentParser) -> None:
    """The "plant vs model" group, with ``--config`` (the experiment file)."""
    g = p.add_argument_group(
        "plant vs model",
        "the true robot and the measurement may differ from the controller's nominal model",
    )
    g.add_argument(
        "--config",
        help="TOML or JSON experiment file; keys are these long flags without the dashes "
        "(see afstik.spec.config); flags given here override the file",
    )
    g.add_argument(
        "--link-errors",
        help="true minus nominal link lengths in m, one per link, e.g. 0.02,-0.01 (default 0)",
    )
    g.add_argument(
        "--tool-extension",
        help="extra length of the true last link in m: an unknown tool or object (default 0)",
    )
    g.add_argument(
        "--joint-offsets", help="true minus nominal joint zeros in rad, one per joint (default 0)"
    )
    g.add_argument(
        "--jacobian-error",
        help="relative error of the controller's Jacobian estimate, J_est = S*J with "
        "S = 1 + N(0, err^2) element-wise, drawn once (default 0)",
    )
    g.add_argument(
        "--noise-std",
        help="std of seeded Gaussian noise on the measured x_e in m (rad for phi; default 0)",
    )
    g.add_argument("--seed", help="seed of the Jacobian error and the noise (default 0)")


def make_config_aware(p: argparse.ArgumentParser) -> None:
    """Unset flags parse as None, so an experiment file can fill them; defaults come last.

    Call it after every flag is added. The parser's required flags are
    recorded in `REQUIRED` (by its prog): they may come from the file
    instead. [`afstik.cli.run.run_args`][afstik.cli.run.run_args] then builds the run spec from the
    command line, then ``--config``, then `afstik.spec.defaults.DEFAULTS`.
    """
    required = set()
    for action in p._actions:
        if not action.option_strings or action.dest in ("help", "config"):
            continue
        if action.required:
            required.add(action.dest)
            action.required = False
        action.default = None
    REQUIRED[p.prog] = required


#: Per parser (by its prog, e.g. ``"afstik run"``): its flags that are required.
REQUIRED: dict[str, set] = {}


# -- actuator limits and measurement delay (afstik.sim.actuators) ---------------------


def add_actuator_flags(p: argparse.ArgumentParser) -> None:
    """The "actuators" group: ``--qd-max``, ``--qdd-max``, ``--delay-steps``."""
    g = p.add_argument_group(
        "actuators",
        "limits and delay of the true robot, unknown to the controller (see afstik.sim.actuators)",
    )
    g.add_argument(
        "--qd-max",
        help="joint velocity limit in rad/s: one number for every joint or one per joint, "
        "e.g. 2 or 2,3 (default: none)",
    )
    g.add_argument(
        "--qdd-max",
        help="joint acceleration limit in rad/s^2, applied to the commanded qdd before "
        "integration: one number or one per joint (default: none)",
    )
    g.add_argument(
        "--delay-steps",
        help="measurement delay in samples: the controller sees q, qd of this many samples "
        "ago, the initial state before that (default 0)",
    )


def _limit(flag: str, text, n_joints: int | None):
    """A limit flag: None, one number > 0, or a list of ``n_joints`` numbers > 0."""
    if text is None:
        return None
    allowed = "a number > 0 or comma-separated numbers > 0, one per joint"
    if n_joints is not None:
        allowed = f"a number > 0 or {n_joints} comma-separated numbers > 0, one per joint"
    try:
        v = parse_vector(flag, text)
    except InputError:
        raise InputError(flag, text, allowed) from None
    if np.any(v <= 0) or (n_joints is not None and v.size not in (1, n_joints)):
        raise InputError(flag, text, allowed)
    return float(v[0]) if v.size == 1 else tuple(v.tolist())


def _delay(text) -> int:
    if text is None:
        return 0
    s = str(text).strip()
    if not s.isdigit() or int(s) > 1_000_000:
        raise InputError("--delay-steps", text, "an integer from 0 to 1000000 (samples)")
    return int(s)


def actuator_fields(a, n_joints: int | None = None) -> dict:
    """The checked flags as plain values: ``{"qd_max", "qdd_max", "delay_steps"}``."""
    return {
        "qd_max": _limit("--qd-max", a.qd_max, n_joints),
        "qdd_max": _limit("--qdd-max", a.qdd_max, n_joints),
        "delay_steps": _delay(a.delay_steps),
    }


# -- the report and the progress bar ----------------------------------


def add_report_flags(p: argparse.ArgumentParser, quiet: bool = True) -> None:
    """``--report`` (write ``report.html`` at the end) and, with ``quiet``, ``--quiet``.

    ``--quiet`` turns off the progress lines and the progress bar; the bar is
    also off when stderr is not a terminal ([`afstik.progress`][afstik.progress]).
    """
    p.add_argument(
        "--report",
        action="store_true",
        help="also write report.html, a self-contained page of the results (afstik[report])",
    )
    if quiet:
        p.add_argument("--quiet", action="store_true", help="no progress lines and no bar")
