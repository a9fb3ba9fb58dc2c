"""The ``afstik`` command line.

    afstik run --robot planar2 --method rrbsi-afstik --out runs/demo
    afstik run --robot panda --task position --out runs/panda   (needs afstik[robots])
    afstik run --config experiment.toml --noise-std 0.001
    afstik batch --config sweep.json --out runs/sweep
    afstik batch --set duration=10 --grid method=cik;rrbsi-afstik \
                 --runs 100 --uniform q0=-0.1,2.7:0.1,3.0 --out runs/sweep
    afstik reproduce --out results
    afstik robustness --out robustness
    afstik rules

Bad input ends with one line on stderr and exit code 2, never a traceback.
A run that diverges writes what it computed, says so and exits with 1.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from afstik.controllers import METHODS, make_controller
from afstik.errors import AfstikError, InputError, check_choice, check_positive
from afstik.experiments import EXPERIMENTS
from afstik.fast import BACKENDS
from afstik.fuzzy.inference import TNORMS
from afstik.fuzzy.supervisor import KD_MODES
from afstik.inverse import INVERSES, make_inverse
from afstik.kinematics import ROBOTS
from afstik.parsing import parse_number, parse_vector
from afstik.trajectories import TRAJECTORIES, make_trajectory

__all__ = ["main", "build_parser", "parse_number", "parse_vector"]

EXIT_OK, EXIT_DIVERGED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line: ``afstik: error: ...``."""

    def error(self, message):  # noqa: D102
        if message.endswith("expected one argument"):
            message += " (write a negative value as --flag=-0.1)"
        raise AfstikError(f"{self.prog}: {message}") from None

    def exit(self, status=0, message=None):  # noqa: D102
        if message:
            sys.stderr.write(message)
        raise SystemExit(status)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="afstik", description="Fuzzy self-tuning closed-loop inverse kinematics.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    r = sub.add_parser("run", help="simulate one method on one robot and path")
    r.add_argument(
        "--robot",
        required=True,
        help=f"one of {', '.join(ROBOTS)}, panda, ur5, or the path of a .urdf file",
    )
    r.add_argument(
        "--trajectory",
        help=f"one of {', '.join(TRAJECTORIES)} (default: the paper's path for the robot); "
        "URDF robots: figure-eight (default), butterfly, circle, line, waypoints",
    )
    r.add_argument("--method", default="rrbsi-afstik", help=f"one of {', '.join(METHODS)}")
    r.add_argument("--dt", default="0.001", help="time step in s (default 0.001)")
    r.add_argument(
        "--duration",
        help="length of the run in s (default: the paper's, or one period of the path)",
    )
    r.add_argument("--kp", help="fixed Kp of cik (default 450) or csosm-aik (default 450)")
    r.add_argument("--kd", help="fixed Kd of cik (default 450) or csosm-aik (default 200)")
    r.add_argument("--inverse", default="dls", help=f"one of {', '.join(INVERSES)} (default dls)")
    r.add_argument("--dls-eps", default="0.05", help="DLS threshold on sigma_min (default 0.05)")
    r.add_argument("--dls-lambda-max", default="0.05", help="DLS largest damping (default 0.05)")
    r.add_argument("--q0", help="initial joints in rad, e.g. 0,0.9*pi (default: the paper's)")
    r.add_argument("--phi", default="0", help="desired phi in rad for pose tasks (default 0)")
    r.add_argument("--tnorm", default="product", help=f"one of {', '.join(TNORMS)}")
    r.add_argument("--kp-range", default="1,1000", help="fuzzy Kp universe min,max (1/s^2)")
    r.add_argument("--kd-range", default="1,1000", help="fuzzy Kd universe min,max (1/s)")
    r.add_argument("--input-range", default="0.1", help="fuzzy input half-width r (task units)")
    r.add_argument(
        "--kd-mode",
        default="paper",
        help=f"one of {', '.join(KD_MODES)}; critical (kd = 2 sqrt(kp)) is an extension",
    )
    r.add_argument(
        "--error-bound", default="10", help="|e| beyond which a run counts as diverged (default 10)"
    )
    g = r.add_argument_group("URDF robots (panda, ur5, PATH.urdf; needs afstik[robots])")
    g.add_argument("--frame", help="task frame (default panda_hand_tcp, tool0, or the last frame)")
    g.add_argument(
        "--task", help="position (default), pose, or a subset of x,y,z,rx,ry,rz such as x,y,z,rz"
    )
    g.add_argument("--waypoints", help="CSV file of t,x,y,z rows (s, m) for --trajectory waypoints")
    g.add_argument(
        "--plane-origin",
        help="x,y,z in m of the path's centre (default: the path starts at the frame at q0)",
    )
    g.add_argument(
        "--plane-rpy",
        help="roll,pitch,yaw in rad of the path's plane (default 0,-pi/2,0: u = z up, v = y)",
    )
    g.add_argument("--size", help="main size of the path in m (default 0.2; circle radius 0.1)")
    g.add_argument("--period", help="period of the path in s (default 10; butterfly 12*pi)")
    g.add_argument(
        "--limits",
        help="joint limits from the URDF: enforce (default: clamp, each clamp recorded), "
        "avoid (null-space avoidance) or off",
    )
    g.add_argument(
        "--nullspace", help="secondary task for redundant robots: none (default), centring, limits"
    )
    g.add_argument(
        "--nullspace-gains",
        help="KP,KD of the null-space task in 1/s^2, 1/s (default 25,10 centring; 100,10 limits)",
    )
    g.add_argument(
        "--tool-offset",
        help="dx,dy,dz in m (task-frame axes): an unknown tool on the real robot; the "
        "controller keeps the nominal model and x_e is measured at the tool tip",
    )
    g.add_argument(
        "--limit-margin",
        help="fraction of each joint range where limit avoidance pushes (default 0.1)",
    )
    r.add_argument(
        "--backend",
        default="auto",
        help="auto (default: compiled when possible), fast (compiled) or python (readable)",
    )
    r.add_argument("--out", required=True, help="output folder")
    _add_uncertainty_flags(r)
    _make_config_aware(r)

    b = sub.add_parser(
        "batch",
        help="many runs in one call (sweeps); per-run metrics and status",
        description=(
            "Simulate a sweep of scenarios. --config reads a JSON sweep (keys base, grid, "
            "random, runs; see afstik.batch); the flags add to it: --set KEY=VALUE sets a "
            "base field, --grid KEY=V1;V2;... sweeps a field, --runs N with --uniform "
            "KEY=LOW:HIGH draws N uniform samples per grid point (vectors as 0,0.9*pi). "
            "Writes summary.json, runs.json and runs.csv; exit code 0 even if some runs "
            "diverged (the summary counts each status)."
        ),
    )
    b.add_argument("--config", help="JSON sweep file")
    b.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    b.add_argument("--grid", action="append", default=[], metavar="KEY=V1;V2")
    b.add_argument("--uniform", action="append", default=[], metavar="KEY=LOW:HIGH")
    b.add_argument("--runs", help="random samples per grid point (with --uniform)")
    b.add_argument("--seed", default="0", help="seed of the random samples (default 0)")
    b.add_argument("--timeseries", action="store_true", help="also write every run's time series")
    b.add_argument("--backend", default="auto", help="auto (default), fast or python")
    b.add_argument("--out", required=True, help="output folder")

    rp = sub.add_parser("reproduce", help="the paper's two experiments, tables and figures")
    rp.add_argument("--out", required=True, help="output folder")
    rp.add_argument("--dt", default="0.001", help="time step in s (default 0.001)")
    rp.add_argument("--duration", help="shorten both experiments to this many s (quick look)")
    rp.add_argument(
        "--save-timeseries",
        action="store_true",
        help="also write every run's timeseries.csv and metrics.json",
    )
    rp.add_argument("--quiet", action="store_true", help="no progress lines")
    rp.add_argument("--backend", default="auto", help="auto (default), fast or python")

    sub.add_parser("rules", help="print the paper's rule tables (Tables 1-3) as Markdown")
    _add_robustness_parser(sub)
    return p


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
    method = check_choice("--method", a.method, METHODS)
    check_choice("--inverse", a.inverse, INVERSES)
    tnorm = check_choice("--tnorm", a.tnorm, TNORMS)
    kd_mode = check_choice("--kd-mode", a.kd_mode, KD_MODES)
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
        "tnorm": tnorm,
        "kd_mode": kd_mode,
        "kp_range": _gain_range("--kp-range", a.kp_range),
        "kd_range": _gain_range("--kd-range", a.kd_range),
        "input_range": check_positive(
            "--input-range", parse_number("--input-range", a.input_range)
        ),
    }
    bound = check_positive("--error-bound", parse_number("--error-bound", a.error_bound))
    return kwargs, bound


def simulate_and_save(out: Path, controller, trajectory, q0, **kwargs):
    """Run :func:`afstik.simulate` and write its files into ``out``, whatever happens.

    Returns ``(result, elapsed_s, exit_code)``; ``exit_code`` is None for a
    finished run, :data:`EXIT_DIVERGED` after a divergence and
    :data:`EXIT_INTERRUPTED` after Ctrl-C (the samples finished so far are saved
    and the message says where).
    """
    from afstik.simulator import SimulationInterrupted, simulate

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
    if res.status != "ok":
        print(f"afstik: run diverged ({res.reason}); partial results in {out}", file=sys.stderr)
        return res, elapsed, EXIT_DIVERGED
    return res, elapsed, None


def cmd_run(a) -> int:
    from afstik.cli_robots import ROBOT_ONLY_FLAGS, cmd_run_robot
    from afstik.simulator import sample_times

    _resolve_run_args(a)
    if a.robot not in ROBOTS:
        if a.robot not in ("panda", "ur5") and not (
            a.robot.lower().endswith(".urdf") or Path(a.robot).is_file()
        ):
            raise InputError(
                "--robot", a.robot, "planar2, planar3, panda, ur5, or the path of a .urdf file"
            )
        for dest, default in _UNCERTAINTY_DEFAULTS.items():
            if getattr(a, dest) != default:
                raise InputError(
                    "--" + dest.replace("_", "-"),
                    getattr(a, dest),
                    "only with the planar robots (planar2, planar3)",
                )
        for dest in ("link_errors", "joint_offsets"):
            if getattr(a, dest):
                raise InputError(
                    "--" + dest.replace("_", "-"),
                    getattr(a, dest),
                    "only with the planar robots (planar2, planar3)",
                )
        return cmd_run_robot(a)
    for flag in ROBOT_ONLY_FLAGS:
        if getattr(a, flag) is not None:
            raise InputError(
                "--" + flag.replace("_", "-"),
                getattr(a, flag),
                "only with URDF robots (panda, ur5, PATH.urdf)",
            )
    robot = check_choice("--robot", a.robot, ROBOTS)
    opts, bound = controller_options(a)
    method, tnorm, kd_mode = opts["method"], opts["tnorm"], opts["kd_mode"]
    exp = EXPERIMENTS[robot]
    traj_name = check_choice("--trajectory", a.trajectory or exp.trajectory, TRAJECTORIES)
    arm = exp.kinematics()
    dt = check_positive("--dt", parse_number("--dt", a.dt))
    q0 = parse_vector("--q0", a.q0, arm.n_joints) if a.q0 else np.array(exp.q0)
    traj = make_trajectory(traj_name, arm.n_axes, phi=parse_number("--phi", a.phi))
    if a.duration is not None:
        duration = check_positive("--duration", parse_number("--duration", a.duration))
    else:
        duration = exp.duration if traj_name == exp.trajectory else traj.period
    unc = _uncertainty_from_args(a, arm)
    plant, model = _plant_and_model(unc, arm)
    out = _check_out_dir("--out", a.out)
    ctrl = make_controller(model=model, **opts)
    noise = unc.noise(len(sample_times(dt, duration)), arm.n_axes)
    with np.errstate(all="ignore"), _true_robot_context(plant, arm):
        res, elapsed, code = simulate_and_save(
            out,
            ctrl,
            traj,
            q0,
            dt=dt,
            duration=duration,
            error_bound=bound,
            plant=plant,
            noise=noise,
            meta={"tnorm": tnorm, "kd_mode": kd_mode, "uncertainty": unc.to_dict()},
            backend=check_choice("--backend", a.backend, BACKENDS),
        )
    if code is not None:
        return code
    met = res.metrics()
    iae = ", ".join(f"{ax} {v:.4g}" for ax, v in met["IAE"].items())
    print(
        f"{robot} {traj_name} {method}: {res.n_samples} samples in {elapsed:.2f} s; "
        f"IAE {iae}; results in {out}"
    )
    return EXIT_OK


def cmd_reproduce(a) -> int:
    from afstik.experiments import reproduce

    dt = check_positive("--dt", parse_number("--dt", a.dt))
    say = None if a.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    backend = check_choice("--backend", a.backend, BACKENDS)
    duration = (
        check_positive("--duration", parse_number("--duration", a.duration)) if a.duration else None
    )
    out = _check_out_dir("--out", a.out)
    try:
        reproduce(
            out,
            dt=dt,
            duration=duration,
            progress=say,
            save_timeseries=a.save_timeseries,
            backend=backend,
        )
    except KeyboardInterrupt:
        from afstik.io import remove_stale_temp_files

        remove_stale_temp_files(out)
        done = sorted(p.name for p in Path(out).glob("*") if p.is_file())
        print(
            f"afstik: interrupted; {len(done)} finished files are in {out}"
            + (f" ({', '.join(done)})" if done else ""),
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    print(f"tables, figures and notes written to {out}")
    return EXIT_OK


def _batch_value(field: str, text: str):
    """A flag value: JSON if it parses (numbers, lists, strings), else numbers with pi."""
    import json

    text = text.strip()
    try:
        return json.loads(text)
    except ValueError:
        pass
    if any(ch.isdigit() for ch in text) or "pi" in text:
        try:
            v = parse_vector(field, text)
            return float(v[0]) if v.size == 1 and "," not in text else v.tolist()
        except InputError:
            pass
    return text


def _key_value(flag: str, item: str) -> tuple[str, str]:
    key, sep, value = item.partition("=")
    if not sep or not key.strip():
        raise InputError(flag, item, "KEY=VALUE")
    return key.strip(), value


def batch_config(a) -> dict:
    """The sweep description from ``--config`` and the flags (flags win)."""
    import json

    config: dict = {}
    if a.config:
        try:
            config = json.loads(Path(a.config).read_text(encoding="utf-8"))
        except OSError as exc:
            raise InputError("--config", a.config, f"a readable file ({exc.strerror})") from None
        except ValueError as exc:
            raise InputError("--config", a.config, f"valid JSON ({exc})") from None
        if not isinstance(config, dict):
            raise InputError("--config", a.config, "a JSON object")
    base = dict(config.get("base", {}))
    for item in a.set:
        k, v = _key_value("--set", item)
        base[k] = _batch_value(f"--set {k}", v)
    if base:
        config["base"] = base
    grid = dict(config.get("grid", {}))
    for item in a.grid:
        k, v = _key_value("--grid", item)
        grid[k] = [_batch_value(f"--grid {k}", p) for p in v.split(";")]
    if grid:
        config["grid"] = grid
    if a.uniform or a.runs:
        rnd = dict(config.get("random", {}))
        uni = dict(rnd.get("uniform", {}))
        for item in a.uniform:
            k, v = _key_value("--uniform", item)
            lo, sep, hi = v.partition(":")
            if not sep:
                raise InputError("--uniform", item, "KEY=LOW:HIGH, e.g. q0=-0.1,2.7:0.1,3.0")
            uni[k] = [_batch_value(f"--uniform {k}", lo), _batch_value(f"--uniform {k}", hi)]
        rnd["uniform"] = uni
        if a.runs:
            runs = parse_number("--runs", a.runs)
            if runs != int(runs) or runs < 1:
                raise InputError("--runs", a.runs, "a whole number >= 1")
            rnd["runs"] = int(runs)
        seed = parse_number("--seed", a.seed)
        if seed != int(seed):
            raise InputError("--seed", a.seed, "an integer")
        rnd["seed"] = int(seed)
        config["random"] = rnd
    return config


def cmd_batch(a) -> int:
    from afstik.batch import expand, run_batch, write_batch

    backend = check_choice("--backend", a.backend, BACKENDS)
    config = batch_config(a)
    scenarios = expand(config)
    res = run_batch(scenarios, timeseries=a.timeseries, backend=backend)
    write_batch(res, a.out, config=config)
    counts = ", ".join(f"{v} {k}" for k, v in sorted(res.counts.items()))
    print(
        f"{len(res.runs)} runs ({counts}) in {res.elapsed_s:.2f} s, "
        f"{res.steps_per_s:.3g} robot-steps/s; results in {a.out}"
    )
    return EXIT_OK


def cmd_rules(a) -> int:
    from afstik.fuzzy.rulebases import RULE_TABLES

    for t in RULE_TABLES.values():
        print(f"**{t.title}** ({t.n_rules} rules)\n")
        print(t.to_markdown() + "\n")
    return EXIT_OK


# -- issue 5: experiment files, plant vs model, the robustness study --------
# Kept apart from the commands above so that other branches' edits merge cleanly.

_RUN_DEFAULTS: dict = {}
_RUN_REQUIRED: set = set()


def _add_uncertainty_flags(r) -> None:
    g = r.add_argument_group(
        "plant vs model",
        "the true robot and the measurement may differ from the controller's nominal model",
    )
    g.add_argument(
        "--config",
        help="TOML or JSON experiment file; keys are these long flags without the dashes "
        "(see afstik.config); flags given here override the file",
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


def _make_config_aware(r) -> None:
    """Unset flags parse as None, so an experiment file can fill them; defaults come last."""
    for action in r._actions:
        if not action.option_strings or action.dest in ("help", "config"):
            continue
        _RUN_DEFAULTS[action.dest] = action.default
        if action.required:
            _RUN_REQUIRED.add(action.dest)
            action.required = False
        action.default = None


_UNCERTAINTY_DEFAULTS = {
    "tool_extension": "0",
    "jacobian_error": "0",
    "noise_std": "0",
    "seed": "0",
}


def _resolve_run_args(a) -> None:
    """Fill ``a`` in place: command-line flags, then the --config file, then the defaults."""
    from afstik.config import check_lengths, load_config, robot_joints, to_flag_text

    given = {d for d, v in vars(a).items() if v is not None and d != "command"}
    file_values = load_config(a.config) if a.config else {}
    sources, from_file = {}, {}
    for key, value in file_values.items():
        dest = key.replace("-", "_")
        if dest not in given:
            setattr(a, dest, to_flag_text(value))
            sources[key] = f"{a.config}: {key}"
            from_file[key] = value
    for dest in sorted(_RUN_REQUIRED):
        if getattr(a, dest, None) is None:
            flag = dest.replace("_", "-")
            raise AfstikError(
                f"--{flag} is required: give it on the command line or as {flag} in a --config file"
            )
    for dest, default in {**_RUN_DEFAULTS, **_UNCERTAINTY_DEFAULTS}.items():
        if getattr(a, dest, None) is None:
            setattr(a, dest, default)
    check_lengths(from_file, sources, robot_joints(a.robot))


def _uncertainty_from_args(a, arm):
    from afstik.uncertainty import Uncertainty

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


def _plant_and_model(unc, arm):
    """The true robot (``arm`` itself when its kinematics are exact) and the controller's model."""
    plant = unc.plant(arm) if unc.changes_plant else arm
    return plant, unc.model(arm)


class _true_robot_context:
    """Say that an unreachable path was checked on the true robot, not the model."""

    def __init__(self, plant, nominal):
        self.plant, self.nominal = plant, nominal

    def __enter__(self):
        return self

    def __exit__(self, kind, exc, tb):
        from afstik.errors import UnreachablePathError

        if isinstance(exc, UnreachablePathError) and self.plant is not self.nominal:
            raise AfstikError(
                f"{exc} (checked on the true robot: {self.plant.describe()}; "
                f"the model has links {', '.join(f'{v:g}' for v in self.nominal.a)} m)"
            ) from None
        return False


def _check_out_dir(field: str, path) -> Path:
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
    return out


def _add_robustness_parser(sub) -> None:
    rb = sub.add_parser(
        "robustness",
        help="all five methods over the named robustness scenarios: table and figures",
    )
    rb.add_argument("--out", help="output folder (required unless --list)")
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
    rb.add_argument("--dt", default="0.001", help="time step in s (default 0.001)")
    rb.add_argument("--no-figures", action="store_true", help="skip the figures")
    rb.add_argument("--quiet", action="store_true", help="no progress lines")
    rb.add_argument("--list", action="store_true", help="describe the scenarios and exit")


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


def cmd_robustness(a) -> int:
    from afstik.robustness import run_study
    from afstik.scenarios import SCENARIOS, describe_scenarios

    if a.list:
        print(describe_scenarios())
        return EXIT_OK
    if a.out is None:
        raise AfstikError("--out is required (or give --list)")
    scenarios = _names("--scenarios", a.scenarios, SCENARIOS)
    methods = _names("--methods", a.methods, METHODS)
    dt = check_positive("--dt", parse_number("--dt", a.dt))
    duration = None
    if a.duration is not None:
        duration = check_positive("--duration", parse_number("--duration", a.duration))
        from afstik.simulator import sample_times

        sample_times(dt, duration)  # rejects a duration shorter than one step now
    out = _check_out_dir("--out", a.out)
    say = None if a.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    summary = run_study(
        out,
        scenarios=scenarios,
        methods=methods,
        dt=dt,
        duration=duration,
        figures=not a.no_figures,
        progress=say,
    )
    counts = ", ".join(f"{v} {k}" for k, v in summary["counts"].items() if v)
    if summary["interrupted"]:
        print(
            f"afstik: interrupted; {summary['finished']} of {summary['planned']} runs finished "
            f"({counts}), saved in {out}",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    print(f"robustness study: {summary['finished']} runs ({counts}); table and figures in {out}")
    return EXIT_OK


COMMANDS = {
    "run": cmd_run,
    "reproduce": cmd_reproduce,
    "rules": cmd_rules,
    "batch": cmd_batch,
    "robustness": cmd_robustness,
}


def main(argv=None) -> int:
    """Entry point; returns the exit code."""
    try:
        args = build_parser().parse_args(argv)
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


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
