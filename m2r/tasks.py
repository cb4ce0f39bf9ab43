"""m2r's task ids and their Gymnasium registration, without importing pybullet (``import m2r`` runs it).

Entry points are strings, so registering costs nothing: ``gymnasium.make("m2r/EdgeFollow-v0")`` and
SB3's ``make_vec_env("m2r/EdgeFollow-v0")`` work after ``import m2r``; pybullet loads on the first make.
"""

from __future__ import annotations

# id -> (entry point, max episode steps: Tactile Gym 2's M2CURL settings)
TASKS: dict[str, tuple[str, int]] = {
    "m2r/EdgeFollow-v0": ("m2r.envs.edge_follow:EdgeFollowEnv", 200),
    "m2r/ObjectPush-v0": ("m2r.envs.object_push:ObjectPushEnv", 350),
    "m2r/SurfaceFollowVert-v0": ("m2r.envs.surface_follow:SurfaceFollowVertEnv", 350),
}


def register_tasks() -> None:
    """Register m2r's tasks with Gymnasium (idempotent)."""
    from gymnasium.envs.registration import register, registry

    for env_id, (entry, steps) in TASKS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry, max_episode_steps=steps)
