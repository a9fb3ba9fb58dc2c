"""The result of ``afstik tune``: best parameters, every evaluation, held-out rows.

[`TuningResult`][afstik.tuning.result.TuningResult] carries its tools:
[`save`][afstik.tuning.result.TuningResult.save] writes the folder atomically through
[`afstik.io`][afstik.io] and [`plot`][afstik.tuning.result.TuningResult.plot] draws the convergence
of every method.

Files written by [`save`][afstik.tuning.result.TuningResult.save]:

* ``best_<method>.toml``: an experiment file that ``afstik run --config`` takes
  as it is (the paper's path and start for the robot, the tuned settings);
* ``best_<peer>.toml`` for pink and mink: the same keys (``task-gain``, ``kp``,
  ``kd``), which [`load_best`][afstik.tuning.peer_runs.load_best] reads (``afstik run``
  does not run the peers);
* ``best_<method>.supervisor.toml``: a fuzzy arm's tuned supervisor spec, which
  ``best_<method>.toml`` names (loadable by ``afstik run --supervisor`` and
  ``afstik tune --supervisor``);
* ``tuning.json``: the settings and every evaluation (parameters, objective,
  status, per-scenario scores) of every method;
* ``heldout.csv`` / ``heldout.md``: see [`afstik.tuning.report`][afstik.tuning.report];
* ``convergence.png``: best objective so far against evaluations.

Example
-------
>>> print(best_toml("planar2", {"method": "cik", "kp": 300.0, "kd": 35.5}, "# tuned"), end="")
# tuned
robot = "planar2"
method = "cik"
kp = 300.0
kd = 35.5
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field
from pathlib import Path

from afstik.io import write_bytes, write_json, write_text
from afstik.tuning.peer_runs import is_peer
from afstik.tuning.report import convergence_figure, heldout_csv, heldout_markdown
from afstik.tuning.spaces import has_supervisor, scenario_fields

__all__ = ["TuningResult", "best_toml", "TOML_KEYS"]

#: Scenario field -> experiment-file key.
TOML_KEYS = {
    "kp": "kp",
    "kd": "kd",
    "ki": "ki",
    "k1": "k1",
    "input_range": "input-range",
    "kp_range": "kp-range",
    "kd_range": "kd-range",
    "kd_mode": "kd-mode",
    "tnorm": "tnorm",
    "task_gain": "task-gain",
}


def _toml_value(v) -> str:
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, tuple | list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, bool):
        return "true" if v else "false"
    return repr(float(v))


def best_toml(robot: str, params: dict, header: str = "", supervisor: str = "",
              base: dict | None = None) -> str:  # fmt: skip
    """The experiment file of tuned ``params`` (settings from `Space.decode`).

    Settings that make a supervisor spec (``levels`` or ``supervisor`` among them) are
    written as ``supervisor = "<supervisor>"``, the name of the spec file beside it.
    ``base``: experiment-file keys of the paper run besides robot and method (a URDF
    robot's ``task``, ``plant``, ``duration``), written after ``robot``.
    """
    lines = [header] if header else []
    lines.append(f"robot = {_toml_value(robot)}")
    lines += [f"{k} = {_toml_value(v)}" for k, v in (base or {}).items()]
    lines.append(f"method = {_toml_value(params['method'])}")
    if has_supervisor(params):
        return "\n".join([*lines, f"supervisor = {_toml_value(supervisor)}"]) + "\n"
    for k, v in params.items():
        if k == "method":
            continue
        lines.append(f"{TOML_KEYS[k]} = {_toml_value(v)}")
    return "\n".join(lines) + "\n"


@dataclass
class TuningResult:
    """What ``afstik tune`` found: ``best`` per method, all ``evaluations``, held-out ``rows``."""

    robot: str
    settings: dict
    best: dict
    evaluations: dict
    rows: list = field(default_factory=list)
    #: Experiment-file keys of the paper run besides robot and method (see `best_toml`).
    base: dict = field(default_factory=dict)

    def plot(self):
        """The convergence figure (a matplotlib Figure)."""
        return convergence_figure(self.evaluations)

    def tuning_doc(self) -> dict:
        """The ``tuning.json`` document."""
        return {
            "settings": self.settings,
            "best": self.best,
            "methods": {
                m: {"evaluations": evs, "count": len(evs)} for m, evs in self.evaluations.items()
            },
        }

    def save_progress(self, out_dir) -> Path:
        """Write ``tuning.json`` only (after every generation)."""
        write_json(Path(out_dir) / "tuning.json", self.tuning_doc())
        return Path(out_dir)

    def save(self, out_dir) -> Path:
        """Write every file (atomically each); returns the folder."""
        out = Path(out_dir)
        cmd = self.settings.get("command", "")
        for m, p in self.best.items():
            header = (
                f"# afstik tune: best {m} for {self.robot} (objective "
                f"{self.settings.get('objective')}, budget {self.settings.get('budget')}, "
                f"seed {self.settings.get('seed')}); {cmd}\n"
                f"# reproduce the paper row: afstik run --config best_{m}.toml --out R"
            )
            if is_peer(p):  # not an afstik run: a peer's settings (peer_runs.load_best reads it)
                header = header.split("\n")[0] + (
                    "\n# a peer's settings: afstik.tuning.peer_runs.load_best reads them; "
                    "python benchmarks/peers.py --tuned DIR runs them"
                )
            sup = ""
            if has_supervisor(p):
                from afstik.fuzzy.formats import dumps

                sup = f"best_{m}.supervisor.toml"
                spec = scenario_fields(p)["supervisor"]
                write_text(out / sup, header.split("\n")[0] + "\n" + dumps(spec, "toml"))
            write_text(out / f"best_{m}.toml", best_toml(self.robot, p, header, sup, self.base))
        write_json(out / "tuning.json", self.tuning_doc())
        if self.rows:
            write_text(out / "heldout.csv", heldout_csv(self.rows))
            metric = self.settings.get("metric", "IAE")
            meta = {"robot": self.robot, "command": cmd, "best": self.best}
            write_text(out / "heldout.md", heldout_markdown(self.rows, metric, meta))
        buf = io.BytesIO()
        self.plot().savefig(buf, format="png", dpi=100)
        write_bytes(out / "convergence.png", buf.getvalue())
        return out
