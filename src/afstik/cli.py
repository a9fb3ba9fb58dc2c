"""The ``afstik`` command line.

    afstik run --robot planar2 --method rrbsi-afstik --out runs/demo
    afstik run --robot panda --task position --out runs/panda   (needs afstik[robots])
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
    r.add_argument("--out", required=True, help="output folder")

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

    sub.add_parser("rules", help="print the paper's rule tables (Tables 1-3) as Markdown")
    return p


def _gain_range(flag: str, text: str) -> tuple[float, float]:
    lo, hi = parse_vector(flag, text, 2).tolist()
    if not 0 < lo < hi:
        raise InputError(flag, text, "min,max with 0 < min < max")
    return lo, hi


def _choice(field, value, choices):
    if value not in choices:
        raise InputError(field, value, "one of " + ", ".join(choices))
    return value


def cmd_run(a) -> int:
    from afstik.cli_robots import ROBOT_ONLY_FLAGS, cmd_run_robot
    from afstik.simulator import simulate

    if a.robot not in ROBOTS:
        return cmd_run_robot(a)
    for flag in ROBOT_ONLY_FLAGS:
        if getattr(a, flag) is not None:
            raise InputError(
                "--" + flag.replace("_", "-"),
                getattr(a, flag),
                "only with URDF robots (panda, ur5, PATH.urdf)",
            )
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
    ctrl = make_controller(
        method,
        arm,
        inverse,
        kp=kp,
        kd=kd,
        tnorm=tnorm,
        kd_mode=kd_mode,
        kp_range=_gain_range("--kp-range", a.kp_range),
        kd_range=_gain_range("--kd-range", a.kd_range),
        input_range=check_positive("--input-range", parse_number("--input-range", a.input_range)),
    )
    t0 = time.perf_counter()
    res = simulate(
        ctrl,
        traj,
        q0,
        dt=dt,
        duration=duration,
        error_bound=bound,
        meta={"tnorm": tnorm, "kd_mode": kd_mode},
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
    duration = (
        check_positive("--duration", parse_number("--duration", a.duration)) if a.duration else None
    )
    reproduce(a.out, dt=dt, duration=duration, progress=say, save_timeseries=a.save_timeseries)
    print(f"tables, figures and notes written to {a.out}")
    return EXIT_OK


def cmd_rules(a) -> int:
    from afstik.fuzzy.rulebases import RULE_TABLES

    for t in RULE_TABLES.values():
        print(f"**{t.title}** ({t.n_rules} rules)\n")
        print(t.to_markdown() + "\n")
    return EXIT_OK


COMMANDS = {"run": cmd_run, "reproduce": cmd_reproduce, "rules": cmd_rules}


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
