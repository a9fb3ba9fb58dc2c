"""The poses a run's bag carries: tool, target and every link, per sample.

All poses are in the robot's base frame (``world``; planar arms in the
``z = 0`` plane), positions in m, orientations as unit quaternions
``(w, x, y, z)``. What comes from where:

* tool and target positions: the run's ``x_*`` and ``xd_*`` columns (an axis
  the task leaves free takes the tool's forward-kinematics value at that
  sample, for both);
* orientations: from the ``x_r*``/``xd_r*`` columns through ``R = exp(r)
  R_ref`` when the task has all of ``rx, ry, rz`` (URDF robots) or from
  ``phi`` (planar pose tasks, a rotation about z); otherwise the tool's
  orientation is its forward kinematics at the recorded ``q`` and the target
  carries the tool's orientation at the first sample (a position task
  leaves it free);
* links: URDF robots, every body frame of the Pinocchio model (the URDF's
  links) from forward kinematics of the recorded ``q``; planar arms,
  ``link1 .. linkn`` at the base of each link (rotated by ``theta_i = q_1 +
  ... + q_i`` about z) and ``tool`` at the tip.

The arm is the controller's nominal model
([`afstik.report.arm.robot_of`][afstik.report.arm.robot_of]).

Example
-------
>>> import numpy as np
>>> fr = planar_frames([1.0, 1.0], np.array([[0.0, np.pi / 2]]))
>>> fr.names
('link1', 'link2', 'tool')
>>> fr.positions[0].round(12).tolist()
[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from afstik.report.arm import planar_points, robot_of
from afstik.report.folder import RunData
from afstik.ros2.messages import quaternion_from_matrix

__all__ = ["LinkFrames", "RunPoses", "planar_frames", "urdf_frames", "run_poses", "WORLD"]

#: Name of the base frame every pose is given in.
WORLD = "world"


class LinkFrames(NamedTuple):
    """Frames over time: ``names`` (L,), ``positions`` (N, L, 3) m, ``quaternions`` (N, L, 4)."""

    names: tuple[str, ...]
    positions: np.ndarray
    quaternions: np.ndarray


class RunPoses(NamedTuple):
    """What the bag of a run holds besides the raw columns.

    ``joint_names`` (n,); ``tool`` and ``target`` as ``(positions (N, 3) m,
    quaternions (N, 4))``; ``links`` the [`LinkFrames`][afstik.ros2.frames.LinkFrames].
    """

    joint_names: tuple[str, ...]
    tool: tuple[np.ndarray, np.ndarray]
    target: tuple[np.ndarray, np.ndarray]
    links: LinkFrames


def _rot_z(theta) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    R = np.zeros((*np.shape(theta), 3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1], R[..., 2, 2] = c, -s, s, c, 1.0
    return R


def _quats(R: np.ndarray) -> np.ndarray:
    flat = R.reshape(-1, 3, 3)
    return np.array([quaternion_from_matrix(r) for r in flat]).reshape(*R.shape[:-2], 4)


def planar_frames(link_lengths, q) -> LinkFrames:
    """``link1 .. linkn`` and ``tool`` of a planar arm (lengths m) at each row of ``q`` (rad)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    n = q.shape[1]
    theta = np.cumsum(q, axis=1)
    R = _rot_z(np.concatenate([theta, theta[:, -1:]], axis=1))
    names = tuple(f"link{i + 1}" for i in range(n)) + ("tool",)
    return LinkFrames(names, planar_points(link_lengths, q), _quats(R))


def urdf_frames(robot, q) -> LinkFrames:
    """Every body frame (URDF link) of ``robot`` (a URDFRobot) at each row of ``q``."""
    pin = robot._pin
    model, data = robot.model, robot.model.createData()
    ids = [i for i, f in enumerate(model.frames) if f.type == pin.FrameType.BODY]
    q = np.atleast_2d(np.asarray(q, dtype=float))
    P = np.zeros((q.shape[0], len(ids), 3))
    R = np.zeros((q.shape[0], len(ids), 3, 3))
    for k, qk in enumerate(q):
        pin.forwardKinematics(model, data, robot.configuration(qk))
        pin.updateFramePlacements(model, data)
        for j, fid in enumerate(ids):
            P[k, j], R[k, j] = data.oMf[fid].translation, data.oMf[fid].rotation
    return LinkFrames(tuple(model.frames[i].name for i in ids), P, _quats(R))


def _fill(run: RunData, prefix: str, p_fk: np.ndarray) -> np.ndarray:
    """Positions (N, 3): the run's ``prefix`` columns where the task has them, else ``p_fk``."""
    p = p_fk.copy()
    for i, a in enumerate("xyz"):
        if prefix + a in run.columns:
            p[:, i] = run.column(prefix + a)
    return p


def run_poses(run: RunData) -> RunPoses:
    """Tool, target and link poses of ``run`` at every sample (see the module docstring)."""
    kind, model = robot_of(run)
    q = run.q
    n = q.shape[1]
    if kind == "planar":
        links = planar_frames(model, q)
        names = tuple(f"joint{i + 1}" for i in range(n))
        p_fk, R_fk = links.positions[:, -1], _rot_z(np.cumsum(q, axis=1)[:, -1])
        if "phi" in run.axes:
            R_tool, R_target = _rot_z(run.column("x_phi")), _rot_z(run.column("xd_phi"))
        else:
            R_tool, R_target = R_fk, None
    else:
        links = urdf_frames(model, q)
        names = tuple(model.joint_names)
        place = [model.placement(qk) for qk in q]
        p_fk = np.array([p for p, _ in place]).reshape(-1, 3)
        R_fk = np.array([R for _, R in place]).reshape(-1, 3, 3)
        if {"rx", "ry", "rz"} <= set(run.axes):
            R_tool = np.array([model.rotation(r) for r in run.block(["x_rx", "x_ry", "x_rz"])])
            R_target = np.array([model.rotation(r) for r in run.block(["xd_rx", "xd_ry", "xd_rz"])])
        else:
            R_tool, R_target = R_fk, None
    q_tool = _quats(R_tool.reshape(-1, 3, 3))
    q_target = (
        np.broadcast_to(q_tool[:1], q_tool.shape).copy() if R_target is None else _quats(R_target)
    )
    tool = (_fill(run, "x_", p_fk), q_tool)
    target = (_fill(run, "xd_", p_fk), q_target)
    return RunPoses(names, tool, target, links)
