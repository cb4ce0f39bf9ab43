"""Playing the episodes of a collection: the env, each episode's seeds, what is stored, one episode.

Episode ``e`` (global index) gets its env and policy seeds from ``(seed, e)`` alone, so the data do
not depend on the number of workers or machines.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from m2r.data.format import STATE_KEY, CollectError
from m2r.data.writer import Episode, EpisodeRecorder
from m2r.errors import InputError
from m2r.tasks import env_spec, make_env


def collection_env_spec(env_id: str) -> gym.envs.registration.EnvSpec:
    """:func:`m2r.tasks.env_spec`, its errors as :class:`CollectError` (what :func:`~m2r.data.collect` raises)."""
    try:
        return env_spec(env_id)
    except InputError as err:
        raise CollectError(str(err)) from None


def collection_env(
    spec: gym.envs.registration.EnvSpec, env_kwargs: Mapping[str, Any], max_episode_steps: int | None = None
) -> gym.Env:
    """:func:`m2r.tasks.make_env`, its errors as :class:`CollectError`."""
    try:
        return make_env(spec, env_kwargs, max_episode_steps)
    except InputError as err:
        raise CollectError(str(err)) from None


def episode_seeds(seed: int, index: int) -> tuple[int, int]:
    """``(env seed, policy seed)`` of global episode ``index``: a function of ``(seed, index)`` only."""
    env_seed, policy_seed = np.random.SeedSequence(seed, spawn_key=(index,)).generate_state(2)
    return int(env_seed), int(policy_seed)


def stored_spaces(env: gym.Env, obs: Mapping[str, Any], info: Mapping[str, Any]) -> tuple[spaces.Dict, str]:
    """The stored observation space (env keys + ``state``) and where ``state`` comes from."""
    obs_space = env.observation_space
    if not isinstance(obs_space, spaces.Dict):
        raise CollectError(
            f"env {env.spec.id if env.spec else env}: observation space must be a Dict, got {type(obs_space).__name__}"
        )
    for k, s in obs_space.spaces.items():
        if not isinstance(s, (spaces.Box, spaces.Discrete, spaces.MultiDiscrete, spaces.MultiBinary)):
            raise CollectError(f"observation key {k!r}: {type(s).__name__} subspaces cannot be stored (flat Dict only)")
    if STATE_KEY in obs_space.spaces:
        source, state = "observation", np.asarray(obs[STATE_KEY])
    elif STATE_KEY in info:
        source, state = "info", np.asarray(info[STATE_KEY])
    else:
        source, state = "none", np.zeros(0, np.float32)
    state_space = spaces.Box(-np.inf, np.inf, state.shape, np.float32)
    return spaces.Dict({**obs_space.spaces, STATE_KEY: state_space}), source


def run_episode(
    env: gym.Env,
    policy: Any,
    recorder: EpisodeRecorder,
    index: int,
    seed: int,
    on_step: Callable[[], None] | None = None,
) -> Episode:
    """Play global episode ``index`` to its end and return it as an :class:`~m2r.data.writer.Episode`."""
    env_seed, policy_seed = episode_seeds(seed, index)
    if hasattr(policy, "reset"):
        policy.reset(policy_seed)
    obs, info = env.reset(seed=env_seed)
    recorder.reset(obs, info)
    while True:
        action = policy(obs, info)
        obs, reward, terminated, truncated, info = env.step(action)
        recorder.step(action, obs, reward, terminated, truncated, info)
        if on_step is not None:
            on_step()
        if terminated or truncated:
            return recorder.finish(index, env_seed)
