"""SurfaceFollowVert: keep a side-facing sensor pressed on a bumpy vertical wall while crossing it.

Tactile Gym 2's surface_follow-v2 ("xRz" movement, "vertical_simplex"): the wall's profile varies
along the travel direction, 0.025 x OpenSimplex noise; the sensor is carried automatically toward a
goal 0.15 m to one side (0.7 x full speed, as for the DIGIT) and the agent controls the pressing
velocity and the yaw rate. Dense reward -(10 x |press depth - target depth| +
3 x (1 - cos(sensor axis, surface normal))); sparse: the dense rewards summed, paid at the goal.

Fixed here: the wall is a double-sided mesh placed exactly where the reward's surface model says
(Tactile Gym's heightfield was offset by half its height range and invisible to the camera).
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from opensimplex import OpenSimplex

from m2r.envs.base import HELD_AXIS, MAX_ANG_SPEED, MAX_LIN_SPEED, TactileEnv
from m2r.envs.geometry import Frame, quat_from_rot
from m2r.envs.scene import CameraSpec, marker_body, mesh_body

WALL_X, WALL_Z = 0.65, 0.175
N_VERTICES, GRID = 64, 0.006
AMPLITUDE = 0.025
WALL_HALF_HEIGHT = 0.1
EMBED = 0.0015  # target press depth, m (DIGIT)
AUTO_SPEED = 0.7  # fraction of full speed of the automatic sideways motion (DIGIT)
GOAL_OFFSET = 0.15
GOAL_TOLERANCE = 0.01
WALL_RGBA = (0.3, 0.45, 0.9, 1.0)


def wall_mesh(ys: np.ndarray, xs: np.ndarray) -> tuple[list, list]:
    """Vertices/indices of a vertical sheet through (xs[i], ys[i]) spanning the wall's height (both sides)."""
    verts = []
    for x, y in zip(xs, ys):
        verts += [[float(x), float(y), WALL_Z - WALL_HALF_HEIGHT], [float(x), float(y), WALL_Z + WALL_HALF_HEIGHT]]
    idx = []
    for i in range(len(xs) - 1):
        a, b, c, d = 2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3
        idx += [a, c, b, b, c, d, a, b, c, b, d, c]
    return verts, idx


class SurfaceFollowVertEnv(TactileEnv):
    """Cross a bumpy vertical wall at a steady press depth (2-D action: press velocity, yaw rate)."""

    mount = "side"
    # Workframe at the wall's centre: x into the wall, y = -world y, z = -world z.
    workframe = Frame((WALL_X, 0.0, WALL_Z), (math.pi, 0.0, 0.0))
    tcp_limits = np.array([[-0.025, 0.025], [-0.15, 0.15], [0, 0], [0, 0], [0, 0], [-math.pi / 4, math.pi / 4]])
    driven_axes = (True, True, False, False, False, True)
    camera_spec = CameraSpec(target=(0.62, 0.0, 0.17), distance=0.55, yaw=-60.0, pitch=-25.0, fov=50.0)
    state_names = (
        "tcp_x", "tcp_y", "tcp_z", "tcp_qx", "tcp_qy", "tcp_qz", "tcp_qw",
        "tcp_vx", "tcp_vy", "tcp_vz", "tcp_wx", "tcp_wy", "tcp_wz", "goal_x", "goal_y", "goal_z",
        "surface_x", "surface_normal_x", "surface_normal_y", "surface_normal_z", "press_depth",
    )  # fmt: skip
    # Tactile Gym 2's extended feature (6): TCP and goal positions in the workframe.
    feature_names = ("tcp_x", "tcp_y", "tcp_z", "goal_x", "goal_y", "goal_z")
    unscored_state: ClassVar[dict[str, str]] = dict.fromkeys(
        ("tcp_z", "tcp_qx", "tcp_qy", "tcp_vz", "tcp_wx", "tcp_wy"), HELD_AXIS
    )

    def _build_task(self) -> None:
        self.wall = -1
        self.goal_marker = marker_body(self.client, (0, 0, -1), rgba=(0.1, 0.8, 0.1, 1.0))
        self.grid_y = (np.arange(N_VERTICES) - (N_VERTICES - 1) / 2) * GRID  # world y of the vertices
        self.heights = np.zeros(N_VERTICES)

    # --- the surface model (workframe) ----------------------------------------------------------
    def surface_x(self, y_wf: float | np.ndarray) -> np.ndarray:
        """Workframe x of the wall at workframe y (piecewise linear, as the mesh)."""
        return -np.interp(-np.asarray(y_wf), self.grid_y, self.heights)

    def surface_normal(self, y_wf: float) -> np.ndarray:
        """Unit normal pointing into the wall, in the workframe."""
        y_w = -float(y_wf)
        i = int(np.clip(np.searchsorted(self.grid_y, y_w) - 1, 0, N_VERTICES - 2))
        slope = (self.heights[i + 1] - self.heights[i]) / GRID  # dh/dy_world
        n_world = np.array([1.0, slope, 0.0]) / math.hypot(1.0, slope)  # grad of x - WALL_X + h(y)
        return self.workframe.rot.T @ n_world

    def _randomize(self) -> None:
        noise = OpenSimplex(seed=int(self.np_random.integers(2**31 - 1)))
        self.heights = AMPLITUDE * np.array([noise.noise2(i * 0.05, 0.05) for i in range(N_VERTICES)])
        verts, idx = wall_mesh(self.grid_y, WALL_X - self.heights)
        self.wall = mesh_body(self.client, verts, idx, rgba=WALL_RGBA, collision=False)
        self.sensor.add_stimulus(self.client, self.wall, lambda c: mesh_body(c, verts, idx, rgba=WALL_RGBA))
        side = 1.0 if self.np_random.random() < 0.5 else -1.0
        self.goal = np.array([float(self.surface_x(side * GOAL_OFFSET)), side * GOAL_OFFSET, 0.0])
        self._place_goal_marker()

    def _start_pose(self):
        return np.array([float(self.surface_x(0.0)) + EMBED, 0.0, 0.0]), np.zeros(3)

    def _action_to_twist(self, action: np.ndarray) -> np.ndarray:
        twist = np.zeros(6)
        twist[0] = MAX_LIN_SPEED * action[0]
        twist[1] = math.copysign(AUTO_SPEED * MAX_LIN_SPEED, self.goal[1])
        twist[5] = MAX_ANG_SPEED * action[1]
        return twist

    def press_depth(self, pos_wf: np.ndarray) -> float:
        """How far (m) the TCP is past the wall surface along x (positive = pressed in)."""
        return float(pos_wf[0] - self.surface_x(pos_wf[1]))

    def _state(self) -> np.ndarray:
        pos, rot = self.tcp_workframe()
        vel, ang = self.tcp_workframe_velocity()
        return np.concatenate(
            [pos, quat_from_rot(rot), vel, ang, self.goal, [float(self.surface_x(pos[1]))],
             self.surface_normal(pos[1]), [self.press_depth(pos)]]
        )  # fmt: skip

    def _reward_and_termination(self):
        pos, rot = self.tcp_workframe()
        reached = float(np.linalg.norm(pos - self.goal)) < GOAL_TOLERANCE
        cos = float(np.clip(rot[:, 0] @ self.surface_normal(pos[1]), -1.0, 1.0))
        dense = -(10.0 * abs(self.press_depth(pos) - EMBED) + 3.0 * (1.0 - cos))
        if self.reward_mode == "dense":
            reward = dense
        else:
            self._sparse_sum += dense
            reward = self._sparse_sum if reached else 0.0
        return reward, reached, {"is_success": reached, "press_depth": self.press_depth(pos)}

    def reset(self, *, seed=None, options=None):
        self._sparse_sum = 0.0
        return super().reset(seed=seed, options=options)
