"""Small rigid-transform helpers (numpy, pybullet quaternion order x, y, z, w)."""

from __future__ import annotations

import numpy as np
import pybullet as p


def quat_from_rpy(rpy) -> np.ndarray:
    """Quaternion (x, y, z, w) from roll, pitch, yaw (fixed axes, as URDF and pybullet)."""
    return np.asarray(p.getQuaternionFromEuler(list(rpy)), dtype=np.float64)


def rpy_from_quat(quat) -> np.ndarray:
    return np.asarray(p.getEulerFromQuaternion(list(quat)), dtype=np.float64)


def rot_from_quat(quat) -> np.ndarray:
    """3x3 rotation matrix from a quaternion."""
    return np.asarray(p.getMatrixFromQuaternion(list(quat)), dtype=np.float64).reshape(3, 3)


def quat_from_rot(rot: np.ndarray) -> np.ndarray:
    """Quaternion (x, y, z, w) from a 3x3 rotation matrix."""
    m = np.asarray(rot, dtype=np.float64)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s]
    q = np.asarray(q)
    return q / np.linalg.norm(q)


def rotation_vector(rot: np.ndarray) -> np.ndarray:
    """Axis-angle vector (axis * angle) of a rotation matrix."""
    cos = np.clip((np.trace(rot) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cos)
    if angle < 1e-9:
        return np.zeros(3)
    axis = np.array([rot[2, 1] - rot[1, 2], rot[0, 2] - rot[2, 0], rot[1, 0] - rot[0, 1]])
    norm = np.linalg.norm(axis)
    if norm < 1e-9:  # angle ~ pi: axis from the symmetric part
        w, v = np.linalg.eigh((rot + rot.T) / 2.0)
        axis = v[:, np.argmax(w)]
        return axis * angle
    return axis / norm * angle


def quat_angle(q1, q2) -> float:
    """Angle (rad) of the rotation taking orientation q1 to q2."""
    d = abs(float(np.dot(np.asarray(q1), np.asarray(q2))))
    return float(2.0 * np.arccos(min(1.0, d)))


class Frame:
    """A fixed frame (position + orientation) in world coordinates, e.g. a task's workframe."""

    def __init__(self, pos, rpy) -> None:
        self.pos = np.asarray(pos, dtype=np.float64)
        self.rot = rot_from_quat(quat_from_rpy(rpy))
        self.quat = quat_from_rot(self.rot)

    def point_to_world(self, point) -> np.ndarray:
        return self.pos + self.rot @ np.asarray(point, dtype=np.float64)

    def point_from_world(self, point) -> np.ndarray:
        return self.rot.T @ (np.asarray(point, dtype=np.float64) - self.pos)

    def vec_to_world(self, vec) -> np.ndarray:
        return self.rot @ np.asarray(vec, dtype=np.float64)

    def vec_from_world(self, vec) -> np.ndarray:
        return self.rot.T @ np.asarray(vec, dtype=np.float64)

    def rot_from_world(self, rot_world: np.ndarray) -> np.ndarray:
        """Orientation matrix expressed in this frame."""
        return self.rot.T @ rot_world

    def rot_to_world(self, rot_local: np.ndarray) -> np.ndarray:
        return self.rot @ rot_local

    def pose_to_world(self, pos, rpy) -> tuple[np.ndarray, np.ndarray]:
        """A pose given in this frame (position, rpy) as world (position, quaternion)."""
        rot = self.rot @ rot_from_quat(quat_from_rpy(rpy))
        return self.point_to_world(pos), quat_from_rot(rot)
