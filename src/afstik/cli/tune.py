"""``afstik tune``: tune every method alike with CMA-ES, judge it on held-out scenarios.

    afstik tune --method all --robot planar2 --out runs/tune
    afstik tune --method cik,rrbsi-afstik --budget 100 --objective rms --out runs/t2
    afstik tune --quick --method all --out runs/quick
    afstik tune --method all --workers 2 --out runs/tune     (needs afstik[distributed])
    afstik tune --method all --seeds 0-9 --aggregate cvar:0.2 --out study/planar2
    afstik tune --supervisor my.toml [--method rrbsi-afstik] --out runs/mine
    afstik tune --robot panda --plant mujoco --method cik,rrbsi-afstik --out runs/panda
    afstik tune --robot panda --plant mujoco --method all,pink,mink --quick --out runs/peers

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
from afstik.errors import InputError

__all__ = ["NAME", "add_parser", "cmd", "parse_methods", "parse_seeds", "supervisor_arm"]

NAME = "tune"


def add_parser(sub) -> argparse.ArgumentParser:
    """Add ``afstik tune`` to the subparsers ``sub``."""
    from afstik.tuning.objective import OBJECTIVES
    from afstik.tuning.optimizer import DEFAULT_BUDGET, QUICK_BUDGET
    from afstik.tuning.spaces import PEER_METHODS, TUNABLE_METHODS

    t = sub.add_parser(
        NAME,
        help="tune every method alike (CMA-ES, same budget and training scenarios); "
        "held-out results",
        description=(
            "Tune the gains (and, for the fuzzy methods, the supervisor) of each method "
            "with CMA-ES on the seeded 'train' scenarios, the same budget for every method, "
            "then run defaults and tuned settings on the held-out 'test' set and the "
            "paper's experiment. Writes best_<method>.toml, tuning.json, heldout.csv, "
            "heldout.md and convergence.png; rerun into the same folder to resume."
        ),
    )
    t.add_argument(
        "--method",
        help=f"comma-separated, among {', '.join(TUNABLE_METHODS)}, or all (required "
        f"without --supervisor); also the peers {', '.join(PEER_METHODS)} on a URDF robot "
        "(their task gain and joint-layer kp, kd; needs the peers extra)",
    )
    t.add_argument(
        "--robot",
        default="planar2",
        help="planar2 (default), planar3, panda, ur5 or PATH.urdf (docs/tuning.md, 'Your own arm')",
    )
    t.add_argument(
        "--task", help="a URDF robot's task: position (default) or pose (orientation kept fixed)"
    )
    t.add_argument(
        "--plant",
        default="kinematic",
        help="kinematic (default) or mujoco (URDF robots: payload, friction, torque noise, "
        "torque limits and delay classes)",
    )
    t.add_argument(
        "--budget",
        help=f"objective evaluations per method (default {DEFAULT_BUDGET}; "
        f"{QUICK_BUDGET} with --quick); a larger one continues a finished --out folder",
    )
    t.add_argument("--seed", default="0", help="seed of the scenario sets and CMA-ES (default 0)")
    t.add_argument(
        "--seeds",
        help="several seeds, e.g. 0-9 or 0,2,5: one folder OUT/seed<S> each; on Dask each "
        "seed and method is its own task (replaces --seed)",
    )
    t.add_argument(
        "--objective",
        default="iae",
        help=f"one of {', '.join(OBJECTIVES)} (default iae, on either plant; iae+clips adds "
        "10 x the share of torques the MuJoCo plant clipped)",
    )
    t.add_argument(
        "--aggregate",
        default="mean",
        help="the objective over the training scenarios: mean (default), max, or "
        "cvar:ALPHA (the mean of the worst ALPHA share, 0 < ALPHA <= 1)",
    )
    t.add_argument(
        "--space",
        default="full",
        help="the fuzzy methods' search space: full (15 parameters, default), reduced "
        "(4, as many as csosm-aik) or both",
    )
    t.add_argument(
        "--frozen",
        action="store_true",
        help="add the frozen-gains ablation to the held-out rows: each tuned supervisor's "
        "gains held at their time-average on each scenario",
    )
    t.add_argument(
        "--quick",
        action="store_true",
        help="one short training and test scenario per class and a small budget",
    )
    t.add_argument(
        "--inverse",
        default="dls",
        help="inverse of every training, reference and held-out run: dls (default), exact or "
        "qp (the constrained step; compiled on URDF robots, readable loop on planar arms); a "
        "degraded run scores as a divergence",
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


def supervisor_arm(file: str, methods: list[str] | None, space: str = "full"):
    """``(spec, methods)`` of ``--supervisor FILE [--method NAME]``, checked (one-line errors).

    ``methods`` (parsed ``--method``, None if not given) defaults to the run
    default method (a fuzzy one); the spec's own errors name the file.
    """
    from afstik.fuzzy import formats
    from afstik.spec.defaults import DEFAULTS
    from afstik.tuning.optimizer import arms_for

    try:
        spec = formats.load(file)
    except InputError as exc:
        if exc.field != "supervisor":
            raise
        raise InputError("--supervisor", exc.value, exc.allowed) from None
    methods = [DEFAULTS["run.method"]] if methods is None else methods
    try:
        arms_for(methods, space, spec)
    except InputError as exc:
        if exc.field.startswith("--"):
            raise
        raise InputError(f"{file}: {exc.field}", exc.value, exc.allowed) from None
    return spec, methods


# -- --method, --seeds and the command ---------------------------------------------


def parse_methods(text: str) -> list[str]:
    """``--method`` as a list: comma-separated names or ``all``; one-line error otherwise."""
    from afstik.tuning.spaces import PEER_METHODS, TUNABLE_METHODS

    names = [p.strip() for p in str(text).split(",")]
    known = (*TUNABLE_METHODS, *PEER_METHODS)
    out: list[str] = []
    for n in names:
        if n == "all":
            out += [m for m in TUNABLE_METHODS if m not in out]
        elif n in known:
            if n not in out:
                out.append(n)
        else:
            raise InputError("--method", text, f"names among {', '.join(known)} (peers: URDF "
                             "robots) or all (afstik's five)")  # fmt: skip
    return out


def parse_seeds(text: str) -> list[int]:
    """``--seeds`` as a list: ``A-B`` (inclusive) or comma-separated integers >= 0."""
    t = str(text).strip()
    allowed = "seeds as A-B (A <= B) or comma-separated integers >= 0, e.g. 0-9"
    try:
        if "-" in t:
            a, b = (int(x) for x in t.split("-"))
            out = list(range(a, b + 1))
        else:
            out = [int(x) for x in t.split(",")]
    except ValueError:
        raise InputError("--seeds", text, allowed) from None
    if not out or min(out) < 0 or len(set(out)) != len(out) or max(out) >= 2**63:
        raise InputError("--seeds", text, allowed)
    return out


def _int(flag: str, text: str, low: int) -> int:
    t = str(text).strip()
    if not t.isdigit() or int(t) < low or int(t) >= 2**63:
        raise InputError(flag, text, f"an integer >= {low}")
    return int(t)


def cmd(a) -> int:
    """Run ``afstik tune``; returns the exit code."""
    from afstik.cli.report import require_report_extra, write_if_asked
    from afstik.controllers.inverse import INVERSES
    from afstik.errors import check_choice
    from afstik.progress import Progress
    from afstik.tuning.objective import OBJECTIVES, check_aggregate
    from afstik.tuning.optimizer import run_seeds, run_tuning
    from afstik.tuning.peer_runs import check_peer_target
    from afstik.tuning.scenarios import check_target
    from afstik.tuning.spaces import SPACES

    methods = None if a.method is None else parse_methods(a.method)
    robot, task, plant = check_target(a.robot, a.task, a.plant)
    objective = check_choice("--objective", a.objective, OBJECTIVES)
    budget = None if a.budget is None else _int("--budget", a.budget, 1)
    seed = _int("--seed", a.seed, 0)
    seeds = None if a.seeds is None else parse_seeds(a.seeds)
    try:
        aggregate = check_aggregate(a.aggregate)
    except InputError:
        allowed = "mean, max or cvar:ALPHA (0 < ALPHA <= 1)"
        raise InputError("--aggregate", a.aggregate, allowed) from None
    space = check_choice("--space", a.space, (*SPACES, "both"))
    inverse = check_choice("--inverse", a.inverse, INVERSES)
    supervisor = None
    if a.supervisor is not None:
        supervisor, methods = supervisor_arm(a.supervisor, methods, space)
    elif methods is None:
        raise InputError("--method", None, "method names (required without --supervisor)")
    check_peer_target(methods, robot, task)
    if a.report:
        require_report_extra()
    out = opt.check_out_dir("--out", a.out)
    command = "afstik " + " ".join(shlex.quote(x) for x in sys.argv[1:]) if sys.argv[1:] else ""
    bar = Progress(desc="tune", quiet=a.quiet, unit="eval")
    kw = {"objective": objective, "aggregate": aggregate, "space": space, "frozen": a.frozen,
          "command": command, "inverse": inverse, "task": task, "plant": plant}  # fmt: skip
    if supervisor is not None:
        kw["supervisor"] = supervisor
    with opt.cluster_engine(a) as eng, bar:
        log = None if a.quiet else bar.write
        if seeds is not None:
            res = run_seeds(seeds, methods, robot=robot, budget=budget, quick=a.quick, out=out,
                            client=eng.client, log=log, **kw)[-1]  # fmt: skip
            where = f"{out}/seed<S> for seeds {a.seeds}"
        else:
            res = run_tuning(methods, robot=robot, budget=budget, seed=seed, quick=a.quick,
                             out=out, client=eng.client, log=log, bar=bar, **kw)  # fmt: skip
            where = str(out)
    on = robot if plant == "kinematic" else f"{robot} ({plant})"
    print(f"tuned {', '.join(res.best)} on {on}; results in {where} (heldout.md)")
    return write_if_asked(a, out)
