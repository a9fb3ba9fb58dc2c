"""One tune, in plain values: [`TuneSpec`][afstik.tuning.spec.TuneSpec].

A [`TuneSpec`][afstik.tuning.spec.TuneSpec] says everything ``afstik tune`` does: the
robot, task and plant, the methods (arms) and their search space, the frozen-gains
ablation, the seed (or seeds), the budget, the objective and its aggregate over the
training scenarios, the quick sets, the inverse, the null-space task and a user's
supervisor spec. It is
the tune's counterpart of [`RunSpec`][afstik.spec.run.RunSpec]:

* built once where input enters (``afstik tune``'s flags, then its ``--config``
  file, then the defaults), every value checked there
  ([`tune_spec`][afstik.tuning.spec.tune_spec]; one-line errors naming the flag or
  the file's key);
* written beside the results as ``tune.toml``
  ([`TuneSpec.to_toml`][afstik.tuning.spec.TuneSpec.to_toml]); ``afstik tune --config
  DIR/tune.toml --out DIR2`` repeats the tune, with the same results;
* handed inward: [`run_tuning`][afstik.tuning.optimizer.run_tuning] and
  [`run_seeds`][afstik.tuning.optimizer.run_seeds] take it, and a folder is resumed only
  by a spec that tunes the same thing ([`TuneSpec.differs`][afstik.tuning.spec.TuneSpec.differs]).

The file's keys are the long flags of ``afstik tune`` without the dashes
(``method`` a list of names, ``seeds`` a list of integers, ``supervisor`` a table
or a spec file relative to the file); the output and cluster flags are not part of
a tune.

Example
-------
>>> spec = tune_spec({"method": "cik", "quick": True})
>>> spec.methods, spec.budget, spec.aggregate
(('cik',), 40, 'cvar:0.2')
>>> print(spec.to_toml().splitlines()[1])
method = ["cik"]
>>> TuneSpec.from_toml(spec.to_toml()) == spec
True
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

from afstik.controllers.inverse import INVERSES
from afstik.errors import InputError, check_choice
from afstik.fuzzy.spec import SupervisorSpec
from afstik.io import read_input_text
from afstik.spec.config import ConfigError
from afstik.spec.toml import dumps
from afstik.tuning.objective import OBJECTIVES, check_aggregate
from afstik.tuning.peer_runs import check_peer_target
from afstik.tuning.scenarios import check_target
from afstik.tuning.spaces import PEER_METHODS, SPACES, TUNABLE_METHODS

__all__ = ["TuneSpec", "tune_spec", "read_tune_spec", "read_tune_file", "parse_tune_file",
           "parse_methods", "parse_seeds", "arms_for", "TUNE_KEYS", "RESUME_FIELDS",
           "DEFAULT_BUDGET", "QUICK_BUDGET", "DEFAULT_AGGREGATE"]  # fmt: skip

#: Default budget: objective evaluations per method (``afstik tune``).
DEFAULT_BUDGET = 400
#: Budget of ``afstik tune --quick``.
QUICK_BUDGET = 40
#: Default aggregate of the training scores: the mean of the worst 20 % (docs/tuning.md).
DEFAULT_AGGREGATE = "cvar:0.2"
#: The keys of a tune file: ``afstik tune``'s flags that say what is tuned.
TUNE_KEYS = ("method", "robot", "task", "plant", "budget", "seed", "seeds", "objective",
             "aggregate", "space", "frozen", "quick", "inverse", "nullspace",
             "supervisor")  # fmt: skip
#: The fields a folder must have been tuned with to be resumed (the budget has its own
#: rule; methods, space and frozen only choose arms and held-out rows).
RESUME_FIELDS = ("robot", "task", "plant", "seed", "objective", "aggregate", "quick",
                 "inverse", "nullspace", "supervisor")  # fmt: skip


@dataclass(frozen=True)
class TuneSpec:
    """One tune, in checked plain values (built by [`tune_spec`][afstik.tuning.spec.tune_spec]).

    ``methods``: the arms' method names (``space`` ``both`` tunes each fuzzy one twice);
    ``budget``: objective evaluations per arm; ``seeds``: several seeds (one folder each)
    instead of ``seed``; ``supervisor``: a user's
    [`SupervisorSpec`][afstik.fuzzy.spec.SupervisorSpec] to tune (one fuzzy method).
    """

    methods: tuple[str, ...]
    robot: str = "planar2"
    task: str | None = None
    plant: str = "kinematic"
    budget: int = DEFAULT_BUDGET
    seed: int = 0
    seeds: tuple[int, ...] | None = None
    objective: str = "iae"
    aggregate: str = DEFAULT_AGGREGATE
    space: str = "full"
    frozen: bool = False
    quick: bool = False
    inverse: str = "dls"
    nullspace: str = "none"
    supervisor: SupervisorSpec | None = None

    def arms(self) -> list:
        """The [`Space`][afstik.tuning.spaces.Space] of every arm
        ([`arms_for`][afstik.tuning.spec.arms_for])."""
        return arms_for(self.methods, self.space, self.supervisor)

    def for_seed(self, seed: int) -> TuneSpec:
        """The spec of one seed of ``seeds`` (what its folder's ``tune.toml`` holds)."""
        return replace(self, seed=int(seed), seeds=None)

    def differs(self, other: TuneSpec) -> tuple | None:
        """``(field, mine, other's)`` of the first `RESUME_FIELDS` field that differs, or None."""
        for name in RESUME_FIELDS:
            a, b = self._plain(name), other._plain(name)
            if a != b:
                return name, a, b
        return None

    def _plain(self, name: str):
        v = getattr(self, name)
        return v.to_dict() if isinstance(v, SupervisorSpec) else v

    def to_config(self) -> dict:
        """Tune-file keys and values (``None`` left out): what
        [`tune_spec`][afstik.tuning.spec.tune_spec] takes back."""
        out: dict[str, Any] = {}
        for f in fields(self):
            v = self._plain(f.name)
            if v is None:
                continue
            key = "method" if f.name == "methods" else f.name
            out[key] = list(v) if isinstance(v, tuple) else v
        return out

    def to_toml(self) -> str:
        """The spec as a tune file (TOML), the supervisor as a table."""
        head = "# afstik tune spec: afstik tune --config tune.toml --out DIR repeats this tune\n"
        return head + dumps(self.to_config())

    @classmethod
    def from_toml(cls, text: str, name: str = "<tune.toml>") -> TuneSpec:
        """Parse and check tune-file text; errors name ``name`` and the key."""
        return tune_spec(parse_tune_file(text, name), {k: f"{name}: {k}" for k in TUNE_KEYS})


def read_tune_spec(path) -> TuneSpec:
    """The checked spec of a tune file (``tune.toml``); one-line errors name the file."""
    name = str(path)
    return tune_spec(read_tune_file(path), {k: f"{name}: {k}" for k in TUNE_KEYS})


def read_tune_file(path) -> dict:
    """The keys and raw values of a tune file, to check with
    [`tune_spec`][afstik.tuning.spec.tune_spec]."""
    name = str(path)
    if Path(name).suffix.lower() != ".toml" or "\x00" in name:
        raise InputError("--config", name, "a .toml tune file (a tune folder's tune.toml)")
    text = read_input_text(Path(name), ConfigError(f"{name}: no such file"), ConfigError)
    return parse_tune_file(text, name)


def parse_tune_file(text: str, name: str) -> dict:
    """The keys and raw values of tune-file ``text``; unknown keys raise InputError."""
    try:
        doc = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, RecursionError, ValueError) as exc:
        raise ConfigError(f"{name}: not valid TOML: {' '.join(str(exc).split())[:200]}") from None
    for key, v in doc.items():
        if key not in TUNE_KEYS:
            raise InputError(f"{name}: key {key!r}", v, "keys " + ", ".join(TUNE_KEYS))
    sup = doc.get("supervisor")
    if isinstance(sup, str) and not Path(sup).is_absolute() and not name.startswith("<"):
        doc["supervisor"] = str(Path(name).parent / sup)
    return doc


# -- checking where input enters ---------------------------------------------------


def tune_spec(values: dict, names: dict | None = None) -> TuneSpec:
    """The checked [`TuneSpec`][afstik.tuning.spec.TuneSpec] of raw ``values`` (flag text or
    tune-file values, by `TUNE_KEYS` key; absent or None: the default).

    ``names`` says how each key was written (``"--budget"``, ``"tune.toml: budget"``)
    for the one-line errors; by default the flag.
    """
    names = names or {}
    nm = lambda k: names.get(k, f"--{k}")  # noqa: E731
    v = {k: x for k, x in values.items() if x is not None}
    robot, task, plant = _target(v, nm)
    quick = _flag(nm("quick"), v.get("quick", False))
    supervisor = None if "supervisor" not in v else _supervisor(nm("supervisor"), v["supervisor"])
    methods = _methods(v, nm, supervisor)
    space = _choice(nm("space"), v.get("space", "full"), (*SPACES, "both", "both-filtered"))
    spec = TuneSpec(
        methods=methods,
        robot=robot,
        task=task,
        plant=plant,
        budget=_budget(nm("budget"), v.get("budget"), quick),
        seed=_int(nm("seed"), v.get("seed", 0), 0),
        seeds=None if "seeds" not in v else parse_seeds(v["seeds"], nm("seeds")),
        objective=_choice(nm("objective"), v.get("objective", "iae"), OBJECTIVES),
        aggregate=_aggregate(nm("aggregate"), v.get("aggregate", DEFAULT_AGGREGATE)),
        space=space,
        frozen=_flag(nm("frozen"), v.get("frozen", False)),
        quick=quick,
        inverse=_choice(nm("inverse"), v.get("inverse", "dls"), INVERSES),
        nullspace=_nullspace(nm("nullspace"), v.get("nullspace", "none"), robot),
        supervisor=supervisor,
    )
    sup = v.get("supervisor")
    _check_arms(spec, sup if isinstance(sup, str) else nm("supervisor"), nm)
    check_peer_target(spec.methods, robot, task)
    return spec


def _nullspace(name: str, value, robot: str) -> str:
    """The null-space task of every run: a URDF robot's only (a planar arm has none)."""
    from afstik.controllers.nullspace import SECONDARY

    ns = _choice(name, value, SECONDARY)
    if ns != "none" and robot in ("planar2", "planar3"):
        raise InputError(name, ns, "none with a planar arm (a null-space task needs a URDF robot)")
    return ns


def _target(v: dict, nm) -> tuple:
    try:
        return check_target(v.get("robot", "planar2"), v.get("task"), v.get("plant", "kinematic"))
    except InputError as exc:
        raise InputError(nm(exc.field.lstrip("-")), exc.value, exc.allowed) from None


def _methods(v: dict, nm, supervisor) -> tuple:
    from afstik.spec.defaults import DEFAULTS

    if "method" in v:
        m = v["method"]
        text = ",".join(map(str, m)) if isinstance(m, list) else m
        return tuple(parse_methods(text, nm("method")))
    if supervisor is not None:
        return (DEFAULTS["run.method"],)
    raise InputError(nm("method"), None, "method names (required without --supervisor)")


def _check_arms(spec: TuneSpec, sup_name: str, nm) -> None:
    """The arms exist; a spec's own errors name its file (or the tune file's key)."""
    try:
        spec.arms()
    except InputError as exc:
        if exc.field.startswith("--") or spec.supervisor is None:
            raise InputError(nm(exc.field.lstrip("-")), exc.value, exc.allowed) from None
        raise InputError(f"{sup_name}: {exc.field}", exc.value, exc.allowed) from None


def _supervisor(name: str, value) -> SupervisorSpec:
    from afstik.fuzzy import formats

    if isinstance(value, SupervisorSpec):
        return value
    if isinstance(value, dict):
        return SupervisorSpec.from_dict(value, where=name)
    if not isinstance(value, str) or not value.strip() or "\x00" in value:
        raise InputError(name, value, "a .toml/.fll/.fis supervisor file or a table")
    try:
        return formats.load(value)
    except InputError as exc:
        if exc.field != "supervisor":
            raise
        raise InputError(name, exc.value, exc.allowed) from None


def _choice(name: str, value, choices) -> str:
    return check_choice(name, value, choices)


def _aggregate(name: str, value) -> str:
    try:
        return check_aggregate(value)
    except InputError:
        raise InputError(name, value, "mean, max or cvar:ALPHA (0 < ALPHA <= 1)") from None


def _flag(name: str, value) -> bool:
    if not isinstance(value, bool):
        raise InputError(name, value, "true or false")
    return value


def _int(name: str, value, low: int) -> int:
    if isinstance(value, bool):
        raise InputError(name, value, f"an integer >= {low}")
    t = str(value).strip()
    if not t.isdigit() or int(t) < low or int(t) >= 2**63:
        raise InputError(name, value, f"an integer >= {low}")
    return int(t)


def _budget(name: str, value, quick: bool) -> int:
    if value is None:
        return QUICK_BUDGET if quick else DEFAULT_BUDGET
    return _int(name, value, 1)


def parse_methods(text: str, name: str = "--method") -> list[str]:
    """``--method`` as a list: comma-separated names or ``all``; one-line error otherwise."""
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
            raise InputError(name, text, f"names among {', '.join(known)} (peers: URDF "
                             "robots) or all (afstik's five)")  # fmt: skip
    return out


def parse_seeds(text, name: str = "--seeds") -> tuple[int, ...]:
    """``--seeds`` as a tuple: ``A-B`` (inclusive), comma-separated integers >= 0, or a list."""
    allowed = "seeds as A-B (A <= B) or comma-separated integers >= 0, e.g. 0-9"
    if isinstance(text, list):
        if not all(isinstance(x, int) and not isinstance(x, bool) for x in text):
            raise InputError(name, text, allowed)
        out = list(text)
    else:
        t = str(text).strip()
        try:
            if "-" in t:
                a, b = (int(x) for x in t.split("-"))
                out = list(range(a, b + 1))
            else:
                out = [int(x) for x in t.split(",")]
        except ValueError:
            raise InputError(name, text, allowed) from None
    if not out or min(out) < 0 or len(set(out)) != len(out) or max(out) >= 2**63:
        raise InputError(name, text, allowed)
    return tuple(out)


# -- the arms ----------------------------------------------------------------------


def arms_for(methods, space: str = "full", supervisor=None) -> list:
    """The [`Space`][afstik.tuning.spaces.Space] of every arm: ``space`` is full, reduced or both.

    ``reduced`` and ``both`` change the fuzzy methods only (``both`` tunes each
    fuzzy method in both spaces, the full one first); the ``-filtered`` spaces
    add the supervisor's filter time constants (``both-filtered``: both of them).
    With ``supervisor`` (a
    [`SupervisorSpec`][afstik.fuzzy.spec.SupervisorSpec]) there is one arm, that spec's
    [`SupervisorSpace`][afstik.tuning.supervisor_space.SupervisorSpace] for the one fuzzy
    method of ``methods``.
    """
    from afstik.tuning.spaces import FUZZY_METHODS, space_for

    check_choice("space", space, (*SPACES, "both", "both-filtered"))
    if supervisor is not None:
        return [_supervisor_arm(methods, space, supervisor)]
    pairs = {"both": ("full", "reduced"), "both-filtered": ("full-filtered", "reduced-filtered")}
    out = []
    for m in methods:
        if m in FUZZY_METHODS and space != "full":
            out += [space_for(m, sp) for sp in pairs.get(space, (space,))]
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
