"""m2r's visuotactile pybullet tasks (Tactile Gym 2 semantics), registered with Gymnasium.

import gymnasium, m2r.envs
env = gymnasium.make("m2r/EdgeFollow-v0", obs_mode="visuotactile", image_size=64)
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from m2r.envs.base import OBS_MODES, REWARD_MODES, TactileEnv, modalities
from m2r.envs.experts import expert_policy

TASKS = {
    "m2r/EdgeFollow-v0": ("m2r.envs.edge_follow:EdgeFollowEnv", 200),
    "m2r/ObjectPush-v0": ("m2r.envs.object_push:ObjectPushEnv", 350),
    "m2r/SurfaceFollowVert-v0": ("m2r.envs.surface_follow:SurfaceFollowVertEnv", 350),
}

for _env_id, (_entry, _steps) in TASKS.items():
    if _env_id not in registry:
        register(id=_env_id, entry_point=_entry, max_episode_steps=_steps)

__all__ = ["OBS_MODES", "REWARD_MODES", "TASKS", "TactileEnv", "expert_policy", "modalities"]
