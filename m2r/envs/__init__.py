"""m2r's visuotactile pybullet tasks (Tactile Gym 2 semantics), registered with Gymnasium.

import gymnasium, m2r.envs
env = gymnasium.make("m2r/EdgeFollow-v0", obs_mode="visuotactile", image_size=64)
"""

from __future__ import annotations

from gymnasium.envs.registration import registry

from m2r.envs.base import FEATURE_KEY, OBS_MODES, REWARD_MODES, TactileEnv, modalities
from m2r.envs.experts import expert_policy
from m2r.tasks import TASKS, register_tasks

register_tasks()


def env_class(env_id: str) -> type | None:
    """The class (or creator) registered as ``env_id``, without building an env; ``None`` if unregistered."""
    from gymnasium.envs.registration import load_env_creator

    spec = registry.get(env_id)
    if spec is None:
        return None
    entry = spec.entry_point
    return load_env_creator(entry) if isinstance(entry, str) else entry


def unscored_state(env_id: str) -> dict[str, str]:
    """The state fields a probe leaves out of its mean for ``env_id``, with why (``{}`` for an env
    that is not registered or declares none); reads the env class without building it."""
    return dict(getattr(env_class(env_id), "unscored_state", {}))


__all__ = [
    "FEATURE_KEY", "OBS_MODES", "REWARD_MODES", "TASKS", "TactileEnv", "env_class", "expert_policy", "modalities",
    "unscored_state",
]  # fmt: skip
