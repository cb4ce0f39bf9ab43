"""A UR5-like 6-DoF arm carrying the tactile sensor, under TCP velocity control.

Kinematics are the UR5's public DH parameters (d1 = 0.089159, a2 = 0.425, a3 = 0.39225,
d4 = 0.10915, d5 = 0.09465, d6 = 0.0823 m), written as URDF joint frames. Visuals are a handful of
primitives (cheap to render); the arm has no collision shapes, only the sensor tip may collide.

Two sensor mountings: ``down`` (the sensor presses along the TCP's z axis, like Tactile Gym's
"standard") and ``side`` (a right-angle adapter: the sensor presses along the TCP's x axis, as
"right_angle"/"forward"). In both, the TCP's z axis is the flange's, so the wrist points down.
"""

from __future__ import annotations

import math
import os
import tempfile

import numpy as np
import pybullet as p

from m2r.atomic import atomic_write_text
from m2r.envs.geometry import rot_from_quat, rotation_vector

D1, A2, A3, D4, D5, D6 = 0.089159, 0.425, 0.39225, 0.10915, 0.09465, 0.0823
SHOULDER_OFFSET, ELBOW_OFFSET = 0.13585, 0.1197  # D4 = SHOULDER_OFFSET - ELBOW_OFFSET + 0.093

# Sensor dimensions (DIGIT-like): a housing, a gel pad whose outer face is the TCP.
SENSOR_HALF = (0.012, 0.014, 0.015)  # housing half extents (m)
GEL_HALF_XY = 0.0125  # half side of the square gel pad (m)
GEL_THICKNESS = 0.004
SIDE_DROP = 0.05  # how far the right-angle adapter drops below the flange (m)

MOUNTS = ("down", "side")
JOINT_NAMES = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
# Elbow-up, wrist-down configuration near every task's start pose (IK starts from here).
REST_POSE = (0.0, -1.9, 1.9, -1.57, -1.57, 0.0)

GREY, DARK, BLUE, GEL = "0.75 0.75 0.78 1", "0.2 0.2 0.22 1", "0.25 0.45 0.8 1", "0.1 0.1 0.1 1"


def _link(name: str, visuals: str = "", collision: str = "", mass: float = 0.5) -> str:
    inertia = 0.001
    return (
        f'<link name="{name}"><inertial><mass value="{mass}"/><origin xyz="0 0 0"/>'
        f'<inertia ixx="{inertia}" iyy="{inertia}" izz="{inertia}" ixy="0" ixz="0" iyz="0"/></inertial>'
        f"{visuals}{collision}</link>"
    )


def _material(rgba: str) -> str:
    """A URDF material named by its colour alone: one name per colour in every process (a name shared by two
    colours would give both the first one's)."""
    return f'<material name="rgba_{rgba.replace(" ", "_")}"><color rgba="{rgba}"/></material>'


def _cyl(radius: float, length: float, xyz: str, rpy: str, rgba: str) -> str:
    return (
        f'<visual><origin xyz="{xyz}" rpy="{rpy}"/><geometry><cylinder radius="{radius}" length="{length}"/>'
        f"</geometry>{_material(rgba)}</visual>"
    )


def _box(half, xyz: str, rgba: str, rpy: str = "0 0 0", collision: bool = False) -> str:
    size = " ".join(f"{2 * h:.5f}" for h in half)
    geom = f'<origin xyz="{xyz}" rpy="{rpy}"/><geometry><box size="{size}"/></geometry>'
    visual = f"<visual>{geom}{_material(rgba)}</visual>"
    return visual + (f"<collision>{geom}</collision>" if collision else "")


def _joint(name: str, parent: str, child: str, xyz: str, rpy: str = "0 0 0", axis: str | None = None) -> str:
    kind = "revolute" if axis else "fixed"
    extra = f'<axis xyz="{axis}"/><limit lower="-6.2832" upper="6.2832" effort="150" velocity="3.15"/>' if axis else ""
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}" rpy="{rpy}"/>{extra}</joint>'
    )


def arm_urdf(mount: str, tip_collision: bool) -> str:
    """The arm + sensor as a URDF string (primitives only)."""
    if mount not in MOUNTS:
        raise ValueError(f"unknown sensor mount {mount!r}; expected one of {MOUNTS}")
    hpi = math.pi / 2
    sx, sy, sz = SENSOR_HALF
    links = [
        _link("base_link", _cyl(0.06, 0.09, "0 0 0.045", "0 0 0", DARK), mass=4.0),
        _link("shoulder_link", _cyl(0.055, 0.13, "0 0.06 0", f"{hpi} 0 0", BLUE)),
        _link("upper_arm_link", _cyl(0.045, A2, f"0 0 {A2 / 2}", "0 0 0", GREY)),
        _link("forearm_link", _cyl(0.038, A3, f"0 0 {A3 / 2}", "0 0 0", GREY)),
        _link("wrist_1_link", _cyl(0.035, 0.11, "0 0.05 0", f"{hpi} 0 0", BLUE)),
        _link("wrist_2_link", _cyl(0.035, 0.1, "0 0 0.045", "0 0 0", BLUE)),
        _link("wrist_3_link", _cyl(0.033, 0.04, "0 0.06 0", f"{hpi} 0 0", DARK)),
        _link("flange"),
    ]
    joints = [
        _joint("shoulder_pan", "base_link", "shoulder_link", f"0 0 {D1}", axis="0 0 1"),
        _joint("shoulder_lift", "shoulder_link", "upper_arm_link", f"0 {SHOULDER_OFFSET} 0", f"0 {hpi} 0", "0 1 0"),
        _joint("elbow", "upper_arm_link", "forearm_link", f"0 {-ELBOW_OFFSET} {A2}", axis="0 1 0"),
        _joint("wrist_1", "forearm_link", "wrist_1_link", f"0 0 {A3}", f"0 {hpi} 0", "0 1 0"),
        _joint("wrist_2", "wrist_1_link", "wrist_2_link", f"0 {D4 - SHOULDER_OFFSET + ELBOW_OFFSET} 0", axis="0 0 1"),
        _joint("wrist_3", "wrist_2_link", "wrist_3_link", f"0 0 {D5}", axis="0 1 0"),
        _joint("flange_joint", "wrist_3_link", "flange", f"0 {D6} 0", f"{-hpi} 0 0"),
    ]
    gel_half = (GEL_HALF_XY, GEL_HALF_XY, GEL_THICKNESS / 2)
    if mount == "down":
        # housing below the flange; the gel's outer face is the TCP, pressing along +z.
        body = _box(SENSOR_HALF, f"0 0 {sz}", DARK)
        gel_xyz, gel_rpy = f"0 0 {2 * sz + GEL_THICKNESS / 2}", "0 0 0"
        tcp_xyz = f"0 0 {2 * sz + GEL_THICKNESS}"
    else:
        # adapter down from the flange, housing facing +x; the gel presses along +x.
        body = _box((0.01, 0.01, SIDE_DROP / 2), f"0 0 {SIDE_DROP / 2}", DARK)
        body += _box((sz, sy, sx), f"{sz} 0 {SIDE_DROP}", DARK)
        gel_xyz, gel_rpy = f"{2 * sz + GEL_THICKNESS / 2} 0 {SIDE_DROP}", f"0 {hpi} 0"
        tcp_xyz = f"{2 * sz + GEL_THICKNESS} 0 {SIDE_DROP}"
    links += [
        _link("sensor_body_link", body, mass=0.1),
        _link("sensor_tip_link", _box(gel_half, "0 0 0", GEL, collision=tip_collision), mass=0.05),
        _link("tcp_link", mass=0.01),
    ]
    joints += [
        _joint("sensor_mount", "flange", "sensor_body_link", "0 0 0"),
        _joint("sensor_tip", "sensor_body_link", "sensor_tip_link", gel_xyz, gel_rpy),
        _joint("tcp_joint", "sensor_body_link", "tcp_link", tcp_xyz),
    ]
    return f'<?xml version="1.0"?><robot name="m2r_ur5">{"".join(links)}{"".join(joints)}</robot>'


def _urdf_file(mount: str, tip_collision: bool) -> str:
    """Write the URDF once per process (pybullet loads from files)."""
    folder = os.path.join(tempfile.gettempdir(), f"m2r-assets-{os.getpid()}")
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, f"ur5_{mount}_{int(tip_collision)}.urdf")
    if not os.path.exists(path):
        atomic_write_text(path, arm_urdf(mount, tip_collision))
    return path


class Arm:
    """The arm in one pybullet client: reset to a TCP pose, command TCP twists, read TCP state."""

    def __init__(self, client: int, mount: str, tip_collision: bool = False, base_yaw: float = 0.0) -> None:
        self.client = client
        self.mount = mount
        self.body = p.loadURDF(
            _urdf_file(mount, tip_collision),
            basePosition=[0, 0, 0],
            baseOrientation=p.getQuaternionFromEuler([0, 0, base_yaw]),
            useFixedBase=True,
            flags=p.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=client,
        )
        names = {
            p.getJointInfo(self.body, j, physicsClientId=client)[12].decode(): j
            for j in range(p.getNumJoints(self.body, physicsClientId=client))
        }
        self.joints = [self._joint_index(n) for n in JOINT_NAMES]
        self.tcp_link = names["tcp_link"]
        self.tip_link = names["sensor_tip_link"]
        self.body_link = names["sensor_body_link"]
        for j in range(p.getNumJoints(self.body, physicsClientId=client)):
            p.changeDynamics(self.body, j, linearDamping=0.0, angularDamping=0.0, physicsClientId=client)

    def _joint_index(self, name: str) -> int:
        for j in range(p.getNumJoints(self.body, physicsClientId=self.client)):
            if p.getJointInfo(self.body, j, physicsClientId=self.client)[1].decode() == name:
                return j
        raise KeyError(name)

    # --- state ---------------------------------------------------------------------------------
    def joint_positions(self) -> np.ndarray:
        states = p.getJointStates(self.body, self.joints, physicsClientId=self.client)
        return np.array([s[0] for s in states])

    def tcp_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """World position and quaternion of the TCP (the gel's outer face)."""
        s = p.getLinkState(self.body, self.tcp_link, computeForwardKinematics=True, physicsClientId=self.client)
        return np.asarray(s[4]), np.asarray(s[5])

    def tcp_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        """World linear and angular velocity of the TCP."""
        s = p.getLinkState(
            self.body,
            self.tcp_link,
            computeLinkVelocity=True,
            computeForwardKinematics=True,
            physicsClientId=self.client,
        )
        return np.asarray(s[6]), np.asarray(s[7])

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """6x6 TCP Jacobian (linear rows first) at joint positions ``q``."""
        zeros = [0.0] * len(q)
        lin, ang = p.calculateJacobian(
            self.body, self.tcp_link, [0, 0, 0], list(q), zeros, zeros, physicsClientId=self.client
        )
        return np.vstack([np.asarray(lin), np.asarray(ang)])

    # --- motion --------------------------------------------------------------------------------
    def set_joints(self, q) -> None:
        for j, qj in zip(self.joints, q):
            p.resetJointState(self.body, j, float(qj), 0.0, physicsClientId=self.client)

    def reset_to(self, pos, quat, iterations: int = 200, tol: float = 1e-6) -> float:
        """Place the TCP at a world pose by damped least-squares IK from the rest pose.

        Returns the final pose error (m + rad); raises if the pose is unreachable.
        """
        q = np.array(REST_POSE, dtype=np.float64)
        target_rot = rot_from_quat(quat)
        err_norm = np.inf
        for _ in range(iterations):
            self.set_joints(q)
            cur_pos, cur_quat = self.tcp_pose()
            err = np.concatenate([np.asarray(pos) - cur_pos, rotation_vector(target_rot @ rot_from_quat(cur_quat).T)])
            err_norm = float(np.linalg.norm(err))
            if err_norm < tol:
                break
            jac = self.jacobian(q)
            q = q + jac.T @ np.linalg.solve(jac @ jac.T + 1e-4 * np.eye(6), err)
        if err_norm > 1e-4:
            raise RuntimeError(f"TCP pose {np.round(pos, 4)} is out of the arm's reach (error {err_norm:.2e})")
        self.stop()
        return err_norm

    def command_twist(self, lin_world: np.ndarray, ang_world: np.ndarray) -> None:
        """Joint velocity motors that realise a TCP twist (Jacobian pseudo-inverse)."""
        jac = self.jacobian(self.joint_positions())
        qdot = np.linalg.pinv(jac, rcond=1e-4) @ np.concatenate([lin_world, ang_world])
        p.setJointMotorControlArray(
            self.body,
            self.joints,
            p.VELOCITY_CONTROL,
            targetVelocities=list(qdot),
            forces=[1000.0] * 6,
            physicsClientId=self.client,
        )

    def stop(self) -> None:
        p.setJointMotorControlArray(
            self.body,
            self.joints,
            p.VELOCITY_CONTROL,
            targetVelocities=[0.0] * 6,
            forces=[1000.0] * 6,
            physicsClientId=self.client,
        )
