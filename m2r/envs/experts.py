"""Scripted experts: one per task, driven by the privileged simulator state.

``expert_policy(env, noise=0.1, seed=0)`` returns a callable ``(obs, info) -> action``; ``noise`` is
the standard deviation of Gaussian noise added to each action (before clipping to [-1, 1]).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from m2r.envs.base import MAX_ANG_SPEED, MAX_LIN_SPEED, TactileEnv, _wrap
from m2r.envs.edge_follow import EdgeFollowEnv
from m2r.envs.object_push import CUBE_HALF, ObjectPushEnv
from m2r.envs.surface_follow import EMBED, SurfaceFollowVertEnv

Policy = Callable[[Any, dict], np.ndarray]


def _scaled(v: np.ndarray) -> np.ndarray:
    """Scale a vector so that its largest component is at most 1 (keeps the direction)."""
    m = float(np.max(np.abs(v)))
    return v / m if m > 1.0 else v


def edge_follow_action(env: EdgeFollowEnv) -> np.ndarray:
    """Full speed along the edge toward the goal, correcting the sideways offset."""
    pos, _ = env.tcp_workframe()
    direction = env.direction[:2]
    normal = np.array([-direction[1], direction[0]])
    along = float((env.goal[:2] - pos[:2]) @ direction)
    velocity = direction * np.clip(along / 0.01, -1.0, 1.0) - normal * env.edge_offset(pos) * 5.0 / MAX_LIN_SPEED * 0.1
    return _scaled(velocity)


def object_push_action(env: ObjectPushEnv) -> np.ndarray:
    """Keep the gel flush with the cube's face and push off-centre to turn it toward the path.

    Aims at the goal two ahead of the current one; pushing left of the cube's centre turns it
    right and vice versa (quasi-static pushing), so the contact offset is set from the heading error.
    """
    pose = env.tcp_workframe_pose6()
    cube, cube_rot = env.cube_workframe()
    cube_yaw = math.atan2(cube_rot[1, 0], cube_rot[0, 0])
    target = env.goals[min(env.goal_index + 2, len(env.goals) - 1)]
    to_target = target[:2] - cube[:2]
    heading_err = float(_wrap(math.atan2(to_target[1], to_target[0]) - cube_yaw))
    face = np.array([math.cos(cube_yaw), math.sin(cube_yaw)])
    left = np.array([-face[1], face[0]])
    offset = float(np.clip(-0.01 * heading_err, -0.012, 0.012))
    contact = cube[:2] - face * CUBE_HALF + left * offset
    yaw = pose[5]
    sideways = np.array([math.sin(yaw), -math.cos(yaw)])
    lateral = float((contact - pose[:2]) @ sideways) * 1.5 / MAX_LIN_SPEED
    turn = float(_wrap(cube_yaw + 0.3 * heading_err - yaw)) * 1.5 / MAX_ANG_SPEED
    return np.array([lateral, turn])


def surface_follow_action(env: SurfaceFollowVertEnv) -> np.ndarray:
    """Track the target press depth (with feed-forward of the wall's slope) and the surface normal."""
    pos, rot = env.tcp_workframe()
    vy = math.copysign(0.7 * MAX_LIN_SPEED, env.goal[1])
    ahead = pos[1] + vy * 0.1
    slope = (float(env.surface_x(ahead + 1e-3)) - float(env.surface_x(ahead - 1e-3))) / 2e-3
    vx = slope * vy + 5.0 * (EMBED - env.press_depth(pos))
    normal = env.surface_normal(ahead)
    yaw = math.atan2(rot[1, 0], rot[0, 0])
    yaw_err = float(_wrap(math.atan2(normal[1], normal[0]) - yaw))
    return np.array([vx / MAX_LIN_SPEED, yaw_err * 3.0 / MAX_ANG_SPEED])


_EXPERTS: dict[type, Callable[[Any], np.ndarray]] = {
    EdgeFollowEnv: edge_follow_action,
    ObjectPushEnv: object_push_action,
    SurfaceFollowVertEnv: surface_follow_action,
}


def expert_policy(env: gym.Env, noise: float = 0.0, seed: int | None = None) -> Policy:
    """The scripted expert of an m2r task, as a callable ``(obs, info) -> action``."""
    task = env.unwrapped
    act = next((fn for cls, fn in _EXPERTS.items() if isinstance(task, cls)), None)
    if act is None or not isinstance(task, TactileEnv):
        raise TypeError(f"no scripted expert for {type(task).__name__}; m2r's tasks have one: {list(_EXPERTS)}")
    if noise < 0:
        raise ValueError(f"noise must be >= 0, got {noise}")
    rng = np.random.default_rng(seed)

    def policy(obs: Any, info: dict) -> np.ndarray:
        action = np.asarray(act(task), dtype=np.float64)
        if noise > 0:
            action = action + rng.normal(0.0, noise, size=action.shape)
        return np.clip(action, -1.0, 1.0).astype(np.float32)

    return policy
