"""One tuning evaluation's time, beside its runs' loop time and the raw calls its steps make.

    python benchmarks/tune_eval.py --robot panda --plant mujoco [--repeat 5] [--full]
    python benchmarks/tune_eval.py --robot planar2

In one process, on the training set of ``afstik tune`` (``--quick`` sets unless
``--full``), for one candidate (CIK, Kp = Kd = 300) it prints the median wall time
(and CPU time) of:

* ``rebuilt``: the evaluation as it was, every run built from its spec again
  (MuJoCo model, path, start, noise: ``evaluate_runs``);
* ``built once``: the evaluation of ``Objective.evaluate``, the set's runs built
  once and only the controller made per candidate;
* ``loops``: the sum, over the set's runs, of one ``simulate`` call each (the
  loops alone, the part no caching removes);
* ``raw`` (a dynamic plant only): the calls each step of those runs must make,
  timed alone in a bare Python loop of the same length: Pinocchio's
  ``computeJointJacobiansTimeVariation`` on the controller's model, its
  ``rnea`` on the torque layer's model and MuJoCo's ``mj_step`` (each sub-step);

and checks that both evaluations give the same value. The ratios are the built-once
evaluation over the loops and over the raw calls. The two evaluations
alternate, ``--repeat`` times each. The machine's load changes the numbers;
compare the columns of one run, not runs.
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace


def _timed(fn) -> tuple[float, float, object]:
    """``(wall s, CPU s of this process, fn())``."""
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return time.perf_counter() - w, time.process_time() - c, out


def main() -> None:
    from afstik.sim.simulator import simulate
    from afstik.spec.build import with_controller
    from afstik.tuning.objective import Objective, built_runs, evaluate_runs
    from afstik.tuning.scenarios import scenario_set
    from afstik.tuning.spaces import scenario_fields

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="planar2")
    p.add_argument("--plant", default="kinematic")
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--full", action="store_true", help="the default training set, not --quick's")
    a = p.parse_args()
    task = None if a.robot in ("planar2", "planar3") else "position"
    train = scenario_set("train", a.robot, 0, not a.full, task, a.plant)
    obj = Objective(train, "iae")
    params = {"method": "cik", "kp": 300.0, "kd": 300.0}
    runs = [replace(s.scenario, **scenario_fields(params)) for s in obj.scenarios]
    obj.evaluate(params)  # warm: compiled kernels, the set built once
    olds, news = [], []
    for _ in range(a.repeat):  # alternated, so a change of the machine's load hits both
        *t, ev_old = _timed(lambda: evaluate_runs(runs, obj.metric, obj.ref))
        olds.append(t)
        *t, ev_new = _timed(lambda: obj.evaluate(params))
        news.append(t)

    def loops() -> list:
        total = [0.0, 0.0]
        for b0, r in zip(built_runs(obj.key, obj.scenarios), runs, strict=True):
            b = with_controller(b0, r)
            kw = {**b.simulate_kwargs(), "check_reach": False}
            w, c, _ = _timed(lambda b=b, kw=kw: simulate(b.controller, b.trajectory, b.q0, **kw))
            total = [total[0] + w, total[1] + c]
        return total

    loop = [loops() for _ in range(a.repeat)]
    built = built_runs(obj.key, obj.scenarios)
    raw = [_raw_calls(built) for _ in range(a.repeat)] if built[0].dynamics is not None else []
    print(f"{a.robot} ({a.plant}), {len(runs)} training runs, median of {a.repeat}; "
          f"same value: {ev_old == ev_new}")  # fmt: skip
    print("| time | rebuilt (s) | built once (s) | loops (s) | raw calls (s) "
          "| built once / loops | built once / raw |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    for i, name in enumerate(("wall", "CPU")):
        old, new, lp = (statistics.median(x[i] for x in xs) for xs in (olds, news, loop))
        rw = statistics.median(x[i] for x in raw) if raw else float("nan")
        print(f"| {name} | {old:.4f} | {new:.4f} | {lp:.4f} | {rw:.4f} "
              f"| {new / lp:.2f} | {new / rw:.2f} |")  # fmt: skip


def _raw_calls(built: list) -> list:
    """``[wall s, CPU s]`` of the raw calls of every run of ``built`` (module docstring)."""
    total = [0.0, 0.0]
    for b in built:
        w, c, _ = _timed(lambda b=b: _raw_run(b))
        total = [total[0] + w, total[1] + c]
    return total


def _raw_run(b) -> None:
    """One run's raw calls: as many steps as the run, at its start posture, at rest."""
    import mujoco
    import numpy as np
    import pinocchio as pin

    from afstik.fast.urdf_step import _urdf_of

    dyn = b.dynamics
    robot, _ = _urdf_of(b.controller.model)
    model, data = robot.model, robot.model.createData()
    rmodel = dyn.inverse_dynamics.model
    rdata = rmodel.createData()
    m, d = dyn.model, dyn.data
    q = np.array(b.q0, dtype=float)
    zero = np.zeros_like(q)
    mujoco.mj_resetData(m, d)
    for _ in range(int(round(b.duration / b.spec.dt)) + 1):
        pin.computeJointJacobiansTimeVariation(model, data, q, zero)
        pin.rnea(rmodel, rdata, q, zero, zero)
        for _ in range(dyn.substeps):
            mujoco.mj_step(m, d)


if __name__ == "__main__":
    main()
