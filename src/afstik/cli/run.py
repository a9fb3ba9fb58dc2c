"""``afstik run``: one method on one robot and path.

    afstik run --robot planar2 --method rrbsi-afstik --out runs/demo
    afstik run --config experiment.toml --noise-std 0.001

The flags, the ``--config`` file and the defaults make one
[`RunSpec`][afstik.spec.run.RunSpec] ([`run_args`][afstik.cli.run.run_args]), which
[`afstik.spec.build.build_run`][afstik.spec.build.build_run] turns into the run. ``OUT/run.toml``
holds the resolved spec: ``afstik run --config OUT/run.toml --out OUT2`` repeats the
run. The URDF robots' flags and defaults (``panda``, ``ur5``, ``PATH.urdf``)
are in [`afstik.cli.run_robot`][afstik.cli.run_robot].
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import NamedTuple

import numpy as np

from afstik.cli import export as bags
from afstik.cli import options as opt
from afstik.cli import plant as plant_opts
from afstik.cli import run_robot
from afstik.cli.common import EXIT_OK, simulate_and_save
from afstik.constraints.distance import scene_of
from afstik.controllers import METHODS
from afstik.errors import AfstikError, InputError
from afstik.io import write_text
from afstik.kinematics import ROBOTS, PlanarArm
from afstik.paths.planar import TRAJECTORIES
from afstik.spec.build import BuiltRun, build_run
from afstik.spec.config import RUN_SCHEMA, check_value, load_config
from afstik.spec.defaults import DEFAULTS
from afstik.spec.run import RunSpec

__all__ = ["NAME", "add_parser", "cmd", "run_args", "RunArgs"]

NAME = "run"


def add_parser(sub) -> argparse.ArgumentParser:
    """Add ``afstik run`` to the subparsers ``sub``."""
    r = sub.add_parser(NAME, help="simulate one method on one robot and path")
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
    r.add_argument(
        "--method", help=f"one of {', '.join(METHODS)} (default {DEFAULTS['run.method']})"
    )
    opt.add_dt(r)
    r.add_argument(
        "--duration",
        help="length of the run in s (default: the paper's, or one period of the path)",
    )
    opt.add_gain_flags(r)
    opt.add_inverse_flags(r)
    r.add_argument("--q0", help="initial joints in rad, e.g. 0,0.9*pi (default: the paper's)")
    r.add_argument("--phi", help="desired phi in rad for pose tasks (default 0)")
    opt.add_fuzzy_flags(r)
    r.add_argument(
        "--error-bound",
        help=f"|e| beyond which a run counts as diverged (default {DEFAULTS['run.error_bound']:g})",
    )
    run_robot.add_urdf_flags(r)
    opt.add_backend(
        r, help="auto (default: compiled when possible), fast (compiled) or python (readable)"
    )
    opt.add_out(r)
    opt.add_uncertainty_flags(r)
    plant_opts.add_plant_flags(r)
    opt.add_actuator_flags(r)
    bags.add_bag_flags(r)
    opt.make_config_aware(r)
    return r


class RunArgs(NamedTuple):
    """What ``afstik run``'s flags say: the run spec, the names the user gave, the outputs.

    ``names`` maps each experiment-file key that was set to how it was
    written (``"--dt"``, ``"exp.toml: dt"``), for error messages.
    """

    spec: RunSpec
    names: dict
    out: str
    video: str | None
    bag_out: str | None = None


def run_args(a: argparse.Namespace, prog: str = "afstik run") -> RunArgs:
    """The run spec of the flags ``a``: command line, then ``--config``, then the defaults.

    Every value is parsed and checked once, by
    [`afstik.spec.config.check_value`][afstik.spec.config.check_value] (the flag's text or the
    file's value), and named as the user wrote it.
    """
    values, names = {}, {}
    if a.config:
        for key, v in load_config(a.config).items():
            values[key], names[key] = v, f"{a.config}: {key}"
    for dest, text in vars(a).items():
        key = dest.replace("_", "-")
        if text is None or key == "config" or key not in RUN_SCHEMA:
            continue
        if key == "supervisor":
            from afstik.fuzzy import formats

            values[key] = formats.load(text)
        elif key == "scene":
            from afstik.scene.file import read_scene
            from afstik.spec.config import scene_tables

            values[key] = scene_tables(read_scene(text))
        else:
            values[key] = check_value(f"--{key}", RUN_SCHEMA[key], text)
        names[key] = f"--{key}"
    for dest in sorted(opt.REQUIRED[prog]):
        flag = dest.replace("_", "-")
        if flag not in values:
            raise AfstikError(
                f"--{flag} is required: give it on the command line or as {flag} in a --config file"
            )
    # --bag is the recorded path with trajectory bag, otherwise where to export the run
    bag_out = None if values.get("trajectory") == "bag" else values.pop("bag", None)
    spec = RunSpec.from_config(values)
    return RunArgs(spec, names, values["out"], values.get("video"), bag_out)


def _check_video(args: RunArgs, run: BuiltRun) -> None:
    """``--video`` only with the MuJoCo plant, ending in .mp4, with OpenGL available."""
    if args.video is None:
        return
    name = args.names["video"]
    if run.dynamics is None:
        raise InputError(name, args.video, "only with --plant mujoco")
    if Path(args.video).suffix.lower() != ".mp4":
        raise InputError(name, args.video, "a file name ending in .mp4")
    from afstik.plants.video import probe_gl

    probe_gl()


def cmd(a) -> int:
    """Run ``afstik run``; returns the exit code."""
    args = run_args(a)
    run = build_run(args.spec, args.names)
    _check_video(args, run)
    bags.check_bag_out(args.names.get("bag", "--bag"), args.bag_out)
    out = opt.check_out_dir(args.names["out"], args.out)
    write_text(out / "run.toml", args.spec.to_toml())
    with np.errstate(all="ignore"), _true_robot_context(run.plant, run.kinematics):
        res, elapsed, code = simulate_and_save(
            out, run.controller, run.trajectory, run.q0, meta=run.meta, **run.simulate_kwargs()
        )
    if code is not None:
        return code
    torque = plant_opts.finish(args.video, run.dynamics, res, scene_of(run.controller))
    if run.limits is not None:
        run_robot.report(run, res, elapsed, out, torque)
    else:
        iae = ", ".join(f"{ax} {v:.4g}" for ax, v in res.metrics()["IAE"].items())
        print(
            f"{args.spec.robot} {run.trajectory_name} {args.spec.method}: {res.n_samples} "
            f"samples in {elapsed:.2f} s; IAE {iae}{torque}; results in {out}"
        )
    bags.write_bag(args.bag_out, out)
    return EXIT_OK


class _true_robot_context:
    """Say that an unreachable path was checked on the true robot, not the model."""

    def __init__(self, plant, nominal):
        self.plant, self.nominal = plant, nominal

    def __enter__(self):
        return self

    def __exit__(self, kind, exc, tb):
        from afstik.errors import UnreachablePathError

        planar = isinstance(self.nominal, PlanarArm)
        if isinstance(exc, UnreachablePathError) and planar and self.plant is not self.nominal:
            raise AfstikError(
                f"{exc} (checked on the true robot: {self.plant.describe()}; "
                f"the model has links {', '.join(f'{v:g}' for v in self.nominal.a)} m)"
            ) from None
        return False
