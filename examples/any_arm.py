"""Every 5-7 revolute-joint arm of example-robot-data on afstik's default path.

For each arm (``afstik.kinematics.urdf.example_arms``) this runs the default
figure-eight twice with the compiled step and joint limits enforced:

* "before": the old default, the URDF's zero / mid-range posture and a
  0.2 m figure-eight in the vertical plane (``q0 = q_ref``, ``size = 0.2``);
* "after": today's default for an arm afstik does not name, a bent start
  posture (``working_posture``) and a path sized from the arm's reach and
  checked against its joint limits (``fit_default_path``).

It prints one Markdown row per arm: joints (continuous ones), reach (m),
the chosen size (m), clamps and the max position error after 2 s (mm) of
both runs, over 4 s (``AFSTIK_EXAMPLE_DURATION`` shortens the runs).

    python examples/any_arm.py
"""

from __future__ import annotations

import os

import numpy as np

from afstik.errors import AfstikError
from afstik.kinematics.urdf import example_arms, example_robot_data_root, load_robot
from afstik.paths.spatial import DEFAULT_PLANE_RPY
from afstik.spec.build import build_run
from afstik.spec.run import RunSpec

DURATION = float(os.environ.get("AFSTIK_EXAMPLE_DURATION", "4"))  # s


def measure(path, **spec) -> tuple[str, str, float | None]:
    """Clamps, max position error after 2 s (mm) and the path size (m) of one run."""
    try:
        run = build_run(RunSpec(robot=str(path), duration=DURATION, backend="fast", **spec))
        res = run.simulate()
    except AfstikError as exc:
        why = "workspace" if "leaves the workspace" in str(exc) else str(exc)
        return f"refused ({why})", "-", None
    after = res.t >= 2.0
    err = f"{1e3 * np.abs(res.e[after]).max():.3g}" if after.any() else "-"
    return str(res.joint_limits["clamps"]), err, run.meta["path_options"].get("size")


def main() -> None:
    root = example_robot_data_root()
    print(f"{DURATION:g} s runs, compiled step, joint limits enforced")
    print("| arm | joints (continuous) | reach m | size m | clamps before / after "
          "| max error after 2 s, mm, before / after |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for path in example_arms():
        name = str(path.relative_to(root))
        try:
            robot = load_robot(str(path))
        except AfstikError as exc:
            print(f"| {name} | cannot load: {exc} | | | | |")
            continue
        old = {"q0": tuple(robot.q_ref), "size": 0.2, "plane_rpy": tuple(DEFAULT_PLANE_RPY)}
        c0, e0, _ = measure(path, **old)
        c1, e1, size = measure(path)
        joints = f"{robot.n_joints} ({int(robot.continuous.sum())})"
        size_s = "-" if size is None else f"{size:.3f}"
        print(f"| {name} | {joints} | {robot.reach:.3f} | {size_s} | {c0} / {c1} | {e0} / {e1} |")


if __name__ == "__main__":
    main()
