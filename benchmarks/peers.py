"""Peer IK libraries (pink, mink) beside afstik's methods, on the same MuJoCo plant.

    python benchmarks/peers.py [--duration 10] [--payloads 0,1,3]
    python benchmarks/peers.py --tune 20        # tune every method and peer first (below)

Every row drives the same plant (:class:`afstik.plants.mujoco.MujocoPlant`:
the Panda's URDF in MuJoCo, an unmodelled payload of 0, 1 or 3 kg at the
hand, URDF joint damping and effort limits, joint limits enforced by
clamping) on the same path (the default 3-D figure-eight from the reference
posture) with the same control period (dt = 1 ms), through the same torque
layer (Pinocchio's RNEA on the nominal model, ``MujocoPlant.step``), in one
loop (:func:`run`), so that the CPU times are comparable.

* afstik's five methods with the paper's defaults, and CIK with kp = 1e4,
  kd = 200: the controller's ``step`` gives ``qdd``.
* pink (Pinocchio) and mink (MuJoCo), :mod:`afstik.peers`: a velocity-level IK
  each period (a FrameTask on the task frame's position and a PostureTask towards
  the start posture, QP solver daqp), integrated into a reference ``q_ref`` that a
  joint-space computed-torque layer tracks (:class:`afstik.peers.VelocityIK`):

      qdd = qdd_ref + Kd (qd_ref - qd) + Kp (q_ref - q),
      qd_ref = v_k,  qdd_ref = (v_k - v_{k-1}) / dt,
      task gain 1, Kp = 1e4 s^-2, Kd = 200 s^-1   (untuned: critically damped, 100 rad/s)

* with ``--tune BUDGET`` (or ``--tuned DIR``): a tuned row ``<arm> tuned`` for
  every method and peer. ``--tune`` first runs ``afstik tune --robot panda
  --plant mujoco --method all,pink,mink --quick --budget BUDGET`` into
  ``benchmarks/results/peers_tune`` (resumable; a finished folder is reused), the
  same CMA-ES, budget, training scenarios and objective (IAE) for every arm, and
  adds its held-out table (test, ood, paper) and the CPU time of one training
  evaluation per arm to ``peers.md``.

Reported per run: max and RMS position error after the first 2 s (mm), peak
|tau| and its fraction of the joint's limit, torque clips, and the CPU time
per control step (process time), for the controller's step alone and for
the whole step (controller + torque layer + MuJoCo + clamp), each also as a
ratio to RRBSI-AFSTIK's in the same process. Writes
``benchmarks/results/peers.md`` and ``peers.json``. Needs
``pip install ".[robots,mujoco,tune,bench]"``.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "src"))

from afstik.controllers import make_controller  # noqa: E402
from afstik.kinematics.urdf import load_robot  # noqa: E402
from afstik.paths.spatial import path_for_robot  # noqa: E402
from afstik.peers import DEFAULT_GAINS, PEERS, make_peer  # noqa: E402
from afstik.peers.base import ORIENTATION_COST, POSITION_COST, POSTURE_COST, SOLVER  # noqa: E402
from afstik.plants.mujoco import MujocoPlant  # noqa: E402
from afstik.sim.limits import JointLimits  # noqa: E402
from afstik.spec.build import build_run  # noqa: E402
from afstik.spec.run import RunSpec  # noqa: E402
from afstik.tuning.peer_runs import gains_of  # noqa: E402
from afstik.tuning.spaces import PEER_METHODS, TUNABLE_METHODS, scenario_fields  # noqa: E402

#: (label, method, gains) of the afstik rows: the paper's defaults, and CIK's high-gain row.
AFSTIK = (
    ("cik", "cik", {}),
    ("cik kp=1e4 kd=200", "cik", {"kp": 1e4, "kd": 200.0}),
    ("csosm-aik", "csosm-aik", {}),
    ("afstik", "afstik", {}),
    ("rrb-afstik", "rrb-afstik", {}),
    ("rrbsi-afstik", "rrbsi-afstik", {}),
)
TRANSIENT = 2.0  # s
DT = 1e-3  # s
#: Where ``--tune`` tunes (resumable) and ``--tuned`` reads by default.
TUNE_DIR = HERE / "results" / "peers_tune"
REFERENCE = "rrbsi-afstik"  # the row the CPU-time ratios divide by


class Driver:
    """A controller on the sampled path: ``qdd_k = controller.step(q, qd, x_d[k], xd_d[k],
    xdd_d[k], dt)`` (afstik's methods and the peers alike, :mod:`afstik.peers`)."""

    def __init__(self, controller, x_d, xd_d, xdd_d, dt: float):
        self.controller, self.dt = controller, dt
        self.x_d, self.xd_d, self.xdd_d = x_d, xd_d, xdd_d
        controller.reset()

    def step(self, q: np.ndarray, qd: np.ndarray, k: int) -> np.ndarray:
        """Joint acceleration (rad/s^2) at sample ``k`` from the state (rad, rad/s)."""
        x_d, xd_d, xdd_d = self.x_d, self.xd_d, self.xdd_d
        return self.controller.step(q, qd, x_d[k], xd_d[k], xdd_d[k], self.dt)


def tuned_controller(params: dict, robot):
    """The controller of tuned settings (``afstik tune``'s ``best``: a method's or a peer's)."""
    if params["method"] in PEERS:
        return make_peer(params["method"], robot, **gains_of(params))
    spec = RunSpec(robot="panda", plant="mujoco", **scenario_fields(params))
    return build_run(spec).controller


def make_driver(label: str, robot, x_d, xd_d, xdd_d, dt: float = DT, tuned=None):
    """The driver of one row: an afstik label of :data:`AFSTIK`, ``pink`` / ``mink`` (their
    defaults) or ``<arm> tuned`` (settings ``tuned[arm]``)."""
    if label.endswith(" tuned"):
        ctrl = tuned_controller(tuned[label[: -len(" tuned")]], robot)
    elif label in PEERS:
        ctrl = make_peer(label, robot)
    else:
        method, gains = next((m, g) for lab, m, g in AFSTIK if lab == label)
        ctrl = make_controller(method, robot, **gains)
    return Driver(ctrl, x_d, xd_d, xdd_d, dt)


def run(
    label: str, payload: float, duration: float, robot=None, dt: float = DT, tuned=None
) -> dict:
    """One run of ``label`` on the Panda figure-eight with ``payload`` kg; returns the row.

    Also returns, under ``q`` and ``err_m``, the joint trajectory (rad) and the
    position error norm (m) per sample.
    """
    robot = robot or load_robot("panda")
    n_steps = int(round(duration / dt))
    traj = path_for_robot(robot, robot.q_ref, "figure-eight")
    x_d, xd_d, xdd_d = traj.evaluate(np.arange(n_steps) * dt)
    driver = make_driver(label, robot, x_d, xd_d, xdd_d, dt, tuned)
    plant = MujocoPlant(robot, payload=payload)
    limits = JointLimits.from_robot(robot, "enforce")
    plant.reset()
    limits.reset()
    q, qd = limits.clamp(robot.q_ref.copy(), np.zeros(robot.n_joints), 0)
    Q = np.empty((n_steps, robot.n_joints))
    err = np.empty(n_steps)
    ctrl_ns = step_ns = 0
    clock = time.process_time_ns
    for k in range(n_steps):
        Q[k] = q
        err[k] = np.linalg.norm(robot.fk(q)[:3] - x_d[k])
        t0 = clock()
        qdd = driver.step(q, qd, k)
        t1 = clock()
        q, qd = plant.step(q, qd, qdd, dt)
        q, qd = limits.clamp(q, qd, k + 1)
        t2 = clock()
        ctrl_ns += t1 - t0
        step_ns += t2 - t0
        if not np.all(np.isfinite(q)):
            raise RuntimeError(f"{label}, {payload:g} kg: the state diverged at t = {k * dt:g} s")
    rec = plant.finish(n_steps)["torque"]
    late = np.arange(n_steps) * dt >= TRANSIENT
    lim = np.array([np.inf if v is None else v for v in rec["torque_limits"]])
    peak = np.array(rec["max_abs_tau"])
    j = int(np.argmax(peak / lim))
    e = err[late]
    return {
        "method": label,
        "payload_kg": payload,
        "max_pos_err_mm": float(e.max() * 1e3) if e.size else float("nan"),
        "rms_pos_err_mm": float(np.sqrt(np.mean(e**2)) * 1e3) if e.size else float("nan"),
        "peak_tau_Nm": float(peak[j]),
        "peak_tau_joint": j + 1,
        "peak_tau_of_limit": float(peak[j] / lim[j]),
        "max_commanded_tau_Nm": float(max(rec["max_abs_tau_commanded"])),
        "torque_clips": int(rec["torque_clips"]),
        "ctrl_us_per_step": ctrl_ns / n_steps / 1e3,
        "step_us_per_step": step_ns / n_steps / 1e3,
        "q": Q,
        "err_m": err,
    }


def add_ratios(rows: list[dict]) -> None:
    """CPU-time ratios to the REFERENCE row with the same payload, in place."""
    for r in rows:
        ref = next(
            x for x in rows if x["method"] == REFERENCE and x["payload_kg"] == r["payload_kg"]
        )
        r["ctrl_ratio"] = r["ctrl_us_per_step"] / ref["ctrl_us_per_step"]
        r["step_ratio"] = r["step_us_per_step"] / ref["step_us_per_step"]


def markdown(rows, duration: float) -> str:
    lines = [
        f"#### Panda figure-eight on the MuJoCo plant: afstik and peers ({duration:g} s, "
        f"dt = {DT * 1e3:g} ms, errors after {TRANSIENT:g} s)",
        "",
        "| method | payload (kg) | max pos. error (mm) | RMS pos. error (mm) | peak torque "
        "(N m, joint, of limit) | torque clips | controller CPU per step (µs, ratio) | "
        "whole step CPU (µs, ratio) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['method']} | {r['payload_kg']:g} | {r['max_pos_err_mm']:.3g} | "
            f"{r['rms_pos_err_mm']:.3g} | {r['peak_tau_Nm']:.3g} (j{r['peak_tau_joint']}, "
            f"{100 * r['peak_tau_of_limit']:.0f} %) | {r['torque_clips']} | "
            f"{r['ctrl_us_per_step']:.0f} ({r['ctrl_ratio']:.2f}) | "
            f"{r['step_us_per_step']:.0f} ({r['step_ratio']:.2f}) |"
        )
    lines.append("")
    lines.append(f"Ratios: CPU time over {REFERENCE}'s with the same payload, same process.")
    return "\n".join(lines) + "\n"


def tune(budget: int, out: Path = TUNE_DIR):
    """``afstik tune`` of every method and peer on the Panda MuJoCo plant (quick sets), into
    ``out``; a finished folder (its held-out rows written) with the same settings is reused."""
    from afstik.tuning.optimizer import run_tuning
    from afstik.tuning.spec import tune_spec

    methods = [*TUNABLE_METHODS, *PEER_METHODS]
    done = (out / "heldout.csv").is_file() and (out / "tuning.json").is_file()
    if done:
        settings = json.loads((out / "tuning.json").read_text())["settings"]
        done = settings["budget"] == budget and settings["methods"] == methods
    if not done:
        cmd = f"python benchmarks/peers.py --tune {budget}"
        spec = tune_spec({"method": ",".join(methods), "robot": "panda", "plant": "mujoco",
                          "task": "position", "quick": True, "budget": budget,
                          "aggregate": "mean"})  # fmt: skip
        run_tuning(spec, out=out, command=cmd, log=print)
    return out


def read_tuned(folder: Path) -> tuple:
    """``(best, settings, held-out rows)`` of a finished ``afstik tune`` folder."""
    import csv

    doc = json.loads((folder / "tuning.json").read_text())
    with open(folder / "heldout.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    return doc["best"], doc["settings"], rows


def eval_cost(arms, settings: dict) -> dict:
    """CPU time (s, process time) of one training-set evaluation of each arm at its defaults."""
    from afstik.tuning.objective import Objective
    from afstik.tuning.scenarios import scenario_set
    from afstik.tuning.spaces import space_for

    train = scenario_set("train", "panda", settings["seed"], settings["quick"], "position",
                         "mujoco")  # fmt: skip
    obj = Objective(train, settings["objective"])
    out = {}
    for arm in arms:
        params = {"method": arm, **space_for(arm).decode(space_for(arm).default_u())}
        obj.evaluate(params)  # compiled kernels and imports warm
        t0 = time.process_time()
        obj.evaluate(params)
        out[arm] = time.process_time() - t0
    return out


def heldout_table(rows: list, settings: dict, cost: dict) -> str:
    """Mean IAE (m s) per held-out set, default and tuned, of every arm."""
    sets = ("test", "ood", "paper")
    n_steps = {st: 0 for st in sets}
    lines = [
        f"#### Tuned alike: held-out IAE on the Panda MuJoCo plant (budget {settings['budget']} "
        f"evaluations per arm, quick sets; objective {settings['objective']})",
        "",
        "| arm | tuned | "
        + " | ".join(f"{st} mean IAE (m s)" for st in sets)
        + " | runs not ok | one training evaluation (CPU s) |",
        "|---|---|" + "---|" * len(sets) + "---|---|",
    ]
    arms = list(dict.fromkeys(r["method"] for r in rows))
    for arm in arms:
        for tuned in ("no", "yes"):
            mine = [r for r in rows if r["method"] == arm and r["tuned"] == tuned]
            cells = []
            for st in sets:
                v = [float(r["IAE"]) if r["status"] == "ok" else float("inf")
                     for r in mine if r["set"] == st]  # fmt: skip
                n_steps[st] = len(v)
                cells.append(f"{np.mean(v):.4g}" if np.all(np.isfinite(v)) else "not ok")
            bad = sum(r["status"] != "ok" for r in mine)
            c = f"{cost[arm]:.2f}" if tuned == "no" and arm in cost else ""
            lines.append(f"| {arm} | {tuned} | " + " | ".join(cells) + f" | {bad}/{len(mine)} "
                         f"| {c} |")  # fmt: skip
    lines += ["", "Scenarios per set: " + ", ".join(f"{st} {n}" for st, n in n_steps.items())
              + "; IAE summed over x, y, z; a mean over a run that is not ok (diverged, or "
              "degraded: held at its joint limits or off the path) reads `not ok`."]  # fmt: skip
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=10.0, help="simulated seconds (default 10)")
    p.add_argument("--payloads", default="0,1,3", help="payloads in kg (default 0,1,3)")
    p.add_argument("--tune", type=int, metavar="BUDGET",
                   help="tune every method and peer first (afstik tune, quick sets) with BUDGET "
                   "evaluations per arm, into benchmarks/results/peers_tune")  # fmt: skip
    p.add_argument(
        "--tuned",
        type=Path,
        metavar="DIR",
        help="add tuned rows from a finished afstik tune folder (best_*.toml)",
    )
    a = p.parse_args()
    payloads = [float(v) for v in a.payloads.split(",")]
    folder = tune(a.tune) if a.tune is not None else a.tuned
    best, settings, held = read_tuned(folder) if folder is not None else ({}, {}, [])
    robot = load_robot("panda")
    labels = [lab for lab, _, _ in AFSTIK] + list(PEERS) + [f"{m} tuned" for m in best]
    rows = []
    for payload in payloads:
        for label in labels:
            r = run(label, payload, a.duration, robot, tuned=best)
            del r["q"], r["err_m"]
            rows.append(r)
            print(
                f"{label:>18} {payload:g} kg: max {r['max_pos_err_mm']:.3g} mm, rms "
                f"{r['rms_pos_err_mm']:.3g} mm, clips {r['torque_clips']}, ctrl "
                f"{r['ctrl_us_per_step']:.0f} us, step {r['step_us_per_step']:.0f} us",
                flush=True,
            )
    add_ratios(rows)
    md = markdown(rows, a.duration)
    if folder is not None:
        cost = eval_cost(list(best), settings)
        md += "\n" + heldout_table(held, settings, cost)
        md += "\nTuned settings (`best_<arm>.toml` in the tune folder):\n\n"
        md += "".join(f"- {m}: {_shown(p)}\n" for m, p in best.items())
    print(md)
    from importlib.metadata import version

    stamp = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    meta = {
        "generated": stamp,
        "command": ("python benchmarks/peers.py " + " ".join(sys.argv[1:])).strip(),
        "machine": platform.platform(),
        "python": platform.python_version(),
        "versions": {k: version(k) for k in ("mujoco", "pin", "pin-pink", "mink", "daqp")},
        "peer_defaults": DEFAULT_GAINS,
        "peer_tasks": {
            "position_cost": POSITION_COST,
            "orientation_cost": ORIENTATION_COST,
            "posture_cost": POSTURE_COST,
            "solver": SOLVER,
        },
        "tuned": best,
        "tune_settings": settings,
    }
    from afstik.io import write_text

    out = HERE / "results"
    out.mkdir(exist_ok=True)
    vers = ", ".join(f"{k} {v}" for k, v in meta["versions"].items())
    write_text(out / "peers.md", f"From `{meta['command']}` ({stamp}; {vers}).\n\n" + md)
    write_text(out / "peers.json", json.dumps({"meta": meta, "rows": rows}, indent=2) + "\n")


def _shown(params: dict) -> str:
    """Tuned settings in one line (a fuzzy supervisor by its ranges and widths)."""
    keep = ("task_gain", "kp", "kd", "ki", "k1", "e_range", "e_dot_range", "kp_range", "kd_range",
            "kd_mode", "tnorm", "output")  # fmt: skip
    cells = []
    for k in keep:
        if k in params:
            v = params[k]
            v = "(" + ", ".join(f"{x:.4g}" for x in v) + ")" if isinstance(v, list) else v
            cells.append(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}")
    return ", ".join(cells)


if __name__ == "__main__":
    main()
