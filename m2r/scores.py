"""The expert-normalised score ``(R - R_zero) / (R_expert - R_zero)`` and its reference returns.

R_zero is the return of the zero action, R_expert that of the task's scripted expert (noise 0), both
measured by m2r itself (:func:`measure_reference`, ``m2r baselines``) on fixed seeds and kept in a
small committed table (``m2r/reference_returns.json``) keyed by env id (the id carries the version).
A score of 0 is doing nothing, 1 is the expert. Envs with no entry (foreign envs) have no score.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

REFERENCE_FILE = Path(__file__).with_name("reference_returns.json")
REFERENCE_EPISODES = 20
REFERENCE_SEED = 777_000  # episodes use seeds REFERENCE_SEED + i, apart from every run's eval seeds


def reference_table(path: str | Path = REFERENCE_FILE) -> dict[str, dict[str, Any]]:
    """``{env_id: {"zero": R_zero, "expert": R_expert, ...}}`` from the committed table (``{}`` if absent)."""
    path = Path(path)
    if not path.exists():
        return {}
    return json.loads(path.read_text())["envs"]


def reference_returns(env_id: str) -> tuple[float, float] | None:
    """``(R_zero, R_expert)`` of ``env_id``, or ``None`` for an env m2r has no reference for."""
    entry = reference_table().get(env_id)
    return None if entry is None else (float(entry["zero"]), float(entry["expert"]))


def normalized_score(returns: Any, reference: tuple[float, float]) -> Any:
    """``(R - R_zero) / (R_expert - R_zero)`` of a return (float) or an array of them, given ``(R_zero, R_expert)``."""
    zero, expert = reference
    if isinstance(returns, (int, float)):
        return (float(returns) - zero) / (expert - zero)
    return (np.asarray(returns, dtype=np.float64) - zero) / (expert - zero)


def expert_score(env_id: str, returns: float | Sequence[float] | np.ndarray) -> float | np.ndarray | None:
    """The expert-normalised score of a return or an array of them; ``None`` without a reference for ``env_id``."""
    ref = reference_returns(env_id)
    return None if ref is None else normalized_score(returns, ref)


def format_score(score: float | None) -> str:
    """``"0.83"``, or ``"–"`` when there is none."""
    return "–" if score is None or not math.isfinite(score) else f"{score:.2f}"


def _episode_return(env: Any, act: Callable[[Any, dict], np.ndarray], seed: int) -> float:
    obs, info = env.reset(seed=seed)
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(act(obs, info))
        total += float(reward)
        done = terminated or truncated
    return total


def measure_reference(env_id: str, episodes: int = REFERENCE_EPISODES, seed: int = REFERENCE_SEED,
                      progress: bool = True) -> dict[str, Any]:  # fmt: skip
    """Zero-action and expert (noise 0) returns of an m2r task over ``episodes`` fixed seeds."""
    import gymnasium as gym
    from tqdm import tqdm

    import m2r.envs
    from m2r import __version__

    env = gym.make(env_id, obs_mode="state")
    try:
        expert = m2r.envs.expert_policy(env.unwrapped, noise=0.0, seed=seed)
        zero_action = np.zeros(env.action_space.shape, np.float32)
        seeds = [seed + i for i in range(episodes)]
        bar = tqdm(total=2 * episodes, desc=env_id, unit="episode", disable=not progress)
        result = {}
        for name, act in (("zero", lambda o, i: zero_action), ("expert", expert)):
            returns = []
            for s in seeds:
                returns.append(_episode_return(env, act, s))
                bar.update()
            result[name] = float(np.mean(returns))
            result[f"{name}_std"] = float(np.std(returns))
        bar.close()
    finally:
        env.close()
    return {**result, "episodes": episodes, "seed": seed, "m2r_version": __version__}


def write_reference_table(entries: dict[str, dict[str, Any]], path: str | Path = REFERENCE_FILE) -> Path:
    """Merge ``entries`` into the table at ``path`` (atomically)."""
    from m2r.atomic import atomic_write_text

    path = Path(path)
    table = reference_table(path)
    table.update(entries)
    doc = {
        "about": "R_zero (zero action) and R_expert (scripted expert, noise 0) per env id, measured by "
        "`m2r baselines`; the expert-normalised score is (R - R_zero) / (R_expert - R_zero).",
        "envs": dict(sorted(table.items())),
    }
    atomic_write_text(path, json.dumps(doc, indent=2) + "\n")
    return path
