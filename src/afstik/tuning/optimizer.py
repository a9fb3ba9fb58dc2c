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

from afstik.errors import AfstikError, InputError
from afstik.files.jsondoc import Keys, count, mapping, number, optional, read_json, text, text_list
from afstik.io import write_bytes
from afstik.tuning.spec import DEFAULT_BUDGET, QUICK_BUDGET, TuneSpec, arms_for

__all__ = ["tune_method", "MethodRun", "SIGMA0", "POPSIZE", "DEFAULT_BUDGET", "QUICK_BUDGET",
           "run_tuning", "run_seeds", "tune_task", "heldout_task", "arms_for"]  # fmt: skip

#: CMA-ES initial step size on the unit box.
SIGMA0 = 0.25
#: CMA-ES population size, the same for every method.
POPSIZE = 10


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
    fix = f"a saved tuning state of {method} (delete the file to restart its search)"
    import contextlib
    import io

    try:
        # damaged bytes can make CPython itself print an error (a bytearray freed with
        # buffers exported); the one line below says it all, so that print is held back
        with open(p, "rb") as fh, contextlib.redirect_stderr(io.StringIO()):
            run = pickle.load(fh)  # noqa: S301 (our own file)
    except Exception as exc:  # noqa: BLE001 - a damaged pickle can raise almost anything
        raise InputError(str(p), f"unreadable ({type(exc).__name__})", fix) from None
    if not _is_state_of(run, method):
        raise InputError(str(p), type(run).__name__, fix)
    return run


def _is_state_of(run, method: str) -> bool:
    """Whether an unpickled ``run`` is ``method``'s search state. A damaged pickle can
    still give a `MethodRun`, with attributes missing or renamed: those are looked up
    with a default, so the answer is no, never an AttributeError."""
    if not isinstance(run, MethodRun) or getattr(run, "method", None) != method:
        return False
    evaluations, generation = getattr(run, "evaluations", None), getattr(run, "generation", None)
    return (
        isinstance(evaluations, list)
        and all(isinstance(e, dict) and "objective" in e and "index" in e for e in evaluations)
        and isinstance(generation, int)
    )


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


def _settings(spec: TuneSpec, command: str = "") -> dict:
    """The ``settings`` of ``tuning.json`` and ``state/settings.json``: the spec's values
    and the optimizer's own constants."""
    from afstik.tuning.objective import OBJECTIVES, PENALTY, TRAIN_TRANSIENT
    from afstik.tuning.scenarios import classes_of

    out = {
        "robot": spec.robot,
        "budget": spec.budget,
        "seed": spec.seed,
        "objective": spec.objective,
        "aggregate": spec.aggregate,
        "metric": OBJECTIVES[spec.objective],
        "quick": spec.quick,
        "optimizer": "cma (CMA-ES)",
        "popsize": POPSIZE,
        "sigma0": SIGMA0,
        "penalty": PENALTY,
        "train_transient_s": TRAIN_TRANSIENT,
        "classes": list(classes_of(spec.robot, spec.plant)),
        "methods": [a.label for a in spec.arms()],
        "frozen": spec.frozen,
    }
    if spec.task is not None or spec.plant != "kinematic":  # only then: older states resume
        out.update(task=spec.task, plant=spec.plant)
    out["command"] = command
    if spec.inverse != "dls":  # only then: states saved before --inverse existed still resume
        out["inverse"] = spec.inverse
    if spec.nullspace != "none":  # likewise for --nullspace
        out["nullspace"] = spec.nullspace
    out["supervisor"] = None if spec.supervisor is None else spec.supervisor.to_dict()
    return out


#: Keys of ``state/settings.json`` a folder without ``tune.toml`` (tuned before it was
#: written) is resumed by; with ``tune.toml`` the specs are compared, and these
#: constants of the optimizer and the scenario sets.
_RESUME_KEYS = ("robot", "seed", "objective", "aggregate", "quick", "popsize", "sigma0",
                "classes", "supervisor", "task", "plant")  # fmt: skip
_CONSTANT_KEYS = ("popsize", "sigma0", "classes")


def _flag(v) -> bool:
    return isinstance(v, bool)


#: The keys of a tune folder's ``state/settings.json`` and their types (``_settings`` writes
#: them; states saved by earlier versions may lack the optional ones).
SETTINGS_KEYS = Keys(
    required={"robot": text, "budget": count, "seed": count},
    optional={
        "objective": text,
        "quick": _flag,
        "frozen": _flag,
        "aggregate": text,
        "metric": text,
        "optimizer": text,
        "popsize": count,
        "sigma0": number,
        "penalty": number,
        "train_transient_s": number,
        "classes": text_list,
        "methods": text_list,
        "command": text,
        "supervisor": optional(mapping),
        "inverse": text,
        "nullspace": text,
        "task": optional(text),
        "plant": text,
    },  # fmt: skip
    allowed={
        "budget": "a whole number of evaluations >= 0",
        "quick": "true or false",
        "frozen": "true or false",
    },  # fmt: skip
)


def read_settings(state_dir) -> dict:
    """A tune folder's ``state/settings.json``, checked (one-line
    [`InputError`][afstik.errors.InputError] naming the file)."""
    p = Path(state_dir) / "settings.json"
    doc = read_json(p, "a tune folder's state/settings.json (afstik tune --out)")
    return SETTINGS_KEYS.check(doc, p, "a tune folder's state/settings.json")


def _refuse(out: Path, key: str, was, now) -> InputError:
    return InputError("--out", str(out), f"an empty folder, or one tuned with the same settings "
                      f"({key} was {was!r} there, now {now!r})")  # fmt: skip


def _check_resume(out: Path, spec: TuneSpec, settings: dict) -> None:
    """Refuse to resume ``out`` with another tune: the specs (``tune.toml``) must agree on
    `RESUME_FIELDS`, the saved budget must be continuable to the new one."""
    from afstik.tuning.spec import read_tune_spec

    p = out / "state" / "settings.json"
    if not p.is_file():
        return
    old = read_settings(out / "state")
    if (out / "tune.toml").is_file():
        diff = read_tune_spec(out / "tune.toml").differs(spec)
        if diff is not None:
            raise _refuse(out, *diff)
        keys: tuple = _CONSTANT_KEYS
    else:
        keys = _RESUME_KEYS
    absent = {"aggregate": "mean", "plant": "kinematic"}  # keys older states may lack
    for k in keys:
        was, now = old.get(k, absent.get(k)), settings.get(k, absent.get(k))
        if was != now:
            raise _refuse(out, k, was, now)
    was, now = old["budget"], settings["budget"]
    if not _continuable(was, now):
        raise InputError(
            "--budget",
            now,
            f"{was} as in {out}, or a larger budget "
            f"if {was} is a multiple of {POPSIZE} (a finished run is continued)",
        )


def _prepare(out: Path, spec: TuneSpec, settings: dict) -> Path:
    """Check that ``out`` may be (re)used for ``spec``; write ``tune.toml`` and the settings;
    the state folder."""
    from afstik.io import remove_stale_temp_files, write_json, write_text

    state_dir = out / "state"
    _check_resume(out, spec, settings)
    remove_stale_temp_files(out)
    write_text(out / "tune.toml", spec.to_toml())
    write_json(state_dir / "settings.json", settings)
    return state_dir


def run_tuning(spec: TuneSpec, *, out, client=None, command: str = "", log=None, bar=None,
               rows: list | None = None):  # fmt: skip
    """Tune every arm of ``spec`` alike, evaluate on held-out sets, write ``out``.

    ``spec`` ([`TuneSpec`][afstik.tuning.spec.TuneSpec], one seed: its ``seeds`` are
    ignored) is written as ``out/tune.toml``. Resumes from ``out/state`` when the
    folder was tuned with the same spec
    ([`TuneSpec.differs`][afstik.tuning.spec.TuneSpec.differs]; a larger budget continues
    a finished run). ``client``: a Dask client to evaluate each generation's candidates
    on (the results do not depend on it). ``command``: the command line, kept in the
    settings. ``bar`` ([`afstik.progress.Progress`][afstik.progress.Progress]) counts the
    objective evaluations (budget x arms) as generations finish. With a user's
    supervisor, its held-out ``tuned = no`` rows are that spec as given. ``rows``: the
    held-out rows when they are already computed from the finished states (a
    [`heldout_task`][afstik.tuning.optimizer.heldout_task]); otherwise they are computed here.
    Returns the [`TuningResult`][afstik.tuning.result.TuningResult] (already saved).
    """
    from afstik.tuning.objective import Objective
    from afstik.tuning.result import TuningResult
    from afstik.tuning.scenarios import paper_keys, scenario_set

    spec = spec.for_seed(spec.seed)
    arms = spec.arms()
    out = Path(out)
    settings = _settings(spec, command)
    state_dir = _prepare(out, spec, settings)
    train = scenario_set("train", spec.robot, spec.seed, spec.quick, spec.task, spec.plant)
    obj = Objective(train, spec.objective, client, spec.aggregate, spec.inverse, spec.nullspace)
    runs: dict = {}
    if bar is not None:
        bar.set_total(spec.budget * len(arms))

    def count() -> None:
        if bar is not None:
            bar.advance(sum(len(r.evaluations) for r in runs.values()) - bar.done)

    def save_progress(run: MethodRun) -> None:
        runs[run.method] = run
        count()
        evs = {m: r.evaluations for m, r in runs.items()}
        best = {m: r.best()["params"] for m, r in runs.items()}
        TuningResult(spec.robot, settings, best, evs).save_progress(out)

    for arm in arms:
        run = tune_method(arm, obj, budget=spec.budget, seed=spec.seed, state_dir=state_dir,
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
        rows = _heldout(spec, arms, best)
    res = TuningResult(spec.robot, settings, best, {m: runs[m].evaluations for m in labels}, rows,
                       {**paper_keys(spec.robot, spec.seed, spec.quick, spec.task, spec.plant),
                        **_run_keys(spec)})  # fmt: skip
    res.save(out)
    return res


def _run_keys(spec: TuneSpec) -> dict:
    """The experiment-file keys every run of the tune had beyond its scenario's own: the
    inverse (when not the default DLS) and the null-space task, so that
    ``best_<method>.toml`` alone repeats the paper row."""
    from afstik.tuning.objective import run_fields

    return run_fields(None if spec.inverse == "dls" else spec.inverse, spec.nullspace)


def _heldout(spec: TuneSpec, arms, best: dict) -> list:
    """The held-out rows of the tuned ``best`` settings of ``arms`` (and their defaults)."""
    from afstik.tuning.report import heldout_rows

    defaults = {a.label: a.default_params() for a in arms}
    return heldout_rows(spec.robot, best, seed=spec.seed, quick=spec.quick, frozen=spec.frozen,
                        inverse=spec.inverse, defaults=defaults, task=spec.task,
                        plant=spec.plant, nullspace=spec.nullspace)  # fmt: skip


def heldout_task(inp: dict) -> dict:
    """The held-out runs of one seed's tuned arms.

    ``inp``: ``spec`` (the seed's [`TuneSpec`][afstik.tuning.spec.TuneSpec]), ``state_dir``
    and, optionally, ``arms`` (labels: the arms whose rows to run; default every arm of
    the spec, each of which must be tuned). Returns ``{"rows": the held-out rows}`` (plain
    strings and floats, which the chunk store's JSON gives back exactly). Each row is its
    own run, in the plan order of [`heldout_rows`][afstik.tuning.report.heldout_rows] (arm by
    arm), so the rows of the arms one by one, in the spec's order, are the rows of all.
    """
    spec: TuneSpec = inp["spec"]
    state_dir = Path(inp["state_dir"])
    wanted = inp.get("arms")
    arms = [a for a in spec.arms() if wanted is None or a.label in wanted]
    best = {}
    for a in arms:
        run = load_state(state_dir, a.label)
        if run is None or not run.done:
            raise AfstikError(f"{state_dir}: {a.label} is not tuned yet (held-out runs need it)")
        best[a.label] = run.best()["params"]
    return {"rows": _heldout(spec, arms, best)}


def tune_task(inp: dict) -> dict:
    """One arm of one seed, tuned in this process (a Dask task of
    [`run_seeds`][afstik.tuning.optimizer.run_seeds]).

    ``inp``: ``spec`` (the seed's [`TuneSpec`][afstik.tuning.spec.TuneSpec]), ``arm`` (the
    label of one of its arms) and ``state_dir``. The state is saved after every
    generation into ``state_dir`` as in-process, so a task that is stopped resumes.
    Returns the count of evaluations (the state file holds them).
    """
    from afstik.tuning.objective import Objective
    from afstik.tuning.scenarios import scenario_set

    spec: TuneSpec = inp["spec"]
    (arm,) = [a for a in spec.arms() if a.label == inp["arm"]]
    train = scenario_set("train", spec.robot, spec.seed, spec.quick, spec.task, spec.plant)
    obj = Objective(train, spec.objective, None, spec.aggregate, spec.inverse, spec.nullspace)
    run = tune_method(arm, obj, budget=spec.budget, seed=spec.seed,
                      state_dir=inp["state_dir"])  # fmt: skip
    return {"evaluations": len(run.evaluations)}


def arm_task(inp: dict) -> dict:
    """One arm of one seed on a Dask worker: tuned
    ([`tune_task`][afstik.tuning.optimizer.tune_task]), then its own held-out rows
    ([`heldout_task`][afstik.tuning.optimizer.heldout_task]), so that no worker waits for
    another arm's tuning before its held-out runs start."""
    return tune_task(inp) | heldout_task({**inp, "arms": [inp["arm"]]})


def run_seeds(spec: TuneSpec, *, out, client=None, command: str = "", log=None) -> list:
    """[`run_tuning`][afstik.tuning.optimizer.run_tuning] for every seed of ``spec.seeds``, into
    ``out/seed<S>`` (each with its own ``tune.toml``; ``out/tune.toml`` holds ``spec``).

    With a Dask ``client``, every (seed, arm) is its own task
    ([`arm_task`][afstik.tuning.optimizer.arm_task]: the arm's evaluations, then its held-out
    runs), each seed's rows are its arms' in the spec's order, and the files are written here.
    Without one, the seeds run one after another. The results are the same either way.
    Returns the [`TuningResult`][afstik.tuning.result.TuningResult] of every seed.
    """
    from afstik.io import write_text

    out = Path(out)
    seeds = spec.seeds if spec.seeds is not None else (spec.seed,)
    specs = [spec.for_seed(s) for s in seeds]
    for sp in specs:  # every seed's folder may be (re)used, before OUT/tune.toml is written
        _check_resume(out / f"seed{sp.seed}", sp, _settings(sp, command))
    write_text(out / "tune.toml", spec.to_toml())
    rows: list = [None] * len(specs)
    if client is not None:
        from afstik.distributed import ChunkStore, run_chunks

        inputs = []
        for sp in specs:
            state_dir = _prepare(out / f"seed{sp.seed}", sp, _settings(sp, command))
            inputs += [{"spec": sp, "arm": a.label, "state_dir": str(state_dir)}
                       for a in sp.arms()]  # fmt: skip
        keys = [f"seed{i['spec'].seed}-{i['arm']}" for i in inputs]
        done = run_chunks(arm_task, inputs, store=ChunkStore(None, "tune-seeds", keys),
                          client=client, name="afstik-tune-arm")  # fmt: skip
        per_seed: dict[int, list] = {sp.seed: [] for sp in specs}
        for inp, res in zip(inputs, done.results, strict=True):
            per_seed[inp["spec"].seed] += res["rows"]
        rows = [per_seed[sp.seed] for sp in specs]
    return [run_tuning(sp, out=out / f"seed{sp.seed}", command=command, log=log, rows=r)
            for sp, r in zip(specs, rows, strict=True)]  # fmt: skip
