"""Where the arm's joints are at each sample: the points an animation draws.

For planar arms the points are the base and the end of every link,
``p_0 = 0``, ``p_i = sum_{j<=i} a_j (cos theta_j, sin theta_j, 0)`` with
``theta_j = q_1 + ... + q_j`` (rad; ``a_j`` in m). For URDF robots they are the
world positions of every joint frame and of the task frame, from Pinocchio's
forward kinematics of the run's q. All points are in m, world frame, shape
``(samples, points, 3)`` (z = 0 for planar arms). The arm drawn is the
controller's nominal model at the recorded q.
"""

from __future__ import annotations

import numpy as np

from afstik.errors import InputError
from afstik.report.folder import RunData

__all__ = ["planar_points", "urdf_points", "robot_of", "joint_points"]


def planar_points(link_lengths, q) -> np.ndarray:
    """Base, elbow(s) and tip of a planar arm for each row of ``q``.

    ``link_lengths`` (m), ``q`` (rad) shape (N, n); returns shape (N, n + 1, 3).

    >>> p = planar_points([1.0, 1.0], [[0.0, np.pi / 2]])
    >>> np.round(p[0], 12).tolist()
    [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]
    """
    a = np.asarray(link_lengths, dtype=float)
    q = np.atleast_2d(np.asarray(q, dtype=float))
    theta = np.cumsum(q, axis=1)
    xy = np.cumsum(a * np.stack([np.cos(theta), np.sin(theta)], axis=-1).transpose(0, 2, 1), axis=2)
    pts = np.zeros((q.shape[0], a.size + 1, 3))
    pts[:, 1:, 0] = xy[:, 0]
    pts[:, 1:, 1] = xy[:, 1]
    return pts


def urdf_points(robot, q) -> np.ndarray:
    """World positions (m) of the base, every joint frame and the task frame.

    ``robot`` is an [`afstik.kinematics.URDFRobot`][afstik.kinematics.urdf.URDFRobot]; ``q`` shape
    (N, n) (rad or m). Returns shape (N, n + 2, 3).
    """
    pin = robot._pin
    model, data = robot.model, robot.model.createData()
    q = np.atleast_2d(np.asarray(q, dtype=float))
    out = np.zeros((q.shape[0], model.njoints + 1, 3))
    for k, qk in enumerate(q):
        pin.forwardKinematics(model, data, robot.configuration(qk))
        pin.updateFramePlacements(model, data)
        for j in range(1, model.njoints):
            out[k, j] = data.oMi[j].translation
        out[k, model.njoints] = data.oMf[robot.frame_id].translation
    return out


def robot_of(run: RunData):
    """The nominal model of a run: ``("planar", link lengths)`` or ``("urdf", URDFRobot)``.

    Planar arms are known by name (``planar2``, ``planar3``; lengths from the
    run's settings if it changed them); any other robot is loaded through
    [`afstik.kinematics.load_robot`][afstik.kinematics.urdf.load_robot] with the run's frame (needs
    ``afstik[robots]``).
    """
    m = run.metrics
    name = str(m.get("robot") or "")
    settings = m.get("settings") or {}
    n = len(run.joint_columns("q"))
    if name.startswith("planar") or name in ("", "None"):
        lengths = settings.get("link_lengths") or [1.0] * n
        if len(lengths) != n:
            raise InputError("link_lengths", lengths, f"{n} lengths for the run's {n} joints")
        return "planar", np.asarray(lengths, dtype=float)
    from afstik.kinematics import load_robot

    robot = load_robot(settings.get("urdf") or name, frame=settings.get("frame"))
    if robot.n_joints != n:
        raise InputError("robot", name, f"a robot with the run's {n} joints")
    return "urdf", robot


def joint_points(run: RunData, samples) -> tuple[str, np.ndarray]:
    """``(kind, points)`` at the sample indices ``samples`` of ``run`` (see module doc)."""
    kind, model = robot_of(run)
    q = run.q[np.asarray(samples, dtype=int)]
    if kind == "planar":
        return kind, planar_points(model, q)
    return kind, urdf_points(model, q)
