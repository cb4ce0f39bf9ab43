"""Shared helpers of the data tests: run ``m2r`` in a subprocess, replay episodes independently."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import data_toy_env  # noqa: F401  (registers ToyDict-v0)
import gymnasium as gym
import numpy as np

from m2r.data import episode_seeds, load_episode

ROOT = Path(__file__).resolve().parents[1]
TESTS = Path(__file__).resolve().parent
TOY = "data_toy_env:ToyDict-v0"


def subprocess_env(**extra: str) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), str(TESTS), env.get("PYTHONPATH", "")])
    env.update(extra)
    return env


def m2r_cmd(*args: str) -> list[str]:
    return [sys.executable, "-m", "m2r", *map(str, args)]


def run_m2r(*args: str, check: bool = True, timeout: float = 120, **extra_env: str) -> subprocess.CompletedProcess:
    proc = subprocess.run(
        m2r_cmd(*args), env=subprocess_env(**extra_env), cwd=ROOT, capture_output=True, text=True, timeout=timeout
    )
    if check and proc.returncode != 0:
        raise AssertionError(f"m2r {' '.join(map(str, args))} exited {proc.returncode}:\n{proc.stdout}\n{proc.stderr}")
    return proc


def replay_random(index: int, seed: int, env_kwargs: dict | None = None) -> dict:
    """Episode ``index`` of a ``--policy random`` collection, produced again straight from the env."""
    env = gym.make(TOY, **(env_kwargs or {}))
    env_seed, policy_seed = episode_seeds(seed, index)
    env.action_space.seed(policy_seed)
    obs, info = env.reset(seed=env_seed)
    frames = [dict(obs, state=obs.get("state", info["state"]))]
    actions, rewards, terms, truncs = [], [], [], []
    while True:
        a = env.action_space.sample()
        obs, r, te, tr, info = env.step(a)
        frames.append(dict(obs, state=obs.get("state", info["state"])))
        actions.append(a)
        rewards.append(r)
        terms.append(te)
        truncs.append(tr)
        if te or tr:
            break
    env.close()
    return {
        "observations": {k: np.stack([f[k] for f in frames]) for k in frames[0]},
        "actions": np.stack(actions),
        "rewards": np.asarray(rewards, np.float32),
        "terminations": np.asarray(terms),
        "truncations": np.asarray(truncs),
        "seed": env_seed,
    }


def episodes_by_index(spec) -> dict[int, dict]:
    """Every complete episode of a dataset, loaded, keyed by global index."""
    from m2r.data import read_info

    return {e.index: load_episode(e) for e in read_info(spec).episodes}


def assert_same_episode(a: dict, b: dict) -> None:
    assert sorted(a["observations"]) == sorted(b["observations"])
    for k in a["observations"]:
        np.testing.assert_array_equal(a["observations"][k], b["observations"][k], err_msg=k)
    for k in ("actions", "rewards", "terminations", "truncations"):
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
