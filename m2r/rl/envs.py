"""Vectorised training and evaluation envs for SB3 (any Gymnasium id, ``module:EnvId`` too)."""

from __future__ import annotations

from functools import partial
from typing import Any

from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv, VecFrameStack, VecMonitor

from m2r.tasks import make_env


def make_vec_env(
    env_id: str, env_kwargs: dict[str, Any], n_envs: int, seed: int, frame_stack: int = 1, subproc: bool = True
) -> VecEnv:
    """``n_envs`` copies (in subprocesses when ``subproc`` and more than one), monitored, seeded, stacked."""
    fns = [partial(make_env, env_id, dict(env_kwargs)) for _ in range(n_envs)]
    venv: VecEnv = SubprocVecEnv(fns, start_method="spawn") if subproc and n_envs > 1 else DummyVecEnv(fns)
    venv = VecMonitor(venv)
    venv.seed(seed)
    if frame_stack > 1:
        venv = VecFrameStack(venv, frame_stack, channels_order="last")
    return venv
