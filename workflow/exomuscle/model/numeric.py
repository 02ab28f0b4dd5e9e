"""Forward kinematics in plain numpy: an independent implementation used to check the CasADi one and
inside calibration, where the model's own dimensions are the unknowns."""
from __future__ import annotations

import numpy as np

from exomuscle.model.definition import Model


def rodrigues(axis: np.ndarray, angle: float) -> np.ndarray:
    a = np.asarray(axis, float)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


def body_poses(model: Model, q: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """(R, p) of every body in the thorax frame for one configuration q."""
    poses = {"thorax": (np.eye(3), np.zeros(3))}
    i = 0
    for joint in model.joints:
        R, p = poses[joint.parent]
        p = p + R @ np.asarray(joint.location)
        for c in joint.coordinates:
            R = R @ rodrigues(c.axis, q[i])
            i += 1
        poses[joint.child] = (R, p)
    return poses


def marker_positions(model: Model, q: np.ndarray, names: list[str] | None = None) -> np.ndarray:
    """(M, 3) marker positions in the thorax frame."""
    poses = body_poses(model, q)
    names = names or model.marker_names
    out = np.empty((len(names), 3))
    for k, n in enumerate(names):
        m = model.markers[n]
        R, p = poses[m.body]
        out[k] = p + R @ np.asarray(m.position)
    return out


def to_local(model: Model, q: np.ndarray, body: str, points: np.ndarray) -> np.ndarray:
    """Points (…, 3) in the thorax frame expressed in `body`'s frame at configuration q."""
    R, p = body_poses(model, q)[body]
    return (np.asarray(points) - p) @ R
