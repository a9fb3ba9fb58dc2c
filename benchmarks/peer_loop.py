"""The loop around a peer: readable and lean loops against the peer's solve and MuJoCo alone.

    python benchmarks/peer_loop.py [--peer pink] [--scenario 0] [--duration 4] [--repeats 3]

On one Panda MuJoCo training scenario of ``afstik tune``
(``scenario_set("train", "panda", 0, False, "position", "mujoco")``, the first
by default: nominal, URDF torque limits, joint limits enforced), in one
process, CPU time (process time) per control step of:

(a) ``simulate(..., backend="python")``: the readable loop;
(b) ``simulate(..., backend="lean")``: the lean loop (``afstik.fast.lean_loop``);
(c) the peer's ``step`` alone, called on the states (a) recorded (reset first,
    the same path samples): the QP solve and the peer's own wrapper;
(d) the raw plant calls alone on those states and commands: Pinocchio's
    ``rnea`` into its data in place, ``qpos``, ``qvel``, ``qfrc_applied``
    written through MuJoCo's views, one ``mj_step``.

Each is the best of ``--repeats`` (the machine may be shared: the least
disturbed repeat). Prints the table and the ratio ``lean / (solve + raw)``
(the goal is <= 1.3: the loop costs at most 30 % on top of the calls that
must be made). Needs ``pip install ".[robots,mujoco,tune,peers]"``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "src"))

from afstik.peers import PEERS, make_peer  # noqa: E402
from afstik.sim.simulator import simulate  # noqa: E402
from afstik.spec.build import build_run  # noqa: E402
from afstik.tuning.scenarios import scenario_set  # noqa: E402


def built_scenario(index: int, duration: float | None):
    """The built run of training scenario ``index`` and its simulate keywords."""
    train = scenario_set("train", "panda", 0, False, "position", "mujoco")
    b = build_run(train[index].scenario)
    kw = b.simulate_kwargs()
    kw.update(check_reach=False)
    if duration:
        kw["duration"] = duration
    return train[index].name, b, kw


def loop_cost(peer: str, b, kw: dict, backend: str):
    """CPU s per step of one ``simulate`` on ``backend``, and its result."""
    ctrl = make_peer(peer, b.kinematics)
    t0 = time.process_time()
    res = simulate(ctrl, b.trajectory, b.q0, **{**kw, "backend": backend})
    return (time.process_time() - t0) / res.n_samples, res


def solve_cost(peer: str, b, res) -> tuple[float, np.ndarray]:
    """CPU s per step of the peer's ``step`` alone on ``res``'s states; the commands."""
    ctrl = make_peer(peer, b.kinematics)
    ctrl.reset()
    x_d, xd_d, xdd_d = b.trajectory.evaluate(res.t)
    dt = res.meta["dt"]
    Q, QD = res.q, res.qd
    qdd = np.empty_like(Q)
    step = ctrl.step
    t0 = time.process_time()
    for k in range(len(Q)):
        qdd[k] = step(Q[k], QD[k], x_d[k], xd_d[k], xdd_d[k], dt)
    return (time.process_time() - t0) / len(Q), qdd


def raw_cost(plant, res, qdd: np.ndarray) -> float:
    """CPU s per step of ``rnea`` + writing MuJoCo's state and torque + ``mj_step``."""
    import mujoco
    import pinocchio as pin

    layer = plant.inverse_dynamics
    model, data = layer.model, layer.model.createData()
    m, d, o = plant.model, plant.data, plant.joint_index
    plant.set_period(res.meta["dt"])
    qpos, qvel, qfrc, tau = d.qpos, d.qvel, d.qfrc_applied, data.tau
    rnea, mj_step = pin.rnea, mujoco.mj_step
    Q, QD = res.q, res.qd
    t0 = time.process_time()
    for k in range(len(Q)):
        rnea(model, data, Q[k], QD[k], qdd[k])
        qpos[o] = Q[k]
        qvel[o] = QD[k]
        qfrc[o] = tau
        mj_step(m, d)
    return (time.process_time() - t0) / len(Q)


def measure(peer: str, index: int, duration: float | None, repeats: int) -> dict:
    """The four costs (s per step), best of ``repeats``, and the scenario's name."""
    name, b, kw = built_scenario(index, duration)
    loop_cost(peer, b, kw, "lean")  # compile (or load) the lean loop's kernels first
    best = {"readable": np.inf, "lean": np.inf, "solve": np.inf, "raw": np.inf}
    for _ in range(repeats):
        readable, res = loop_cost(peer, b, kw, "python")
        lean, res_lean = loop_cost(peer, b, kw, "lean")
        assert np.array_equal(res.q, res_lean.q), "the lean loop must equal the readable loop"
        solve, qdd = solve_cost(peer, b, res)
        raw = raw_cost(kw["plant"], res, qdd)
        for key, v in (("readable", readable), ("lean", lean), ("solve", solve), ("raw", raw)):
            best[key] = min(best[key], v)
    best["steps"], best["scenario"] = res.n_samples, name
    return best


def table(peer: str, r: dict) -> str:
    """The Markdown table of one peer's costs (us per step) and ratios."""
    us = {k: r[k] * 1e6 for k in ("readable", "lean", "solve", "raw")}
    floor = us["solve"] + us["raw"]
    rows = [
        "| loop | us / step | / (solve + raw) |",
        "|---|---:|---:|",
        *(f"| {label} | {us[k]:.1f} | {us[k] / floor:.2f} |" for k, label in (
            ("readable", "(a) readable loop"), ("lean", "(b) lean loop"),
            ("solve", "(c) peer step alone"), ("raw", "(d) rnea + mj_step alone"))),
    ]  # fmt: skip
    head = f"{peer} on {r['scenario']} ({r['steps']} steps)"
    return head + "\n\n" + "\n".join(rows) + f"\n\nlean / (solve + raw) = {us['lean'] / floor:.2f}"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--peer", default="pink,mink", help="pink, mink or both (default)")
    p.add_argument("--scenario", type=int, default=0, help="training scenario index (0)")
    p.add_argument("--duration", type=float, default=None, help="s (default: the scenario's)")
    p.add_argument("--repeats", type=int, default=3)
    a = p.parse_args(argv)
    for peer in a.peer.split(","):
        if peer not in PEERS:
            p.error(f"--peer: {peer!r} is not one of {', '.join(PEERS)}")
        print(table(peer, measure(peer, a.scenario, a.duration, a.repeats)) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
