"""Your own URDF arm with a full pose task (x, y, z, rx, ry, rz).

Loads ``six_joint_arm.urdf`` (beside this file: a 6-joint arm written for this
example), asks its ``tool`` frame to follow a 0.05 m circle in a vertical
plane while holding its orientation, with RRBSI-AFSTIK and the URDF joint
limits enforced, then prints the largest position (m) and orientation (rad)
errors after the first second and saves the run.

Needs the ``robots`` extra (Pinocchio): ``pip install "afstik[robots]"``.

Run: ``python examples/urdf_pose_task.py [OUT_DIR]``. ``AFSTIK_EXAMPLE_DURATION``
(s) shortens the run (the tests set it); the default is one period, 10 s.
"""

import os
import sys
from pathlib import Path

import numpy as np

import afstik
from afstik.kinematics import load_robot
from afstik.paths.spatial import path_for_robot
from afstik.sim.limits import JointLimits

HERE = Path(__file__).resolve().parent
out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/examples/urdf_pose_task")

arm = load_robot(str(HERE / "six_joint_arm.urdf"), frame="tool", task="pose")
print(arm.describe())

# Start at rest, elbow and wrist bent (q = 0 is the stretched, singular arm).
q0 = np.array([0.0, 0.5, 1.0, 0.0, 0.8, 0.0])  # rad
path = path_for_robot(arm, q0, "circle", size=0.05, period=10.0)  # m, s; starts at the tool
duration = float(os.environ.get("AFSTIK_EXAMPLE_DURATION", path.period))

ctrl = afstik.make_controller("rrbsi-afstik", arm)
res = afstik.simulate(
    ctrl, path, q0, duration=duration, limits=JointLimits.from_robot(arm, "enforce")
)
late = res.t >= min(1.0, duration / 2)
print(f"status {res.status}, {res.n_samples} samples")
print(f"max position error after 1 s: {np.abs(res.e[late, :3]).max():.3g} m")
print(f"max orientation error after 1 s: {np.abs(res.e[late, 3:]).max():.3g} rad")
res.save(out)
print(f"saved {out}/timeseries.csv and metrics.json")
