"""m2r's task ids and their Gymnasium registration, without importing pybullet (``import m2r`` runs it),
and :func:`make_env`, the one way every stage (collection, RL, rendering) builds an env from an id.

Entry points are strings, so registering costs nothing: ``gymnasium.make("m2r/EdgeFollow-v0")`` and
SB3's ``make_vec_env("m2r/EdgeFollow-v0")`` work after ``import m2r``; pybullet loads on the first make.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from m2r.errors import InputError, env_error

if TYPE_CHECKING:
    import gymnasium as gym
    from gymnasium.envs.registration import EnvSpec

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


def env_spec(env_id: str) -> EnvSpec:
    """The registered spec of ``env_id``; ``module:EnvId`` (Gymnasium's syntax) imports ``module`` first."""
    import gymnasium as gym

    name = env_id
    if ":" in env_id:
        module, name = env_id.split(":", 1)
        try:
            importlib.import_module(module)
        except ImportError as err:
            raise InputError(f"--env {env_id}: cannot import module {module!r}: {err}") from None
    try:
        return gym.spec(name)
    except gym.error.Error as err:
        raise InputError(f"--env {env_id}: {err}") from None


def make_env(
    env: str | EnvSpec, env_kwargs: Mapping[str, Any] | None = None, max_episode_steps: int | None = None
) -> gym.Env:
    """One env of ``env`` (an id or a spec); an unknown id, env kwarg or bad value is an InputError naming it."""
    import gymnasium as gym

    spec = env_spec(env) if isinstance(env, str) else env
    kwargs = dict(env_kwargs or {})
    if max_episode_steps:
        kwargs["max_episode_steps"] = max_episode_steps
    try:
        return gym.make(spec, **kwargs)
    except (TypeError, ValueError, gym.error.Error) as err:  # an unknown kwarg, a bad value
        raise InputError(env_error(spec.id, kwargs, err)) from None
