"""``afstik run``: one method on one robot and path.

    afstik run --robot planar2 --method rrbsi-afstik --out runs/demo
    afstik run --config experiment.toml --noise-std 0.001

The planar arms run here; URDF robots (``panda``, ``ur5``, ``PATH.urdf``) in
:mod:`afstik.cli.run_robot`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from afstik.cli import export as bags
from afstik.cli import options as opt
from afstik.cli import plant as plant_opts
from afstik.cli import run_robot
from afstik.cli.common import EXIT_OK, simulate_and_save
from afstik.controllers import METHODS, make_controller
from afstik.errors import AfstikError, InputError, check_choice, check_positive
from afstik.kinematics import ROBOTS
from afstik.parsing import parse_number, parse_vector
from afstik.paths.planar import TRAJECTORIES, make_trajectory
from afstik.studies.experiments import EXPERIMENTS

__all__ = ["NAME", "add_parser", "cmd"]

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
    r.add_argument("--method", default="rrbsi-afstik", help=f"one of {', '.join(METHODS)}")
    opt.add_dt(r)
    r.add_argument(
        "--duration",
        help="length of the run in s (default: the paper's, or one period of the path)",
    )
    opt.add_gain_flags(r)
    opt.add_inverse_flags(r)
    r.add_argument("--q0", help="initial joints in rad, e.g. 0,0.9*pi (default: the paper's)")
    r.add_argument("--phi", default="0", help="desired phi in rad for pose tasks (default 0)")
    opt.add_fuzzy_flags(r)
    r.add_argument(
        "--error-bound", default="10", help="|e| beyond which a run counts as diverged (default 10)"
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


def _planar_only(a) -> None:
    """Refuse the "plant vs model" flags for URDF robots."""
    for dest, default in opt.UNCERTAINTY_DEFAULTS.items():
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


def cmd(a) -> int:
    """Run ``afstik run``; returns the exit code."""
    from afstik.sim.simulator import sample_times

    opt.resolve_run_args(a)
    bags.check_bag_flags(a)
    if a.robot not in ROBOTS:
        if a.robot not in ("panda", "ur5") and not (
            a.robot.lower().endswith(".urdf") or Path(a.robot).is_file()
        ):
            raise InputError(
                "--robot", a.robot, "planar2, planar3, panda, ur5, or the path of a .urdf file"
            )
        _planar_only(a)
        return run_robot.cmd(a)
    for flag in run_robot.ROBOT_ONLY_FLAGS:
        if getattr(a, flag) is not None:
            raise InputError(
                "--" + flag.replace("_", "-"),
                getattr(a, flag),
                "only with URDF robots (panda, ur5, PATH.urdf)",
            )
    robot = check_choice("--robot", a.robot, ROBOTS)
    opts, bound = opt.controller_options(a)
    method, fz_meta = opts["method"], opt.fuzzy_meta(opts)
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
    unc = opt.uncertainty_from_args(a, arm)
    plant, model = _plant_and_model(unc, arm)
    dynamics = plant_opts.make_plant(a, arm, kinematics=arm)
    if dynamics is not None and unc.changes_plant:
        raise InputError(
            "--plant", "mujoco", "kinematic with --link-errors, --tool-extension or --joint-offsets"
        )
    out = opt.check_out_dir("--out", a.out)
    ctrl = make_controller(model=model, **opts)
    actuators, delay = opt.actuators_from_args(a, arm.n_joints)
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
            plant=dynamics or plant,
            noise=noise,
            meta={**fz_meta, "uncertainty": unc.to_dict()},
            backend=opt.backend(a),
            actuators=actuators,
            delay_steps=delay,
        )
    if code is not None:
        return code
    met = res.metrics()
    iae = ", ".join(f"{ax} {v:.4g}" for ax, v in met["IAE"].items())
    torque = plant_opts.finish(a, dynamics, res)
    print(
        f"{robot} {traj_name} {method}: {res.n_samples} samples in {elapsed:.2f} s; "
        f"IAE {iae}{torque}; results in {out}"
    )
    bags.write_bag(a, out)
    return EXIT_OK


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
