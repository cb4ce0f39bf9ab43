"""The policies a collection plays: ``random``, ``expert`` (the task's scripted one), an SB3 model zip,
or any picklable ``factory(env) -> policy``. A policy is ``__call__(obs, info) -> action`` with an
optional ``reset(seed)``, called with each episode's policy seed."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym

from m2r.data.format import CollectError
from m2r.run_folder import CONFIG_FILE

PolicySpec = str | Callable[[gym.Env], Any]
SB3_ALGOS = ("PPO", "SAC", "TD3", "A2C", "DDPG", "DQN")


class RandomPolicy:
    """Uniform samples of the action space, from a per-episode seed."""

    def __init__(self, env: gym.Env):
        self.space = env.action_space

    def reset(self, seed: int) -> None:
        self.space.seed(seed)

    def __call__(self, obs: Any, info: Any) -> Any:
        return self.space.sample()


class ExpertPolicy:
    """The task's scripted expert, ``m2r.envs.expert_policy``, rebuilt with each episode's seed."""

    def __init__(self, env: gym.Env, noise: float = 0.0):
        try:
            from m2r.envs import expert_policy
        except ImportError as err:
            raise CollectError(f"--policy expert needs m2r.envs.expert_policy: {err}") from None
        self._make = lambda seed: expert_policy(env, noise=noise, seed=seed)
        try:
            self._act = self._make(None)
        except (TypeError, ValueError) as err:
            raise CollectError(f"--policy expert: {err}") from None

    def reset(self, seed: int) -> None:
        self._act = self._make(seed)

    def __call__(self, obs: Any, info: Any) -> Any:
        return self._act(obs, info)


class SB3Policy:
    """A Stable-Baselines3 model zip: an ``m2r finetune`` model, rebuilt from its run's ``config.yaml``
    and loaded as tensors only (:mod:`m2r.rl.sb3_zip`) behind the run's frame stack, frozen encoder, feature
    stack and normalisation (:func:`m2r.load_policy`), so it acts on the env's own observations; with
    ``trust_pickle`` also any SB3 zip (PPO, SAC, TD3, A2C, DDPG or DQN), which SB3 unpickles -- running any
    code the file holds -- and which is given the observations as they are."""

    def __init__(self, path: str | os.PathLike, deterministic: bool = False, trust_pickle: bool = False):
        self.deterministic = deterministic
        path = Path(path)
        if (path.parent / CONFIG_FILE).is_file():
            from m2r.checkpoint import CheckpointError
            from m2r.rl.run_policy import load_policy

            try:
                self.model = load_policy(path)
                return
            except CheckpointError:
                if not trust_pickle:
                    raise
        if not trust_pickle:
            raise CollectError(
                f"--policy {path}: not an m2r finetune model (no config.yaml beside it); loading another SB3 zip "
                "unpickles it, which runs any code the file holds: pass --trust-pickle only for a file you trust "
                "as much as a program"
            )
        import stable_baselines3 as sb3

        errors = []
        for name in SB3_ALGOS:
            try:
                self.model = getattr(sb3, name).load(path, device="cpu")
                break
            except Exception as err:  # the wrong algorithm raises anything from KeyError to TypeError
                errors.append(f"{name}: {type(err).__name__}: {err}")
        else:
            raise CollectError(f"--policy {path}: not loadable as an SB3 model:\n  " + "\n  ".join(errors))

    def reset(self, seed: int) -> None:
        import torch

        torch.manual_seed(seed)
        if hasattr(self.model, "reset"):  # an m2r run's policy: its frame and feature stacks start afresh
            self.model.reset()

    def __call__(self, obs: Any, info: Any) -> Any:
        return self.model.predict(obs, deterministic=self.deterministic)[0]


def make_policy(
    policy: PolicySpec, env: gym.Env, expert_noise: float = 0.0, deterministic: bool = False, trust_pickle: bool = False
) -> Any:
    """A policy object (``__call__(obs, info) -> action``, optional ``reset(seed)``) from a spec."""
    if callable(policy):
        return policy(env)
    if policy == "random":
        return RandomPolicy(env)
    if policy == "expert":
        return ExpertPolicy(env, expert_noise)
    path = Path(policy)
    if path.suffix == ".zip" or path.exists():
        if not path.exists():
            raise CollectError(f"--policy {policy}: no such file")
        return SB3Policy(path, deterministic, trust_pickle)
    raise CollectError(f"--policy {policy!r}: expected expert, random or a path to an SB3 model .zip")


def policy_name(policy: PolicySpec) -> str:
    if callable(policy):
        return f"{getattr(policy, '__module__', '?')}:{getattr(policy, '__qualname__', repr(policy))}"
    return str(policy)
