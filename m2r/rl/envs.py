"""Vectorised training and evaluation envs for SB3 (any Gymnasium id, ``module:EnvId`` too)."""

from __future__ import annotations

import copy
from functools import partial
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv, VecFrameStack, VecMonitor

from m2r.tasks import make_env


class EpisodeRecorder(gym.Wrapper):
    """Keeps what the current episode's reset drew from (its seed, or the env's generator state before it) and
    the actions since, so that a new env can replay the episode to the same state (``m2r_episode`` /
    ``m2r_replay``, called through ``VecEnv.env_method``; :mod:`m2r.rl.resume_state`)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self._start: dict[str, Any] = {"seed": None, "rng": None, "options": None}
        self._actions: list[np.ndarray] = []

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> Any:
        rng = getattr(self.env.unwrapped, "_np_random", None)
        state = None if seed is not None or rng is None else copy.deepcopy(rng.bit_generator.state)
        self._start, self._actions = {"seed": seed, "rng": state, "options": options}, []
        return self.env.reset(seed=seed, options=options)

    def step(self, action: Any) -> Any:
        self._actions.append(np.array(action, copy=True))
        return self.env.step(action)

    def m2r_episode(self) -> dict[str, Any]:
        """The current episode: ``seed``, ``rng`` (the generator's state before the reset, when unseeded),
        ``options`` and ``actions`` (one row per step so far)."""
        space = self.action_space
        actions = np.stack(self._actions) if self._actions else np.zeros((0, *space.shape), space.dtype)
        return {**self._start, "actions": actions}

    def m2r_replay(self, episode: dict[str, Any]) -> None:
        """Reset as :meth:`m2r_episode`'s episode was reset and take its actions again."""
        if episode["rng"] is not None:
            self.env.unwrapped._np_random = generator_from_state(episode["rng"])
        self.reset(seed=episode["seed"], options=episode["options"])
        for action in episode["actions"]:
            self.step(action)


def generator_from_state(state: dict[str, Any]) -> np.random.Generator:
    """A NumPy generator in ``state`` (a ``bit_generator.state``)."""
    rng = np.random.Generator(getattr(np.random, state["bit_generator"])())
    rng.bit_generator.state = state
    return rng


def _recorded_env(env_id: str, env_kwargs: dict[str, Any]) -> gym.Env:
    return EpisodeRecorder(make_env(env_id, env_kwargs))


def make_vec_env(
    env_id: str, env_kwargs: dict[str, Any], n_envs: int, seed: int, frame_stack: int = 1, subproc: bool = True
) -> VecEnv:
    """``n_envs`` copies (in subprocesses when ``subproc`` and more than one), recorded, monitored, seeded,
    stacked."""
    fns = [partial(_recorded_env, env_id, dict(env_kwargs)) for _ in range(n_envs)]
    venv: VecEnv = SubprocVecEnv(fns, start_method="spawn") if subproc and n_envs > 1 else DummyVecEnv(fns)
    venv = VecMonitor(venv)
    venv.seed(seed)
    if frame_stack > 1:
        venv = VecFrameStack(venv, frame_stack, channels_order="last")
    return venv
