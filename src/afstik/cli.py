"""The ``afstik`` command line.

    afstik run --robot planar2 --method rrbsi-afstik --out runs/demo
    afstik batch --config sweep.json --out runs/sweep
    afstik batch --set duration=10 --grid method=cik;rrbsi-afstik \
                 --runs 100 --uniform q0=-0.1,2.7:0.1,3.0 --out runs/sweep
    afstik reproduce --out results
    afstik rules

Bad input ends with one line on stderr and exit code 2, never a traceback.
A run that diverges writes what it computed, says so and exits with 1.
"""

from __future__ import annotations

import argparse
import ast
import math
import operator
import sys
import time
from pathlib import Path

import numpy as np

from afstik.controllers import METHODS, make_controller
from afstik.errors import AfstikError, InputError, check_positive
from afstik.experiments import EXPERIMENTS
from afstik.fast import BACKENDS
from afstik.fuzzy.inference import TNORMS
from afstik.fuzzy.supervisor import KD_MODES
from afstik.inverse import INVERSES, make_inverse
from afstik.kinematics import ROBOTS
from afstik.trajectories import TRAJECTORIES, make_trajectory

__all__ = ["main", "build_parser", "parse_number", "parse_vector"]

EXIT_OK, EXIT_DIVERGED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line: ``afstik: error: ...``."""

    def error(self, message):  # noqa: D102
        raise AfstikError(f"{self.prog}: {message}") from None

    def exit(self, status=0, message=None):  # noqa: D102
        if message:
            sys.stderr.write(message)
        raise SystemExit(status)


_OPS = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.USub: operator.neg,
    ast.UAdd: operator.pos,
}


def parse_number(field: str, text: str) -> float:
    """A finite number; accepts ``pi`` and + - * / (e.g. ``0.9*pi``, ``-pi/2``)."""

    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](ev(node.left), ev(node.right))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](ev(node.operand))
        raise ValueError

    text = str(text).strip()
    try:
        value = ev(ast.parse(text.replace("π", "pi"), mode="eval"))
    except (SyntaxError, ValueError, ZeroDivisionError, OverflowError, RecursionError):
        raise InputError(field, text, "a finite number, optionally with pi, e.g. 0.9*pi") from None
    if not math.isfinite(value):
        raise InputError(field, text, "a finite number")
    return value


def parse_vector(field: str, text: str, length: int | None = None) -> np.ndarray:
    """Comma-separated numbers (see :func:`parse_number`), e.g. ``0,0.9*pi``."""
    parts = [p for p in str(text).split(",")]
    if any(not p.strip() for p in parts):
        raise InputError(field, text, "comma-separated finite numbers, e.g. 0,0.9*pi")
    vals = np.array([parse_number(field, p) for p in parts])
    if length is not None and vals.size != length:
        raise InputError(field, text, f"exactly {length} comma-separated numbers")
    return vals


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="afstik", description="Fuzzy self-tuning closed-loop inverse kinematics.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    r = sub.add_parser("run", help="simulate one method on one robot and path")
    r.add_argument("--robot", required=True, help=f"one of {', '.join(ROBOTS)}")
    r.add_argument(
        "--trajectory",
        help=f"one of {', '.join(TRAJECTORIES)} (default: the paper's path for the robot)",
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
    r.add_argument(
        "--kd-mode",
        default="paper",
        help=f"one of {', '.join(KD_MODES)}; critical (kd = 2 sqrt(kp)) is an extension",
    )
    r.add_argument(
        "--error-bound", default="10", help="|e| beyond which a run counts as diverged (default 10)"
    )
    r.add_argument(
        "--backend",
        default="auto",
        help="auto (default: compiled when possible), fast (compiled) or python (readable)",
    )
    r.add_argument("--out", required=True, help="output folder")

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
    rp.add_argument(
        "--save-timeseries",
        action="store_true",
        help="also write every run's timeseries.csv and metrics.json",
    )
    rp.add_argument("--quiet", action="store_true", help="no progress lines")
    rp.add_argument("--backend", default="auto", help="auto (default), fast or python")

    sub.add_parser("rules", help="print the paper's rule tables (Tables 1-3) as Markdown")
    return p


def _choice(field, value, choices):
    if value not in choices:
        raise InputError(field, value, "one of " + ", ".join(choices))
    return value


def cmd_run(a) -> int:
    from afstik.simulator import simulate

    robot = _choice("--robot", a.robot, ROBOTS)
    method = _choice("--method", a.method, METHODS)
    exp = EXPERIMENTS[robot]
    traj_name = _choice("--trajectory", a.trajectory or exp.trajectory, TRAJECTORIES)
    _choice("--inverse", a.inverse, INVERSES)
    tnorm = _choice("--tnorm", a.tnorm, TNORMS)
    kd_mode = _choice("--kd-mode", a.kd_mode, KD_MODES)
    arm = exp.kinematics()
    dt = check_positive("--dt", parse_number("--dt", a.dt))
    q0 = parse_vector("--q0", a.q0, arm.n_joints) if a.q0 else np.array(exp.q0)
    traj = make_trajectory(traj_name, arm.n_axes, phi=parse_number("--phi", a.phi))
    if a.duration is not None:
        duration = check_positive("--duration", parse_number("--duration", a.duration))
    else:
        duration = exp.duration if traj_name == exp.trajectory else traj.period
    kp = check_positive("--kp", parse_number("--kp", a.kp)) if a.kp else None
    kd = check_positive("--kd", parse_number("--kd", a.kd)) if a.kd else None
    inverse = make_inverse(
        a.inverse,
        eps=check_positive("--dls-eps", parse_number("--dls-eps", a.dls_eps)),
        lambda_max=check_positive(
            "--dls-lambda-max", parse_number("--dls-lambda-max", a.dls_lambda_max)
        ),
    )
    bound = check_positive("--error-bound", parse_number("--error-bound", a.error_bound))
    ctrl = make_controller(method, arm, inverse, kp=kp, kd=kd, tnorm=tnorm, kd_mode=kd_mode)
    t0 = time.perf_counter()
    res = simulate(
        ctrl,
        traj,
        q0,
        dt=dt,
        duration=duration,
        error_bound=bound,
        meta={"tnorm": tnorm, "kd_mode": kd_mode},
        backend=_choice("--backend", a.backend, BACKENDS),
    )
    elapsed = time.perf_counter() - t0
    out = Path(a.out)
    res.save(out)
    met = res.metrics()
    iae = ", ".join(f"{ax} {v:.4g}" for ax, v in met["IAE"].items())
    if res.status != "ok":
        print(f"afstik: run diverged ({res.reason}); partial results in {out}", file=sys.stderr)
        return EXIT_DIVERGED
    print(
        f"{robot} {traj_name} {method}: {res.n_samples} samples in {elapsed:.2f} s; "
        f"IAE {iae}; results in {out}"
    )
    return EXIT_OK


def cmd_reproduce(a) -> int:
    from afstik.experiments import reproduce

    dt = check_positive("--dt", parse_number("--dt", a.dt))
    say = None if a.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    backend = _choice("--backend", a.backend, BACKENDS)
    reproduce(a.out, dt=dt, progress=say, save_timeseries=a.save_timeseries, backend=backend)
    print(f"tables, figures and notes written to {a.out}")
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

    backend = _choice("--backend", a.backend, BACKENDS)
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


COMMANDS = {"run": cmd_run, "batch": cmd_batch, "reproduce": cmd_reproduce, "rules": cmd_rules}


def main(argv=None) -> int:
    """Entry point; returns the exit code."""
    try:
        args = build_parser().parse_args(argv)
        return COMMANDS[args.command](args)
    except AfstikError as exc:
        print(f"afstik: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("afstik: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
