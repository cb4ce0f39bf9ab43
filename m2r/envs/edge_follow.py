"""EdgeFollow: slide the down-facing sensor along a straight raised edge at a random heading.

Tactile Gym 2's edge_follow-v0 ("xy" movement, "rand_height"): the edge's heading is uniform in
[-pi, pi), the sensor starts pressed 1.1-2.8 mm onto the start of the edge, and must reach the goal
0.175 m along it while keeping the edge centred under the sensor. Dense reward
-(xy distance to goal + 10 x perpendicular distance to the edge line); sparse: 1 at the goal.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
import pybullet as p

from m2r.envs.base import HELD_AXIS, MAX_LIN_SPEED, TactileEnv
from m2r.envs.geometry import Frame
from m2r.envs.scene import CameraSpec, box_body, marker_body

EDGE_HEIGHT = 0.035
EDGE_WIDTH = 0.035
EDGE_BEFORE, EDGE_AFTER = 0.02, 0.20  # the edge runs from -0.02 m to 0.20 m along its heading
GOAL_DISTANCE = 0.175
GOAL_TOLERANCE = 0.01
EMBED_RANGE = (0.0011, 0.0028)  # press depth, m (Tactile Gym's DIGIT "rand_height")
STIMULUS_RGBA = (0.85, 0.85, 0.88, 1.0)


class EdgeFollowEnv(TactileEnv):
    """Follow a straight edge to its far end (2-D action: workframe x, y velocity)."""

    mount = "down"
    # Workframe at the top of the edge, z pointing down (into the edge).
    workframe = Frame((0.65, 0.0, EDGE_HEIGHT), (math.pi, 0.0, math.pi / 2))
    tcp_limits = np.array([[-0.175, 0.175], [-0.175, 0.175], [-0.1, 0.1], [0, 0], [0, 0], [-math.pi, math.pi]])
    driven_axes = (True, True, False, False, False, False)
    camera_spec = CameraSpec(target=(0.65, 0.0, 0.02), distance=0.5, yaw=60.0, pitch=-50.0, fov=50.0)
    state_names = (
        "tcp_x", "tcp_y", "tcp_z", "tcp_vx", "tcp_vy", "tcp_vz", "goal_x", "goal_y", "goal_z",
        "edge_heading", "edge_heading_sin", "edge_heading_cos", "edge_offset", "press_depth",
    )  # fmt: skip
    unscored_state: ClassVar[dict[str, str]] = {
        "tcp_vz": HELD_AXIS + " (the press depth is set once per episode)",
        "edge_heading": "wraps at ±π (uniform over the circle); scored through edge_heading_sin/cos",
    }

    def _build_task(self) -> None:
        half = ((EDGE_BEFORE + EDGE_AFTER) / 2, EDGE_WIDTH / 2, EDGE_HEIGHT / 2)
        self._half = half

        def edge(client: int) -> int:
            return box_body(client, half, rgba=STIMULUS_RGBA)

        self.edge = box_body(self.client, half, rgba=STIMULUS_RGBA, collision=False)
        self.sensor.add_stimulus(self.client, self.edge, edge)
        self.goal_marker = marker_body(self.client, (0, 0, -1), rgba=(0.1, 0.8, 0.1, 1.0))
        self.heading = 0.0
        self.embed = EMBED_RANGE[0]

    def _randomize(self) -> None:
        rng = self.np_random
        self.place_edge(float(rng.uniform(-math.pi, math.pi)), float(rng.uniform(*EMBED_RANGE)))

    def place_edge(self, heading: float, embed: float) -> None:
        """Put the edge at ``heading`` (rad, workframe) and set the press depth for the next start."""
        self.heading, self.embed = float(heading), float(embed)
        self.direction = np.array([math.cos(self.heading), math.sin(self.heading), 0.0])
        # Left normal in the workframe; the box lies on the other side of the edge line.
        normal = np.array([-self.direction[1], self.direction[0], 0.0])
        centre_wf = (
            self.direction * (EDGE_AFTER - EDGE_BEFORE) / 2
            - normal * EDGE_WIDTH / 2
            + np.array([0.0, 0.0, EDGE_HEIGHT / 2])  # workframe z points down
        )
        pos, quat = self.workframe.pose_to_world(centre_wf, (0.0, 0.0, self.heading))
        p.resetBasePositionAndOrientation(self.edge, pos.tolist(), quat.tolist(), physicsClientId=self.client)
        self.goal = self.direction * GOAL_DISTANCE
        self._place_goal_marker()

    def _start_pose(self):
        return np.array([0.0, 0.0, self.embed]), np.zeros(3)

    def _action_to_twist(self, action: np.ndarray) -> np.ndarray:
        twist = np.zeros(6)
        twist[:2] = action * MAX_LIN_SPEED
        return twist

    def edge_offset(self, pos_wf: np.ndarray) -> float:
        """Signed perpendicular distance (m) of a workframe point from the edge line."""
        normal = np.array([-self.direction[1], self.direction[0]])
        return float(pos_wf[:2] @ normal)

    def _state(self) -> np.ndarray:
        pos, _ = self.tcp_workframe()
        vel, _ = self.tcp_workframe_velocity()
        return np.array(
            [*pos, *vel, *self.goal, self.heading, math.sin(self.heading), math.cos(self.heading),
             self.edge_offset(pos), pos[2]]
        )  # fmt: skip

    def _reward_and_termination(self):
        pos, _ = self.tcp_workframe()
        goal_dist = float(np.linalg.norm(pos[:2] - self.goal[:2]))
        reached = goal_dist < GOAL_TOLERANCE
        if self.reward_mode == "dense":
            reward = -(goal_dist + 10.0 * abs(self.edge_offset(pos)))
        else:
            reward = 1.0 if reached else 0.0
        return reward, reached, {"is_success": reached, "goal_distance": goal_dist}
