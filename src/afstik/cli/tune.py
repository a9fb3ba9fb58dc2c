"""``afstik tune``: tune every method alike with CMA-ES, judge it on held-out scenarios.

    afstik tune --method all --robot planar2 --out runs/tune
    afstik tune --method cik,rrbsi-afstik --budget 100 --objective rms --out runs/t2
    afstik tune --quick --method all --out runs/quick
    afstik tune --method all --workers 2 --out runs/tune     (needs afstik[distributed])
    afstik tune --method all --seeds 0-9 --aggregate cvar:0.2 --out study/planar2
    afstik tune --supervisor my.toml [--method rrbsi-afstik] --out runs/mine
    afstik tune --robot panda --plant mujoco --method cik,rrbsi-afstik --out runs/panda
    afstik tune --robot panda --plant mujoco --method all,pink,mink --quick --out runs/peers
    afstik tune --config runs/tune/tune.toml --out runs/again     (repeats runs/tune)

The flags, the ``--config`` file (a tune folder's ``tune.toml``) and the defaults
make one [`TuneSpec`][afstik.tuning.spec.TuneSpec] ([`tune_args`][afstik.cli.tune.tune_args]),
written into the folder as ``tune.toml``.

Rerunning into the same folder with the same settings resumes from the last
finished generation (after Ctrl-C or kill -9); with a larger ``--budget`` it
continues a finished run, as a fresh run with that budget would. See
[`afstik.tuning`][afstik.tuning].
"""

from __future__ import annotations

import argparse
import shlex
import sys

from afstik.cli import options as opt

__all__ = ["NAME", "add_parser", "cmd", "parse_methods", "parse_seeds", "tune_args"]

NAME = "tune"


def add_parser(sub) -> argparse.ArgumentParser:
    """Add ``afstik tune`` to the subparsers ``sub``."""
    from afstik.tuning.objective import OBJECTIVES
    from afstik.tuning.spaces import PEER_METHODS, TUNABLE_METHODS
    from afstik.tuning.spec import DEFAULT_AGGREGATE, DEFAULT_BUDGET, QUICK_BUDGET

    t = sub.add_parser(
        NAME,
        help="tune every method alike (CMA-ES, same budget and training scenarios); "
        "held-out results",
        description=(
            "Tune the gains (and, for the fuzzy methods, the supervisor) of each method "
            "with CMA-ES on the seeded 'train' scenarios, the same budget for every method, "
            "then run defaults and tuned settings on the held-out 'test' set and the "
            "paper's experiment. Writes best_<method>.toml, tuning.json, heldout.csv, "
            "heldout.md, convergence.png and tune.toml (the tune's settings: --config "
            "OUT/tune.toml repeats it); rerun into the same folder to resume."
        ),
    )
    t.add_argument(
        "--config",
        metavar="FILE",
        help="a tune file (a tune folder's tune.toml): its keys are these flags without the "
        "dashes; flags given here override it",
    )
    t.add_argument(
        "--method",
        help=f"comma-separated, among {', '.join(TUNABLE_METHODS)}, or all (required "
        f"without --supervisor); also the peers {', '.join(PEER_METHODS)} on a URDF robot "
        "(their task gain and joint-layer kp, kd; needs the peers extra)",
    )
    t.add_argument(
        "--robot",
        help="planar2 (default), planar3, panda, ur5 or PATH.urdf (docs/tuning.md, 'Your own arm')",
    )
    t.add_argument(
        "--task", help="a URDF robot's task: position (default) or pose (orientation kept fixed)"
    )
    t.add_argument(
        "--plant",
        help="kinematic (default) or mujoco (URDF robots: payload, friction, torque noise, "
        "torque limits and delay classes)",
    )
    t.add_argument(
        "--budget",
        help=f"objective evaluations per method (default {DEFAULT_BUDGET}; "
        f"{QUICK_BUDGET} with --quick); a larger one continues a finished --out folder",
    )
    t.add_argument("--seed", help="seed of the scenario sets and CMA-ES (default 0)")
    t.add_argument(
        "--seeds",
        help="several seeds, e.g. 0-9 or 0,2,5: one folder OUT/seed<S> each; on Dask each "
        "seed and method is its own task (replaces --seed)",
    )
    t.add_argument(
        "--objective",
        help=f"one of {', '.join(OBJECTIVES)} (default iae, on either plant; iae+clips adds "
        "10 x the share of torques the MuJoCo plant clipped)",
    )
    t.add_argument(
        "--aggregate",
        help=f"the objective over the training scenarios: {DEFAULT_AGGREGATE} (default: the "
        "mean of the worst 20 %% of the scenarios, docs/tuning.md), cvar:ALPHA (the mean of "
        "the worst ALPHA share, 0 < ALPHA <= 1), mean or max",
    )
    t.add_argument(
        "--space",
        help="the fuzzy methods' search space: full (15 parameters, default), reduced "
        "(4, as many as csosm-aik) or both; full-filtered (17), reduced-filtered (6) or "
        "both-filtered add the supervisor's filter time constants tau_in, tau_gain",
    )
    t.add_argument(
        "--frozen",
        action="store_true",
        default=None,
        help="add the frozen-gains ablation to the held-out rows: each tuned supervisor's "
        "gains held at their time-average on each scenario",
    )
    t.add_argument(
        "--quick",
        action="store_true",
        default=None,
        help="one short training and test scenario per class and a small budget",
    )
    t.add_argument(
        "--inverse",
        help="inverse of every training, reference and held-out run: dls (default), exact or "
        "qp (the constrained step; compiled, readable loop with planar actuator limits); a "
        "degraded run scores as a divergence",
    )
    t.add_argument(
        "--nullspace",
        help="null-space task of every run of afstik's methods on a URDF robot: none "
        "(default), centring or limits (at their default gains); the peers keep their own "
        "posture task",
    )
    _add_supervisor_flag(t)
    opt.add_out(t)
    opt.add_cluster(t, chunks=False)
    opt.add_report_flags(t)
    return t


# -- --supervisor FILE: tune a user's own spec ------------------------------------


def _add_supervisor_flag(t: argparse.ArgumentParser) -> None:
    from afstik.spec.defaults import DEFAULTS
    from afstik.tuning.spaces import FUZZY_METHODS

    t.add_argument(
        "--supervisor",
        metavar="FILE",
        help="tune your own supervisor spec (.toml, .fll or .fis, docs/supervisors.md): its "
        "input half-widths, its Kp/Kd centres (levels and ranges, in the same boxes as every "
        "method) and, with two inputs, its t-norm; its inputs, sets and rules are kept. "
        f"One arm, for one fuzzy method ({', '.join(FUZZY_METHODS)}; default "
        f"{DEFAULTS['run.method']}); writes best_<method>.supervisor.toml",
    )


# -- --method, --seeds and the command ---------------------------------------------


def parse_methods(text: str) -> list[str]:
    """``--method`` as a list: comma-separated names or ``all``; one-line error otherwise."""
    from afstik.tuning.spec import parse_methods as parse

    return parse(text)


def parse_seeds(text: str) -> list[int]:
    """``--seeds`` as a list: ``A-B`` (inclusive) or comma-separated integers >= 0."""
    from afstik.tuning.spec import parse_seeds as parse

    return list(parse(text))


def tune_args(a: argparse.Namespace):
    """The [`TuneSpec`][afstik.tuning.spec.TuneSpec] of the flags ``a``: command line, then
    ``--config``, then the defaults; every value checked once, named as the user wrote it."""
    from afstik.tuning.spec import TUNE_KEYS, read_tune_file, tune_spec

    values: dict = {}
    names: dict = {}
    if a.config is not None:
        values = read_tune_file(a.config)
        names = {k: f"{a.config}: {k}" for k in values}
    for key in TUNE_KEYS:
        v = getattr(a, key)
        if v is not None:
            values[key], names[key] = v, f"--{key}"
    return tune_spec(values, names)


def cmd(a) -> int:
    """Run ``afstik tune``; returns the exit code."""
    from afstik.cli.report import require_report_extra, write_if_asked
    from afstik.progress import Progress
    from afstik.tuning.optimizer import run_seeds, run_tuning

    spec = tune_args(a)
    if a.report:
        require_report_extra()
    out = opt.check_out_dir("--out", a.out)
    command = "afstik " + " ".join(shlex.quote(x) for x in sys.argv[1:]) if sys.argv[1:] else ""
    bar = Progress(desc="tune", quiet=a.quiet, unit="eval")
    with opt.cluster_engine(a) as eng, bar:
        log = None if a.quiet else bar.write
        if spec.seeds is not None:
            res = run_seeds(spec, out=out, client=eng.client, command=command, log=log)[-1]
            where = f"{out}/seed<S> for seeds {','.join(map(str, spec.seeds))}"
        else:
            res = run_tuning(spec, out=out, client=eng.client, command=command, log=log, bar=bar)
            where = str(out)
    on = spec.robot if spec.plant == "kinematic" else f"{spec.robot} ({spec.plant})"
    print(f"tuned {', '.join(res.best)} on {on}; results in {where} (heldout.md)")
    return write_if_asked(a, out)
