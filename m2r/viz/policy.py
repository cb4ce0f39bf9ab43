"""A trained policy's episode as pictures: load an ``m2r finetune`` run folder and roll it out.

    rollout = rollout_run("data/quickstart/runs/m2r-EdgeFollow-v0__sac__frozen__visuotactile__s0")
    plot_frame_strip(rollout.frames)

The run's envs are built as for its evaluations (:func:`m2r.rl.build.make_run_env`: frame stack, frozen
features, saved observation normalisation; raw rewards), so the policy sees what it was trained on; the
frames are the task's own visual camera and tactile images, whatever the run observed (``m2r eval --gif``
shows the same streams).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from m2r.run_folder import MODEL_FILE, read_config


@dataclass
class Rollout:
    """One episode: ``frames[t]`` is what the task showed before action ``t`` (visual, tactile)."""

    frames: list[dict[str, np.ndarray]]
    actions: np.ndarray  # (T, action dims)
    rewards: np.ndarray  # (T,)
    states: np.ndarray  # (T, state dims): info["state"] after each action, when the env gives it
    done: bool  # the episode ended (terminated or truncated), rather than stopping at max_steps
    info: dict[str, Any] = field(default_factory=dict)  # the last step's info
    env_id: str | None = None  # the task, when known (a run folder's config)

    @property
    def length(self) -> int:
        return len(self.rewards)

    @property
    def episode_return(self) -> float:
        return float(self.rewards.sum())

    @property
    def score(self) -> float | None:
        """The episode's expert-normalised return (:func:`m2r.scores.expert_score`), ``None`` without a
        reference for the task (or an unknown task)."""
        if self.env_id is None:
            return None
        from m2r.scores import expert_score

        score = expert_score(self.env_id, self.episode_return)
        return None if score is None else float(score)


def load_policy(run_dir: str | os.PathLike, seed: int = 12_345, device: str = "cpu") -> tuple[Any, Any]:
    """``(model, env)``: the run's SB3 model (``model.zip``) on a one-env VecEnv built like its eval env
    (the run's saved observation normalisation, frozen; raw rewards)."""
    from m2r.rl.loading import load_run_model

    run_dir = Path(run_dir)
    cfg = read_config(run_dir)
    if not (run_dir / MODEL_FILE).is_file():
        raise FileNotFoundError(f"{run_dir / MODEL_FILE}: no such file; has the run saved a checkpoint yet?")
    return load_run_model(run_dir / MODEL_FILE, seed, device, cfg)  # tensors only, no pickle


def task_of(venv: Any) -> Any:
    """The unwrapped Gymnasium env inside a one-env SB3 VecEnv (through its wrappers)."""
    while not hasattr(venv, "envs"):
        venv = venv.venv
    return venv.envs[0].unwrapped


def snapshot(task: Any) -> dict[str, np.ndarray]:
    """The task's visual camera image and tactile image now (an m2r :class:`~m2r.envs.TactileEnv`)."""
    if not (hasattr(task, "camera") and hasattr(task, "tactile_image")):
        raise TypeError(f"{type(task).__name__} has no visual camera and tactile sensor to picture")
    return {"visual": task.camera.image(), "tactile": task.tactile_image()}


def rollout(
    model: Any, env: Any, seed: int = 12_345, max_steps: int | None = None, deterministic: bool = True
) -> Rollout:
    """Play one episode of ``model`` on a one-env VecEnv (from :func:`load_policy`), seeded with ``seed``,
    up to ``max_steps`` actions (default: to the end of the episode)."""
    task = task_of(env)
    env.seed(seed)
    obs = env.reset()
    frames, actions, rewards, states = [], [], [], []
    done, info = False, {}
    while not done and (max_steps is None or len(rewards) < max_steps):
        frames.append(snapshot(task))
        action, _ = model.predict(obs, deterministic=deterministic)
        obs, reward, dones, infos = env.step(action)
        info = dict(infos[0])
        actions.append(np.asarray(action[0], dtype=np.float32))
        rewards.append(float(reward[0]))
        if "state" in info:
            states.append(np.asarray(info["state"], dtype=np.float32))
        done = bool(dones[0])
    return Rollout(
        frames=frames,
        actions=np.array(actions, dtype=np.float32),
        rewards=np.array(rewards, dtype=np.float64),
        states=np.array(states, dtype=np.float32),
        done=done,
        info=info,
    )


def rollout_run(
    run_dir: str | os.PathLike,
    seed: int = 12_345,
    max_steps: int | None = None,
    deterministic: bool = True,
    device: str = "cpu",
) -> Rollout:
    """Load an ``m2r finetune`` run folder's model and play one episode of it (see :func:`rollout`)."""
    model, env = load_policy(run_dir, seed, device)
    try:
        result = rollout(model, env, seed, max_steps, deterministic)
    finally:
        env.close()
    result.env_id = read_config(run_dir)["env"]
    return result
