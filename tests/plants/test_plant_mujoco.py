"""The MuJoCo plant: the hand check against the kinematic plant, clips, payload, bad input.

Hand check. With the exact model (no payload, no damping or friction, no
torque limits, no noise) the torque layer makes MuJoCo realise the commanded
acceleration exactly, so the only difference from the kinematic plant is the
integrator. MuJoCo's semi-implicit Euler moves q by dt qd_{k+1} per step, the
exact zero-order hold by dt (qd_k + qd_{k+1}) / 2; summed over the run the
difference is dt / 2 (qd_N - qd_0). The stated tolerance is therefore

    max_k |q_mujoco - q_kinematic|  <=  1.25 * dt / 2 * max_k |qd_k - qd_0|

(25 % for the closed loop reacting to the difference), and halving dt halves it.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("mujoco")

from afstik import make_controller, planar2  # noqa: E402
from afstik.errors import InputError  # noqa: E402
from afstik.paths.planar import FigureEight  # noqa: E402
from afstik.plants.mjcf import MuJoCoModelError  # noqa: E402
from afstik.plants.mujoco import MujocoPlant  # noqa: E402
from afstik.sim.simulator import simulate  # noqa: E402

Q0 = np.array([0.0, 0.9 * np.pi])


def _exact(robot):
    return MujocoPlant(robot, friction_scale=0.0, torque_limits="off")


def _hand_check(robot, traj, q0, dt, method="cik", duration=1.0):
    kin = simulate(make_controller(method, robot), traj, q0, dt=dt, duration=duration)
    mj = simulate(
        make_controller(method, robot), traj, q0, dt=dt, duration=duration, plant=_exact(robot)
    )
    bound = dt / 2 * np.abs(kin.qd - kin.qd[0]).max()
    return np.abs(mj.q - kin.q).max(), bound, mj


def test_hand_check_planar2_tracks_the_kinematic_plant():
    traj = FigureEight()
    err1, bound1, res = _hand_check(planar2(), traj, Q0, 1e-3)
    err2, bound2, _ = _hand_check(planar2(), traj, Q0, 5e-4)
    assert err1 <= 1.25 * bound1 and err2 <= 1.25 * bound2
    assert 0.4 < err2 / err1 < 0.6  # first order in dt
    assert res.status == "ok" and res.torque["torque_clips"] == 0
    assert res.meta["plant"] == "mujoco" and res.meta["backend"] == "lean"


def test_exact_model_realises_the_commanded_acceleration(rng):
    plant = _exact(planar2())
    for _ in range(5):
        q, qd, qdd = rng.normal(size=(3, 2))
        plant.step(q, qd, qdd, 1e-3)
        assert np.allclose(plant.qacc, qdd, rtol=0, atol=1e-9)


def test_substeps_split_the_period():
    plant = MujocoPlant(planar2(), substeps=4)
    q, qd = plant.step(np.array([0.3, 1.2]), np.zeros(2), np.array([1.0, -1.0]), 2e-3)
    assert plant.model.opt.timestep == pytest.approx(5e-4)
    # Four semi-implicit Euler steps of a constant acceleration: qd = dt qdd.
    assert np.allclose(qd, [2e-3, -2e-3], atol=1e-6)
    assert plant.settings()["mujoco"]["substeps"] == 4


def test_payload_changes_the_result():
    arm, traj = planar2(), FigureEight()
    runs = {
        kg: simulate(
            make_controller("cik", arm), traj, Q0, duration=1.0, plant=MujocoPlant(arm, payload=kg)
        )
        for kg in (0.0, 2.0)
    }
    # The unmodelled 2 kg at the tip moves the end effector off the nominal run by millimetres.
    assert np.abs(runs[2.0].e - runs[0.0].e).max() > 1e-3
    assert np.abs(runs[2.0].tau - runs[0.0].tau).max() > 0.1
    assert runs[2.0].meta["mujoco"]["payload_kg"] == 2.0


def test_torque_noise_is_seeded():
    arm, traj = planar2(), FigureEight()

    def run(seed):
        plant = MujocoPlant(arm, torque_noise=0.5, seed=seed)
        return simulate(make_controller("cik", arm), traj, Q0, duration=0.2, plant=plant)

    a, b, c = run(1), run(1), run(2)
    assert np.array_equal(a.q, b.q) and not np.array_equal(a.q, c.q)


def test_torque_clips_are_recorded_and_respected(tmp_path):
    arm, traj = planar2(), FigureEight()
    lim = np.array([3.0, 1.0])
    plant = MujocoPlant(arm, torque_limits=lim)
    res = simulate(make_controller("cik", arm), traj, Q0, duration=0.5, plant=plant)
    assert res.torque["torque_clips"] > 0
    assert np.all(np.abs(res.tau) <= lim + 1e-12)
    assert res.torque["max_abs_tau"] == pytest.approx(lim.tolist())  # saturated at start-up
    clips = res.tau_clips
    assert len(clips) == res.torque["torque_clips"] == sum(res.torque["torque_clips_per_joint"])
    k, j = clips[:, 0].astype(int), clips[:, 1].astype(int)
    assert np.all(np.abs(clips[:, 2]) > clips[:, 3])  # commanded beyond the limit
    assert np.allclose(np.abs(res.tau[k, j]), lim[j])
    res.save(tmp_path)
    header = (tmp_path / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert header[-2:] == ["tau1", "tau2"]
    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert doc["torque_clips"] == len(clips) and len(doc["max_abs_tau"]) == 2


def test_panda_default_limits_are_the_urdf_effort_limits():
    pytest.importorskip("pinocchio")
    from afstik.kinematics.urdf import load_robot
    from afstik.paths.spatial import path_for_robot

    robot = load_robot("panda")
    err, bound, _ = _hand_check(
        robot, path_for_robot(robot, robot.q_ref, "figure-eight"), robot.q_ref, 1e-3, duration=0.5
    )
    assert err <= 1.25 * bound
    plant = MujocoPlant(robot)
    assert plant.effort_limit.tolist() == [87.0] * 4 + [12.0] * 3
    assert plant.model.dof_damping.tolist() == [0.003] * 7  # from the URDF
    traj = path_for_robot(robot, robot.q_ref, "figure-eight")
    res = simulate(make_controller("cik", robot), traj, robot.q_ref, duration=0.3, plant=plant)
    # CIK's start-up asks for more than 87 N m on the shoulder joints.
    assert res.torque["torque_clips"] > 0
    assert np.all(np.abs(res.tau) <= plant.effort_limit)


@pytest.mark.parametrize(
    "kw, field",
    [
        ({"substeps": 0}, "substeps"),
        ({"substeps": 1.5}, "substeps"),
        ({"payload": -1.0}, "payload"),
        ({"payload_com": [0, 0]}, "payload_com"),
        ({"friction_scale": -0.1}, "friction_scale"),
        ({"torque_noise": float("nan")}, "torque_noise"),
        ({"torque_limits": "soft"}, "torque_limits"),
        ({"torque_limits": "urdf"}, "torque_limits"),  # a planar arm has no URDF
        ({"torque_limits": [1.0, -1.0]}, "torque_limits"),
        ({"damping": -1.0}, "damping"),
    ],
)
def test_bad_input_names_the_field(kw, field):
    with pytest.raises(InputError) as exc:
        MujocoPlant(planar2(), **kw)
    assert exc.value.field == field and "\n" not in str(exc.value)


def test_fast_backend_is_refused():
    with pytest.raises(InputError, match="backend"):
        simulate(
            make_controller("cik", planar2()),
            FigureEight(),
            Q0,
            duration=0.1,
            plant=MujocoPlant(planar2()),
            backend="fast",
        )


def test_a_urdf_mujoco_cannot_compile_is_one_line(tmp_path):
    pytest.importorskip("pinocchio")
    from afstik.kinematics.urdf import load_robot

    # Pinocchio accepts massless links; MuJoCo refuses moving bodies without mass.
    urdf = tmp_path / "massless.urdf"
    joint = (
        '<joint name="{n}" type="revolute"><parent link="{p}"/><child link="{c}"/>'
        '<origin xyz="{x} 0 0"/><axis xyz="0 0 1"/>'
        '<limit effort="10" lower="-1" upper="1" velocity="1"/></joint>'
    )
    urdf.write_text(
        '<robot name="massless"><link name="base"/><link name="l1"/><link name="l2"/>'
        + joint.format(n="j1", p="base", c="l1", x=0)
        + joint.format(n="j2", p="l1", c="l2", x=0.5)
        + "</robot>"
    )
    robot = load_robot(str(urdf), frame="l2", task="x,y")
    with pytest.raises(MuJoCoModelError) as exc:
        MujocoPlant(robot)
    msg = str(exc.value)
    assert msg.startswith(f"MuJoCo cannot compile URDF {urdf}") and "\n" not in msg
