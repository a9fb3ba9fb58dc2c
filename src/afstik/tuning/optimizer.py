"""The tuning driver: CMA-ES (the ``cma`` library) over each method's unit box, resumable.

Every method gets the same optimizer, the same budget of objective evaluations
and the same training scenarios:

* CMA-ES starts at the paper's defaults (`Space.default_u`) with step
  size `SIGMA0` on the unit box ``[0, 1]^d`` (``cma``'s bound handling).
  The defaults are injected as the first candidate of the first generation,
  so evaluation 0 is the default and the best evaluated (the result)
  is never worse than it on the training objective. A default on the box's
  edge (the peers' task gain 1) is evaluated as it is: ``cma``'s bound
  handling would move the injected point inside, so evaluation 0 takes the
  default itself and CMA-ES is told its value;
  a population of `POPSIZE` for every method and seed ``seed`` (the
  same for every method). Its own stopping rules are ignored: it runs until
  the budget is spent. If the budget is not a multiple of the population, the
  last generation evaluates only the candidates the budget still allows.
* After every generation the optimizer state (the pickled ``cma`` object with
  its own random generator, and every evaluation so far) is written
  atomically to ``DIR/state/<method>.pkl``; ``DIR/tuning.json`` follows. A run
  stopped by Ctrl-C or SIGKILL resumes from the last finished generation when
  started again into the same folder with the same settings, and gives the
  same result as an uninterrupted run.
* A finished run started again with a larger budget continues where it
  stopped: the optimizer's state after the last generation is the same
  whatever the budget, so the result equals a fresh run with the larger
  budget. This needs whole generations, so the earlier budget must be a
  multiple of `POPSIZE` (the last generation of any other budget was cut
  short and never told to CMA-ES).

Example
-------
>>> import tempfile
>>> from afstik.tuning.objective import Objective
>>> from afstik.tuning.scenarios import scenario_set
>>> from afstik.tuning.spaces import space_for
>>> obj = Objective(scenario_set("train", "planar2", quick=True)[:1], "iae")
>>> run = tune_method(space_for("cik"), obj, budget=4, seed=0, state_dir=tempfile.mkdtemp())
>>> len(run.evaluations), run.done
(4, True)
"""

from __future__ import annotations

import math
import pickle
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from afstik.errors import AfstikError, InputError, check_choice
from afstik.io import write_bytes

__all__ = ["tune_method", "MethodRun", "SIGMA0", "POPSIZE", "DEFAULT_BUDGET", "QUICK_BUDGET",
           "run_tuning", "run_seeds", "tune_task", "heldout_task", "arms_for"]  # fmt: skip

#: CMA-ES initial step size on the unit box.
SIGMA0 = 0.25
#: CMA-ES population size, the same for every method.
POPSIZE = 10
#: Default budget: objective evaluations per method (``afstik tune``).
DEFAULT_BUDGET = 400
#: Budget of ``afstik tune --quick``.
QUICK_BUDGET = 40


@dataclass
class MethodRun:
    """The state of one method's search: its evaluations and the ``cma`` object."""

    method: str
    evaluations: list = field(default_factory=list)
    generation: int = 0
    done: bool = False
    es: Any = None  # cma.CMAEvolutionStrategy once started

    def best(self) -> dict:
        """The evaluation with the lowest objective (the first of equal ones).

        Evaluation 0 is the default, so the best is never worse than the default.
        """
        if not self.evaluations:
            raise InputError("evaluations", 0, "at least one evaluation")
        return min(self.evaluations, key=lambda e: (e["objective"], e["index"]))


def _state_path(state_dir, method: str) -> Path:
    return Path(state_dir) / f"{method}.pkl"


def load_state(state_dir, method: str) -> MethodRun | None:
    """The saved [`MethodRun`][afstik.tuning.optimizer.MethodRun] of ``method``, or None if there is
    none."""
    p = _state_path(state_dir, method)
    if not p.is_file():
        return None
    with open(p, "rb") as fh:
        return pickle.load(fh)  # noqa: S301 (our own file)


def _save_state(state_dir, run: MethodRun) -> None:
    write_bytes(_state_path(state_dir, run.method), pickle.dumps(run, protocol=4))


class _Normal:
    """``randn(*shape)`` from its own seeded generator (picklable, unlike a lambda)."""

    def __init__(self, seed: int):
        self.gen = np.random.default_rng(seed)

    def __call__(self, *shape):
        return self.gen.standard_normal(shape)


def _new_es(space, seed: int):
    try:
        import cma
    except ImportError:
        raise AfstikError(
            'afstik tune needs the optimizer of the tune extra: pip install ".[tune]" (cma)'
        ) from None

    # cma takes seed 0 / None as "from the clock"; shift so every seed is reproducible.
    opts = {
        "bounds": [0.0, 1.0],
        "popsize": POPSIZE,
        "seed": int(seed) * 7919 + 1,
        # its own generator, pickled with the state (the global one is not)
        "randn": _Normal(int(seed) * 7919 + 1),
        "verbose": -9,
        "verb_log": 0,
        "verb_disp": 0,
        "maxiter": math.inf,
        "maxfevals": math.inf,
        "tolx": 0,
        "tolfun": 0,
        "tolfunhist": 0,
        "tolstagnation": math.inf,
    }
    es = cma.CMAEvolutionStrategy(space.default_u().tolist(), SIGMA0, opts)
    # the default is the first candidate evaluated (and told, like any other)
    es.inject([space.default_u()], force=True)
    return es


def tune_method(
    space, objective, *, budget: int, seed: int, state_dir, on_generation=None
) -> MethodRun:
    """Run (or resume) CMA-ES on ``space`` for ``budget`` evaluations of ``objective``.

    ``on_generation(run)`` is called after every saved generation (e.g. to
    write ``tuning.json``). Returns the finished [`MethodRun`][afstik.tuning.optimizer.MethodRun].
    """
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise InputError("budget", budget, "an integer >= 1 (evaluations per method)")
    run = load_state(state_dir, space.label)
    if run is None:
        run = MethodRun(space.label)
        run.es = _new_es(space, seed)
    _check_extension(run, budget)
    run.done = len(run.evaluations) >= budget
    while not run.done:
        left = budget - len(run.evaluations)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            cands = [np.asarray(x, dtype=float) for x in run.es.ask()]
        take = cands[: min(left, len(cands))]
        if not run.evaluations:  # evaluation 0: the default itself, even on the box's edge
            take[0] = space.default_u()
        params = [{"method": space.method, **space.decode(x)} for x in take]
        evals = objective.evaluate_many(params)
        for x, p, ev in zip(take, params, evals, strict=True):
            run.evaluations.append(
                {
                    "method": space.label,
                    "index": len(run.evaluations),
                    "generation": run.generation,
                    "u": [float(v) for v in np.clip(x, 0.0, 1.0)],
                    "params": p,
                    "objective": ev.value,
                    "status": ev.status,
                    "scores": list(ev.scores),
                }
            )
        if len(take) == len(cands):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                run.es.tell(cands, [ev.value for ev in evals])
        run.generation += 1
        run.done = len(run.evaluations) >= budget
        _save_state(state_dir, run)
        if on_generation is not None:
            on_generation(run)
    return run


def _continuable(done: int, budget: int) -> bool:
    """Whether a run saved after ``done`` evaluations can go on to ``budget`` exactly:
    the same count, or more after whole generations only."""
    return budget == done or (budget > done and done % POPSIZE == 0)


def _check_extension(run: MethodRun, budget: int) -> None:
    """Refuse a budget that the saved ``run`` cannot be continued to exactly."""
    n = len(run.evaluations)
    if n > budget:
        raise InputError("budget", budget, f"at least the {n} evaluations already saved")
    if not _continuable(n, budget):
        why = f"the saved run ended inside a generation; only a multiple of {POPSIZE} is raised"
        raise InputError("budget", budget, f"{n} ({why})")


# -- the whole tune: every method, held-out report, files ------------------------


def _settings(robot, arms, budget, seed, objective, quick, aggregate="mean", frozen=False,
              task=None, plant="kinematic") -> dict:  # fmt: skip
    from afstik.tuning.objective import OBJECTIVES, PENALTY, TRAIN_TRANSIENT
    from afstik.tuning.scenarios import classes_of

    out = {
        "robot": robot,
        "budget": budget,
        "seed": seed,
        "objective": objective,
        "aggregate": aggregate,
        "metric": OBJECTIVES[objective],
        "quick": bool(quick),
        "optimizer": "cma (CMA-ES)",
        "popsize": POPSIZE,
        "sigma0": SIGMA0,
        "penalty": PENALTY,
        "train_transient_s": TRAIN_TRANSIENT,
        "classes": list(classes_of(robot, plant)),
        "methods": [a.label for a in arms],
        "frozen": bool(frozen),
    }
    if task is not None or plant != "kinematic":  # only then: older states still resume
        out.update(task=task, plant=plant)
    return out


_RESUME_KEYS = ("robot", "seed", "objective", "aggregate", "quick", "popsize", "sigma0",
                "classes", "supervisor", "task", "plant")  # fmt: skip


def _check_resume(state_dir: Path, settings: dict) -> None:
    import json

    p = state_dir / "settings.json"
    if not p.is_file():
        return
    old = json.loads(p.read_text(encoding="utf-8"))
    absent = {"aggregate": "mean", "plant": "kinematic"}  # keys older states may lack
    for k in _RESUME_KEYS:
        was, now = old.get(k, absent.get(k)), settings.get(k, absent.get(k))
        if was != now:
            raise InputError(
                "--out",
                str(state_dir.parent),
                f"an empty folder, or one tuned with the same settings ({k} was {was!r} "
                f"there, now {now!r})",
            )
    was, now = old["budget"], settings["budget"]
    if not _continuable(was, now):
        raise InputError(
            "--budget",
            now,
            f"{was} as in {state_dir.parent}, or a larger budget "
            f"if {was} is a multiple of {POPSIZE} (a finished run is continued)",
        )


def arms_for(methods, space: str = "full", supervisor=None) -> list:
    """The [`Space`][afstik.tuning.spaces.Space] of every arm: ``space`` is full, reduced or both.

    ``reduced`` and ``both`` change the fuzzy methods only (``both`` tunes each
    fuzzy method in both spaces, the full one first). With ``supervisor`` (a
    [`SupervisorSpec`][afstik.fuzzy.spec.SupervisorSpec]) there is one arm, that spec's
    [`SupervisorSpace`][afstik.tuning.supervisor_space.SupervisorSpace] for the one fuzzy
    method of ``methods``.
    """
    from afstik.tuning.spaces import FUZZY_METHODS, SPACES, space_for

    check_choice("space", space, (*SPACES, "both"))
    if supervisor is not None:
        return [_supervisor_arm(methods, space, supervisor)]
    out = []
    for m in methods:
        if m in FUZZY_METHODS and space != "full":
            out += [space_for(m, sp) for sp in (("full", "reduced") if space == "both"
                                                 else (space,))]  # fmt: skip
        else:
            out.append(space_for(m))
    return out


def _supervisor_arm(methods, space: str, supervisor):
    """The one arm of a user's spec: one fuzzy method, its own space (one-line errors)."""
    from afstik.tuning.supervisor_space import FUZZY_ONLY, supervisor_space

    if len(methods) != 1:
        raise InputError("--method", ",".join(methods), FUZZY_ONLY + " with --supervisor")
    if space != "full":
        raise InputError("--space", space, "full (the default) with --supervisor: the spec's own "
                         "numbers are the space")  # fmt: skip
    return supervisor_space(methods[0], supervisor)


def _prepare(out: Path, settings: dict) -> Path:
    """Check that ``out`` may be (re)used with ``settings``; write them; the state folder."""
    from afstik.io import remove_stale_temp_files, write_json

    state_dir = out / "state"
    _check_resume(state_dir, settings)
    remove_stale_temp_files(out)
    write_json(state_dir / "settings.json", settings)
    return state_dir


def _check_budget(budget, quick: bool) -> int:
    if budget is None:
        budget = QUICK_BUDGET if quick else DEFAULT_BUDGET
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise InputError("--budget", budget, "an integer >= 1 (evaluations per method)")
    return budget


def run_tuning(
    methods,
    *,
    robot: str = "planar2",
    budget: int | None = None,
    seed: int = 0,
    objective: str = "iae",
    aggregate: str = "mean",
    space: str = "full",
    frozen: bool = False,
    quick: bool = False,
    out,
    client=None,
    command: str = "",
    log=None,
    bar=None,
    inverse: str = "dls",
    supervisor=None,
    task: str | None = None,
    plant: str = "kinematic",
    rows: list | None = None,
):
    """Tune every arm of ``methods`` alike, evaluate on held-out sets, write ``out``.

    Resumes from ``out/state`` when it holds a run with the same settings.
    ``aggregate``: the objective over training scenarios
    ([`aggregate`][afstik.tuning.objective.aggregate]); ``space``:
    [`arms_for`][afstik.tuning.optimizer.arms_for]; ``frozen``: add the frozen-gains ablation to the
    held-out rows. ``client``: a Dask client to evaluate each generation's candidates on
    (the results do not depend on it).
    ``bar`` ([`afstik.progress.Progress`][afstik.progress.Progress]) counts the objective
    evaluations (budget x arms) as generations finish. ``supervisor``: a user's
    [`SupervisorSpec`][afstik.fuzzy.spec.SupervisorSpec] to tune instead, for the one fuzzy
    method of ``methods`` ([`arms_for`][afstik.tuning.optimizer.arms_for]); its held-out
    ``tuned = no`` rows are that spec as given. ``task``, ``plant``: a URDF robot's task
    and plant ([`check_target`][afstik.tuning.scenarios.check_target]). ``rows``: the
    held-out rows when they are already computed from the finished states (a
    [`heldout_task`][afstik.tuning.optimizer.heldout_task]); otherwise they are computed here.
    Returns the [`TuningResult`][afstik.tuning.result.TuningResult] (already saved).
    """
    from afstik.tuning.objective import OBJECTIVES, Objective, check_aggregate
    from afstik.tuning.peer_runs import check_peer_target
    from afstik.tuning.result import TuningResult
    from afstik.tuning.scenarios import check_target, paper_keys, scenario_set

    check_choice("objective", objective, OBJECTIVES)
    robot, task, plant = check_target(robot, task, plant)
    aggregate = check_aggregate(aggregate)
    arms = arms_for(methods, space, supervisor)
    check_peer_target([a.method for a in arms], robot, task)
    budget = _check_budget(budget, quick)
    out = Path(out)
    settings = _settings(robot, arms, budget, seed, objective, quick, aggregate, frozen, task,
                         plant)  # fmt: skip
    settings["command"] = command
    if inverse != "dls":  # only then: states saved before --inverse existed still resume
        settings["inverse"] = inverse
    settings["supervisor"] = None if supervisor is None else supervisor.to_dict()
    state_dir = _prepare(out, settings)
    train = scenario_set("train", robot, seed, quick, task, plant)
    obj = Objective(train, objective, client, aggregate, inverse)
    runs: dict = {}
    if bar is not None:
        bar.set_total(budget * len(arms))

    def count() -> None:
        if bar is not None:
            bar.advance(sum(len(r.evaluations) for r in runs.values()) - bar.done)

    def save_progress(run: MethodRun) -> None:
        runs[run.method] = run
        count()
        evs = {m: r.evaluations for m, r in runs.items()}
        best = {m: r.best()["params"] for m, r in runs.items()}
        TuningResult(robot, settings, best, evs).save_progress(out)

    for arm in arms:
        run = tune_method(arm, obj, budget=budget, seed=seed, state_dir=state_dir,
                          on_generation=save_progress)  # fmt: skip
        runs[arm.label] = run
        count()
        if log is not None:
            b = run.best()
            log(f"{arm.label}: best objective {b['objective']:.4g} (1 = untuned CIK) after "
                f"{len(run.evaluations)} evaluations")  # fmt: skip
    labels = [a.label for a in arms]
    best = {m: runs[m].best()["params"] for m in labels}
    if rows is None:
        rows = _heldout(arms, best, settings)
    res = TuningResult(robot, settings, best, {m: runs[m].evaluations for m in labels}, rows,
                       paper_keys(robot, seed, quick, task, plant))  # fmt: skip
    res.save(out)
    return res


def _heldout(arms, best: dict, settings: dict) -> list:
    """The held-out rows of the tuned ``best`` settings of ``arms`` (and their defaults)."""
    from afstik.tuning.report import heldout_rows

    defaults = {a.label: a.default_params() for a in arms}
    return heldout_rows(settings["robot"], best, seed=settings["seed"], quick=settings["quick"],
                        frozen=settings["frozen"], inverse=settings.get("inverse", "dls"),
                        defaults=defaults, task=settings.get("task"),
                        plant=settings.get("plant", "kinematic"))  # fmt: skip


def heldout_task(inp: dict) -> dict:
    """The held-out runs of one seed whose arms are all tuned (a Dask task of
    [`run_seeds`][afstik.tuning.optimizer.run_seeds]).

    ``inp``: ``methods, space, state_dir``; the rest comes from the folder's
    ``settings.json``. Returns ``{"rows": the held-out rows}`` (plain strings and
    floats, which the chunk store's JSON gives back exactly).
    """
    import json

    from afstik.fuzzy.spec import SupervisorSpec

    state_dir = Path(inp["state_dir"])
    settings = json.loads((state_dir / "settings.json").read_text(encoding="utf-8"))
    sup = settings.get("supervisor")
    arms = arms_for(inp["methods"], inp["space"], None if sup is None else
                    SupervisorSpec.from_dict(sup))  # fmt: skip
    best = {}
    for a in arms:
        run = load_state(state_dir, a.label)
        if run is None or not run.done:
            raise AfstikError(f"{state_dir}: {a.label} is not tuned yet (held-out runs need it)")
        best[a.label] = run.best()["params"]
    return {"rows": _heldout(arms, best, settings)}


def tune_task(inp: dict) -> dict:
    """One arm of one seed, tuned in this process (a Dask task of
    [`run_seeds`][afstik.tuning.optimizer.run_seeds]).

    ``inp``: ``robot, method, space, budget, seed, objective, aggregate, quick,
    state_dir`` and, for a user's spec, ``supervisor`` (its plain data). The state
    is saved after every generation into ``state_dir`` as in-process, so a task
    that is stopped resumes. Returns the count of evaluations (the state file
    holds them).
    """
    from afstik.fuzzy.spec import SupervisorSpec
    from afstik.tuning.objective import Objective
    from afstik.tuning.scenarios import scenario_set
    from afstik.tuning.spaces import Space, space_for
    from afstik.tuning.supervisor_space import supervisor_space

    train = scenario_set("train", inp["robot"], inp["seed"], inp["quick"], inp.get("task"),
                         inp.get("plant", "kinematic"))  # fmt: skip
    obj = Objective(train, inp["objective"], None, inp["aggregate"], inp.get("inverse", "dls"))
    arm: Space
    if inp.get("supervisor") is not None:
        arm = supervisor_space(inp["method"], SupervisorSpec.from_dict(inp["supervisor"]))
    else:
        arm = space_for(inp["method"], inp["space"])
    run = tune_method(arm, obj, budget=inp["budget"], seed=inp["seed"],
                      state_dir=inp["state_dir"])  # fmt: skip
    return {"evaluations": len(run.evaluations)}


def run_seeds(seeds, methods, *, out, client=None, robot: str = "planar2",
              budget: int | None = None, quick: bool = False, log=None, **kw) -> list:  # fmt: skip
    """[`run_tuning`][afstik.tuning.optimizer.run_tuning] for every seed of ``seeds``, into
    ``out/seed<S>``.

    With a Dask ``client``, every (seed, arm) is first tuned as its own task
    ([`tune_task`][afstik.tuning.optimizer.tune_task], the arm's evaluations inside the task), then
    each seed's held-out runs are a task of their own
    ([`heldout_task`][afstik.tuning.optimizer.heldout_task]), and the files are written here.
    Without one, the seeds run one after another. The results are the same either way.
    Returns the [`TuningResult`][afstik.tuning.result.TuningResult] of every seed.
    """
    out = Path(out)
    budget = _check_budget(budget, quick)
    if client is not None:
        from afstik.distributed import ChunkStore, run_chunks
        from afstik.tuning.objective import check_aggregate

        agg = check_aggregate(kw.get("aggregate", "mean"))
        sup = kw.get("supervisor")
        arms = arms_for(methods, kw.get("space", "full"), sup)
        sup_doc = None if sup is None else sup.to_dict()
        inputs = []
        for s in seeds:
            st = _settings(robot, arms, budget, s, kw.get("objective", "iae"), quick, agg,
                           kw.get("frozen", False), kw.get("task"),
                           kw.get("plant", "kinematic"))  # fmt: skip
            st["command"] = kw.get("command", "")
            if kw.get("inverse", "dls") != "dls":
                st["inverse"] = kw["inverse"]
            st["supervisor"] = sup_doc
            state_dir = _prepare(out / f"seed{s}", st)
            inputs += [{"robot": robot, "method": a.method, "space": a.space, "budget": budget,
                        "seed": s, "objective": st["objective"], "aggregate": agg,
                        "quick": bool(quick), "state_dir": str(state_dir), "supervisor": sup_doc,
                        "inverse": kw.get("inverse", "dls"), "task": kw.get("task"),
                        "plant": kw.get("plant", "kinematic")}
                       for a in arms]  # fmt: skip
        keys = [f"seed{i['seed']}-{i['method']}-{i['space']}" for i in inputs]
        run_chunks(tune_task, inputs, store=ChunkStore(None, "tune-seeds", keys), client=client,
                   name="afstik-tune-seed")  # fmt: skip
        held = [{"methods": list(methods), "space": kw.get("space", "full"),
                 "state_dir": str(out / f"seed{s}" / "state")} for s in seeds]  # fmt: skip
        done = run_chunks(
            heldout_task,
            held,
            client=client,
            name="afstik-tune-heldout",
            store=ChunkStore(None, "tune-heldout", [f"seed{s}" for s in seeds]),
        )
        rows = [r["rows"] for r in done.results]
    else:
        rows = [None] * len(seeds)
    return [run_tuning(methods, robot=robot, budget=budget, seed=s, quick=quick,
                       out=out / f"seed{s}", log=log, rows=r, **kw)
            for s, r in zip(seeds, rows, strict=True)]  # fmt: skip
