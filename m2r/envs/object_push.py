"""ObjectPush: push a cube along a random smooth path of goal points with a side-facing sensor.

Tactile Gym 2's object_push-v0 ("TyRz" movement, "simplex" trajectory): the sensor starts touching
the cube's side and pushes at constant speed along its facing direction; the agent controls the
sideways velocity and the yaw rate. Ten goals 0.025 m apart follow an OpenSimplex path; a goal
counts as reached when the cube centre is within 0.025 m of it. Dense reward
-(cube-goal distance + cube-goal orientation angle + (1 - cos(sensor x, cube x))); sparse: +1 per
goal reached. Each step's info also holds ``reward_previous_goal``: the dense reward of the state reached,
measured against the goal that was current before the step (it differs from the reward only on a step that
reaches a goal, whose reward is measured against the next goal); ``--shape-per-goal`` shapes with it. The
sensor's gel is soft (pybullet contact stiffness/damping), so the cube sinks into it and the tactile image shows
the contact face.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
import pybullet as p
from opensimplex import OpenSimplex

from m2r.envs.base import HELD_AXIS, MAX_ANG_SPEED, MAX_LIN_SPEED, TactileEnv
from m2r.envs.geometry import Frame, quat_angle, quat_from_rot, rot_from_quat, rpy_from_quat
from m2r.envs.scene import CameraSpec, box_body, marker_body

HELD_BY_TABLE = "held by the table: the cube slides flat"

CUBE_HALF = 0.04
CUBE_MASS = 0.491
CUBE_FRICTION = 0.065
N_GOALS = 10
GOAL_SPACING = 0.025
GOAL_TOLERANCE = 0.025
PATH_AMPLITUDE = 0.1
TIP_STIFFNESS, TIP_DAMPING, TIP_FRICTION = 50.0, 200.0, 10.0  # Tactile Gym's DIGIT soft contact
CUBE_RGBA = (0.9, 0.6, 0.1, 1.0)
FUTURE, CURRENT, REACHED = (0.1, 0.8, 0.1, 1.0), (0.1, 0.3, 0.9, 1.0), (0.9, 0.1, 0.1, 1.0)


class ObjectPushEnv(TactileEnv):
    """Push a cube along a path (2-D action: sideways velocity, yaw rate; forward push is automatic)."""

    mount = "side"
    tip_collision = True
    # Workframe on the table at cube height; x is the pushing direction, z points down.
    workframe = Frame((0.55, -0.20, CUBE_HALF), (math.pi, 0.0, math.pi / 2))
    tcp_limits = np.array([[0.0, 0.30], [-0.10, 0.10], [0, 0], [0, 0], [0, 0], [-math.pi / 4, math.pi / 4]])
    driven_axes = (True, True, False, False, False, True)
    camera_spec = CameraSpec(target=(0.6, -0.05, 0.0), distance=0.55, yaw=60.0, pitch=-45.0, fov=50.0)
    state_names = (
        "tcp_x", "tcp_y", "tcp_z", "tcp_roll", "tcp_pitch", "tcp_yaw",
        "tcp_vx", "tcp_vy", "tcp_vz", "tcp_wx", "tcp_wy", "tcp_wz",
        "cube_x", "cube_y", "cube_z", "cube_roll", "cube_pitch", "cube_yaw",
        "cube_vx", "cube_vy", "cube_vz", "cube_wx", "cube_wy", "cube_wz",
        "goal_x", "goal_y", "goal_z", "goal_roll", "goal_pitch", "goal_yaw",
    )  # fmt: skip
    # Tactile Gym 2's extended feature (12): TCP pose and goal pose in the workframe.
    feature_names = (
        "tcp_x", "tcp_y", "tcp_z", "tcp_roll", "tcp_pitch", "tcp_yaw",
        "goal_x", "goal_y", "goal_z", "goal_roll", "goal_pitch", "goal_yaw",
    )  # fmt: skip
    unscored_state: ClassVar[dict[str, str]] = {
        **dict.fromkeys(("tcp_z", "tcp_roll", "tcp_pitch", "tcp_vz", "tcp_wx", "tcp_wy"), HELD_AXIS),
        **dict.fromkeys(("cube_z", "cube_roll", "cube_pitch", "cube_vz", "cube_wx", "cube_wy"), HELD_BY_TABLE),
    }

    def _build_task(self) -> None:
        self.cube = box_body(self.client, (CUBE_HALF,) * 3, rgba=CUBE_RGBA, mass=CUBE_MASS)
        p.changeDynamics(
            self.cube,
            -1,
            lateralFriction=CUBE_FRICTION,
            spinningFriction=0.0,
            rollingFriction=0.0,
            restitution=0.0,
            frictionAnchor=1,
            physicsClientId=self.client,
        )
        self.sensor.add_stimulus(self.client, self.cube, lambda c: box_body(c, (CUBE_HALF,) * 3, rgba=CUBE_RGBA))
        p.changeDynamics(
            self.arm.body,
            self.arm.tip_link,
            contactStiffness=TIP_STIFFNESS,
            contactDamping=TIP_DAMPING,
            lateralFriction=TIP_FRICTION,
            physicsClientId=self.client,
        )
        self.markers = [marker_body(self.client, (0, 0, -1), FUTURE) for _ in range(N_GOALS)]
        self.goals = np.zeros((N_GOALS, 3))
        self.goal_yaws = np.zeros(N_GOALS)
        self.goal_index = 0
        self._done = self._reached_goal = False

    def _randomize(self) -> None:
        noise = OpenSimplex(seed=int(self.np_random.integers(2**31 - 1)))
        xs = CUBE_HALF + GOAL_SPACING * (1 + np.arange(N_GOALS))
        ys = PATH_AMPLITUDE * np.array([noise.noise2(i * 0.1, 1.0) for i in range(N_GOALS)])
        ys -= ys[0]
        self.goals = np.stack([xs, ys, np.zeros(N_GOALS)], axis=1)
        self.goal_yaws = np.gradient(ys, xs)  # the path's slope, used as the goal yaw (as Tactile Gym)
        self.goal_index = 0
        self._done = self._reached_goal = False
        for marker, goal in zip(self.markers, self.goals):
            pos = self.workframe.point_to_world(goal + np.array([0, 0, CUBE_HALF - 0.01]))  # on the table
            p.resetBasePositionAndOrientation(marker, pos.tolist(), [0, 0, 0, 1], physicsClientId=self.client)
            p.changeVisualShape(marker, -1, rgbaColor=list(FUTURE), physicsClientId=self.client)
        p.changeVisualShape(self.markers[0], -1, rgbaColor=list(CURRENT), physicsClientId=self.client)
        pos, quat = self.workframe.pose_to_world((CUBE_HALF, 0.0, 0.0), (0.0, 0.0, 0.0))
        p.resetBasePositionAndOrientation(self.cube, pos.tolist(), quat.tolist(), physicsClientId=self.client)

    def _start_pose(self):
        return np.zeros(3), np.zeros(3)

    def _action_to_twist(self, action: np.ndarray) -> np.ndarray:
        yaw = self.tcp_workframe_pose6()[5]
        facing = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        sideways = np.array([math.sin(yaw), -math.cos(yaw), 0.0])  # the tip's -y axis
        twist = np.zeros(6)
        twist[:3] = MAX_LIN_SPEED * (facing + action[0] * sideways)
        twist[5] = MAX_ANG_SPEED * action[1]
        return twist

    def cube_workframe(self) -> tuple[np.ndarray, np.ndarray]:
        """Cube centre and rotation matrix in the workframe."""
        pos, quat = p.getBasePositionAndOrientation(self.cube, physicsClientId=self.client)
        return self.workframe.point_from_world(pos), self.workframe.rot_from_world(rot_from_quat(quat))

    def goal_quat(self, goal_index: int | None = None) -> np.ndarray:
        """The orientation of goal ``goal_index`` (default: the current one)."""
        index = self.goal_index if goal_index is None else goal_index
        return np.asarray(p.getQuaternionFromEuler([0.0, 0.0, float(self.goal_yaws[index])]))

    def _after_physics(self) -> None:
        self._reached_goal = False
        cube, _ = self.cube_workframe()
        if np.linalg.norm(cube - self.goals[self.goal_index]) < GOAL_TOLERANCE:
            self._reached_goal = True
            p.changeVisualShape(self.markers[self.goal_index], -1, rgbaColor=list(REACHED), physicsClientId=self.client)
            if self.goal_index < N_GOALS - 1:
                self.goal_index += 1
                p.changeVisualShape(
                    self.markers[self.goal_index], -1, rgbaColor=list(CURRENT), physicsClientId=self.client
                )
            else:
                self._done = True  # the last goal

    def _state(self) -> np.ndarray:
        pose = self.tcp_workframe_pose6()
        tcp_v, tcp_w = self.tcp_workframe_velocity()
        cube, cube_rot = self.cube_workframe()
        cube_rpy = rpy_from_quat(quat_from_rot(cube_rot))
        lin, ang = p.getBaseVelocity(self.cube, physicsClientId=self.client)
        goal = self.goals[self.goal_index]
        return np.concatenate(
            [pose, tcp_v, tcp_w, cube, cube_rpy, self.workframe.vec_from_world(lin),
             self.workframe.vec_from_world(ang), goal, [0.0, 0.0, self.goal_yaws[self.goal_index]]]
        )  # fmt: skip

    def _dense_reward(self, goal_index: int) -> tuple[float, float]:
        """-(distance + orientation angle + misalignment) against goal ``goal_index``, and the distance."""
        cube, cube_rot = self.cube_workframe()
        dist = float(np.linalg.norm(cube - self.goals[goal_index]))
        orient = quat_angle(quat_from_rot(cube_rot), self.goal_quat(goal_index))
        _, tcp_rot = self.tcp_workframe()
        align = 1.0 - float(np.clip(tcp_rot[:, 0] @ cube_rot[:, 0], -1.0, 1.0))
        return -(dist + orient + align), dist

    def _reward_and_termination(self):
        dense, dist = self._dense_reward(self.goal_index)
        done = self._done
        reward = dense if self.reward_mode == "dense" else (1.0 if self._reached_goal else 0.0)
        switched = self._reached_goal and not done  # this step reached a goal and moved on to the next one
        previous = self._dense_reward(self.goal_index - 1)[0] if switched and self.reward_mode == "dense" else reward
        info = {"is_success": done, "goal_index": self.goal_index, "goal_distance": dist}
        info["reward_previous_goal"] = previous
        return reward, done, info
