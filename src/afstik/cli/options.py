"""The option groups that several subcommands share, each defined once with its checks.

An ``add_*`` function puts flags on a subcommand's parser; the function next to it
turns their text into checked values (one-line :class:`~afstik.errors.InputError`
naming the flag, the value and what is allowed).

* time step and backend: :func:`add_dt`, :func:`add_backend` / :func:`backend`;
* output folder: :func:`add_out` / :func:`check_out_dir` (which also clears the
  temporary files a killed earlier run left there);
* where a study runs: :func:`add_cluster` / :func:`cluster_engine` (in-process,
  a LocalCluster, or a Dask scheduler);
* controller: :func:`add_gain_flags`, :func:`add_inverse_flags`,
  :func:`add_fuzzy_flags` / :func:`controller_options`;
* plant vs model (uncertainty) and the experiment file: :func:`add_uncertainty_flags`,
  :func:`make_config_aware` / :func:`resolve_run_args`, :func:`uncertainty_from_args`;
* actuator limits and measurement delay: :func:`add_actuator_flags` /
  :func:`actuators_from_args`, :func:`actuator_fields`;
* the report and the progress bar: :func:`add_report_flags`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from afstik.controllers.inverse import INVERSES, make_inverse
from afstik.errors import AfstikError, InputError, check_choice, check_positive
from afstik.fast import BACKENDS
from afstik.fuzzy.inference import TNORMS
from afstik.fuzzy.spec import OUTPUT_MODES
from afstik.fuzzy.supervisor import KD_MODES
from afstik.parsing import parse_number, parse_vector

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
    "controller_options",
    "fuzzy_meta",
    "resolve_run_args",
    "uncertainty_from_args",
    "UNCERTAINTY_DEFAULTS",
    "add_actuator_flags",
    "actuators_from_args",
    "actuator_fields",
    "add_report_flags",
]


# -- time step, backend, output folder ------------------------------------------


def add_dt(p: argparse.ArgumentParser) -> None:
    """``--dt``: the time step in s."""
    p.add_argument("--dt", default="0.001", help="time step in s (default 0.001)")


def add_backend(p: argparse.ArgumentParser, help: str = "auto (default), fast or python") -> None:
    """``--backend``: compiled kernels or the readable Python loop."""
    p.add_argument("--backend", default="auto", help=help)


def backend(a: argparse.Namespace) -> str:
    """The checked ``--backend``: one of :data:`afstik.fast.BACKENDS`."""
    return check_choice("--backend", a.backend, BACKENDS)


def add_out(p: argparse.ArgumentParser, required: bool = True, help: str = "output folder") -> None:
    """``--out``: the output folder."""
    p.add_argument("--out", required=required, help=help)


def check_out_dir(field: str, path) -> Path:
    """Create the output folder now, so a bad --out fails before any computing."""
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
    from afstik.io import clean_stale_temps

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

    Returns a context manager (:func:`afstik.distributed.open_engine`) that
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
    p.add_argument("--kp", help="fixed Kp of cik (default 450) or csosm-aik (default 450)")
    p.add_argument("--kd", help="fixed Kd of cik (default 450) or csosm-aik (default 200)")
    p.add_argument("--ki", help="integral gain Ki of csosm-aik (default 400)")
    p.add_argument("--k1", help="root gain K1 of csosm-aik (default 150)")


def add_inverse_flags(p: argparse.ArgumentParser) -> None:
    """``--inverse``, ``--dls-eps``, ``--dls-lambda-max``: the Jacobian inverse."""
    p.add_argument("--inverse", default="dls", help=f"one of {', '.join(INVERSES)} (default dls)")
    p.add_argument("--dls-eps", default="0.05", help="DLS threshold on sigma_min (default 0.05)")
    p.add_argument("--dls-lambda-max", default="0.05", help="DLS largest damping (default 0.05)")


def add_fuzzy_flags(p: argparse.ArgumentParser) -> None:
    """``--tnorm``, ``--kp-range``, ``--kd-range``, ``--input-range``, ``--kd-mode``,
    ``--output`` and ``--supervisor``."""
    p.add_argument(
        "--supervisor",
        default=None,
        help="fuzzy supervisor spec: a .toml, .fll or .fis file (docs/supervisors.md); "
        "replaces the method's rule base and the other fuzzy flags",
    )
    p.add_argument(
        "--output",
        default="absolute",
        help="fuzzy output: absolute (K = dK, default) or increment (K = K0 + dK, K0 = kp, kd)",
    )
    p.add_argument("--tnorm", default="product", help=f"one of {', '.join(TNORMS)}")
    p.add_argument("--kp-range", default="1,1000", help="fuzzy Kp universe min,max (1/s^2)")
    p.add_argument("--kd-range", default="1,1000", help="fuzzy Kd universe min,max (1/s)")
    p.add_argument("--input-range", default="0.1", help="fuzzy input half-width r (task units)")
    p.add_argument(
        "--kd-mode",
        default="paper",
        help=f"one of {', '.join(KD_MODES)}; critical (kd = 2 sqrt(kp)) is an extension",
    )


def _csosm_gains(a, method: str) -> dict:
    """``ki``/``k1`` of csosm-aik when given (refused for the other methods)."""
    out = {}
    for name in ("ki", "k1"):
        text = getattr(a, name, None)
        if text:
            if method != "csosm-aik":
                raise InputError(f"--{name}", text, "only with --method csosm-aik")
            out[name] = check_positive(f"--{name}", parse_number(f"--{name}", text))
    return out


def _gain_range(flag: str, text: str) -> tuple[float, float]:
    lo, hi = parse_vector(flag, text, 2).tolist()
    if not 0 < lo < hi:
        raise InputError(flag, text, "min,max with 0 < min < max")
    return lo, hi


def controller_options(a) -> tuple[dict, float]:
    """The controller settings shared by every robot: ``(make_controller kwargs, error bound)``.

    Checks --method, --inverse, --tnorm, --kd-mode, --kp/--kd, the DLS and fuzzy
    ranges and --error-bound; the kwargs go to
    :func:`afstik.controllers.make_controller` after the model.
    """
    from afstik.controllers import METHODS

    method = check_choice("--method", a.method, METHODS)
    check_choice("--inverse", a.inverse, INVERSES)
    tnorm = check_choice("--tnorm", a.tnorm, TNORMS)
    kd_mode = check_choice("--kd-mode", a.kd_mode, KD_MODES)
    output = check_choice("--output", a.output, OUTPUT_MODES)
    kwargs = {
        "method": method,
        "inverse": make_inverse(
            a.inverse,
            eps=check_positive("--dls-eps", parse_number("--dls-eps", a.dls_eps)),
            lambda_max=check_positive(
                "--dls-lambda-max", parse_number("--dls-lambda-max", a.dls_lambda_max)
            ),
        ),
        "kp": check_positive("--kp", parse_number("--kp", a.kp)) if a.kp else None,
        "kd": check_positive("--kd", parse_number("--kd", a.kd)) if a.kd else None,
        **_csosm_gains(a, method),
        "tnorm": tnorm,
        "kd_mode": kd_mode,
        "kp_range": _gain_range("--kp-range", a.kp_range),
        "kd_range": _gain_range("--kd-range", a.kd_range),
        "input_range": check_positive(
            "--input-range", parse_number("--input-range", a.input_range)
        ),
        "output": output,
    }
    sup = getattr(a, "supervisor", None)
    if sup is not None:
        kwargs = _with_supervisor(kwargs, sup, method)
    bound = check_positive("--error-bound", parse_number("--error-bound", a.error_bound))
    return kwargs, bound


#: The fuzzy flags a supervisor spec replaces, with their defaults.
_FUZZY_DEFAULTS = {
    "tnorm": ("--tnorm", "product"),
    "kd_mode": ("--kd-mode", "paper"),
    "kp_range": ("--kp-range", (1.0, 1000.0)),
    "kd_range": ("--kd-range", (1.0, 1000.0)),
    "input_range": ("--input-range", 0.1),
    "output": ("--output", "absolute"),
}


def _with_supervisor(kwargs: dict, sup, method: str) -> dict:
    """Replace the fuzzy flags by the spec of ``--supervisor`` (a path or a spec)."""
    from afstik.controllers import FUZZY_METHODS
    from afstik.fuzzy import formats
    from afstik.fuzzy.spec import SupervisorSpec

    if method not in FUZZY_METHODS:
        allowed = "only with a fuzzy method: " + ", ".join(FUZZY_METHODS)
        raise InputError("--supervisor", str(sup), allowed)
    for key, (flag, default) in _FUZZY_DEFAULTS.items():
        if kwargs[key] != default:
            raise InputError(flag, kwargs[key], "its default with --supervisor (the spec sets it)")
    spec = sup if isinstance(sup, SupervisorSpec) else formats.load(sup)
    out = {k: v for k, v in kwargs.items() if k not in _FUZZY_DEFAULTS}
    out["supervisor"] = spec
    return out


def fuzzy_meta(opts: dict) -> dict:
    """The fuzzy settings of a run for metrics.json: t-norm, kd mode, output, supervisor."""
    spec = opts.get("supervisor")
    if spec is None:
        return {k: opts[k] for k in ("tnorm", "kd_mode", "output")}
    return {
        "tnorm": spec.tnorm,
        "kd_mode": spec.kd_mode,
        "output": spec.output,
        "supervisor": spec.to_dict(),
    }


# -- plant vs model, and the experiment file -------------------------------------

#: Defaults of the scalar uncertainty flags (argparse destinations).
UNCERTAINTY_DEFAULTS = {
    "tool_extension": "0",
    "jacobian_error": "0",
    "noise_std": "0",
    "seed": "0",
}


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

    Call it after every flag is added; :func:`resolve_run_args` then fills the
    namespace: command line, then ``--config``, then the defaults recorded here.
    """
    defaults, required = {}, set()
    for action in p._actions:
        if not action.option_strings or action.dest in ("help", "config"):
            continue
        defaults[action.dest] = action.default
        if action.required:
            required.add(action.dest)
            action.required = False
        action.default = None
    _CONFIG_AWARE[p.prog] = (defaults, required)


#: Per parser (by its prog, e.g. ``"afstik run"``): its flag defaults and required flags.
_CONFIG_AWARE: dict[str, tuple[dict, set]] = {}


def resolve_run_args(a, prog: str = "afstik run") -> None:
    """Fill ``a`` in place: command-line flags, then the --config file, then the defaults."""
    from afstik.spec.config import check_lengths, load_config, robot_joints, to_flag_text

    defaults, required = _CONFIG_AWARE[prog]
    given = {d for d, v in vars(a).items() if v is not None and d != "command"}
    file_values = load_config(a.config) if a.config else {}
    sources, from_file = {}, {}
    for key, value in file_values.items():
        dest = key.replace("-", "_")
        if dest not in given:
            setattr(a, dest, to_flag_text(value))
            sources[key] = f"{a.config}: {key}"
            from_file[key] = value
    for dest in sorted(required):
        if getattr(a, dest, None) is None:
            flag = dest.replace("_", "-")
            raise AfstikError(
                f"--{flag} is required: give it on the command line or as {flag} in a --config file"
            )
    for dest, default in {**defaults, **UNCERTAINTY_DEFAULTS}.items():
        if getattr(a, dest, None) is None:
            setattr(a, dest, default)
    check_lengths(from_file, sources, robot_joints(a.robot))


def uncertainty_from_args(a, arm):
    """The :class:`~afstik.sim.uncertainty.Uncertainty` of the "plant vs model" flags."""
    from afstik.sim.uncertainty import Uncertainty

    n = arm.n_joints
    links = parse_vector("--link-errors", a.link_errors, n) if a.link_errors else None
    offsets = parse_vector("--joint-offsets", a.joint_offsets, n) if a.joint_offsets else None
    jac = parse_number("--jacobian-error", a.jacobian_error)
    if jac < 0:
        raise InputError("--jacobian-error", a.jacobian_error, "a finite number >= 0")
    noise = parse_number("--noise-std", a.noise_std)
    if noise < 0:
        raise InputError("--noise-std", a.noise_std, "a finite number >= 0 (m or rad)")
    seed_text = str(a.seed).strip()
    if not seed_text.isdigit() or int(seed_text) >= 2**63:
        raise InputError("--seed", a.seed, "an integer from 0 to 2**63 - 1")
    return Uncertainty(
        link_errors=None if links is None else tuple(links.tolist()),
        tool_extension=parse_number("--tool-extension", a.tool_extension),
        joint_offsets=None if offsets is None else tuple(offsets.tolist()),
        jacobian_error=jac,
        noise_std=noise,
        seed=int(seed_text),
    )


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


def actuators_from_args(a, n_joints: int, names=None):
    """``(ActuatorLimits or None, delay_steps)`` of the "actuators" flags for a robot."""
    from afstik.sim.actuators import ActuatorLimits

    f = actuator_fields(a, n_joints)
    lim = None
    if f["qd_max"] is not None or f["qdd_max"] is not None:
        lim = ActuatorLimits.from_values(f["qd_max"], f["qdd_max"], n_joints=n_joints, names=names)
    return lim, f["delay_steps"]


# -- the report and the progress bar (issue 11) ----------------------------------


def add_report_flags(p: argparse.ArgumentParser, quiet: bool = True) -> None:
    """``--report`` (write ``report.html`` at the end) and, with ``quiet``, ``--quiet``.

    ``--quiet`` turns off the progress lines and the progress bar; the bar is
    also off when stderr is not a terminal (:mod:`afstik.progress`).
    """
    p.add_argument(
        "--report",
        action="store_true",
        help="also write report.html, a self-contained page of the results (afstik[report])",
    )
    if quiet:
        p.add_argument("--quiet", action="store_true", help="no progress lines and no bar")
