"""Deterministic evaluation and checkpoints of a run folder, kept current while SB3 trains.

The folder's files and their formats (``eval.csv``, ``status.json``) are :mod:`m2r.run_folder`'s.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnv

from m2r.rl.normalize import save_normalization, sync_normalization
from m2r.run_folder import (
    BUFFER_FILE,
    DONE,
    EPISODE_COLUMNS,
    EPISODES_FILE,
    EVAL_FILE,
    FRESH_SEED,
    MODEL_FILE,
    NORMALIZE_FILE,
    RESULT_COLUMNS,
    RESUME_FILE,
    RUNNING,
    fresh_episodes_file,
    read_eval_csv,
    write_eval_csv,
    write_status,
)
from m2r.scores import expert_score, format_score


def evaluate(model: BaseAlgorithm, env: VecEnv, episodes: int, seed: int, env_id: str | None = None) -> dict[str, Any]:
    """Deterministic returns over ``episodes`` episodes of a one-env VecEnv, reseeded identically each call;
    ``score`` is the mean return's expert-normalised score (NaN without a reference for ``env_id``);
    ``returns``, ``lengths`` and ``successes`` are the episodes'."""
    env.seed(seed)
    obs = env.reset()
    returns, lengths, successes = [], [], []
    ret, length = 0.0, 0
    while len(returns) < episodes:
        action, _ = model.predict(obs, deterministic=True)
        obs, reward, done, info = env.step(action)
        ret += float(reward[0])
        length += 1
        if done[0]:
            returns.append(ret)
            lengths.append(length)
            successes.append(float(bool(info[0].get("is_success", False))))
            ret, length = 0.0, 0
    score = expert_score(env_id, float(np.mean(returns))) if env_id else None
    return {
        "returns": returns, "lengths": lengths, "successes": successes,
        "mean_return": float(np.mean(returns)), "std_return": float(np.std(returns)),
        "mean_length": float(np.mean(lengths)), "success_rate": float(np.mean(successes)),
        "score": float("nan") if score is None else float(score),
    }  # fmt: skip


def episode_rows(result: dict[str, Any], timesteps: float) -> list[dict[str, float]]:
    """:func:`evaluate`'s episodes as rows of eval_episodes.csv (``EPISODE_COLUMNS``)."""
    return [
        {"timesteps": float(timesteps), "episode": i, "return": r, "length": n, "success": ok}
        for i, (r, n, ok) in enumerate(zip(result["returns"], result["lengths"], result["successes"]))
    ]


def evaluate_saved(
    path: Path, episodes: int, seed: int = FRESH_SEED, device: str = "cpu", csv: Path | None = None
) -> tuple[dict[str, Any], BaseAlgorithm]:
    """``(result, model)``: a run's saved ``model.zip`` (rebuilt from its folder, on an env built like its
    evaluation env) played on ``episodes`` episodes from ``seed``, one row per episode into ``csv`` when given:
    what ``m2r eval`` and ``m2r finetune --final-episodes`` do."""
    from m2r.rl.loading import load_run_model

    model, env = load_run_model(path, seed, device)
    try:
        result = evaluate(model, env, episodes, seed, model.m2r_run["env"])
    finally:
        env.close()
    if csv is not None:
        write_eval_csv(csv, episode_rows(result, model.num_timesteps), EPISODE_COLUMNS)
    return result, model


def save_checkpoint(model: BaseAlgorithm, run_dir: Path, replay_buffer: bool) -> None:
    """Model (and replay buffer) through temporary files and renames: never a half-written checkpoint.

    ``model.zip`` is SB3's zip plus m2r's ``m2r.json``; the replay buffer is ``replay_buffer.npz``
    (arrays only); ``resume_state.npz`` the generators, observation and env episodes that a resume needs to
    continue step for step; all are loaded without unpickling (:mod:`m2r.rl.sb3_zip`, :mod:`m2r.rl.replay`,
    :mod:`m2r.rl.resume_state`). ``model.zip`` is renamed into place last.
    """
    from m2r.rl.replay import save_replay_buffer
    from m2r.rl.resume_state import save_resume_state

    tmp = run_dir / ".model.tmp.zip"
    model.save(tmp)
    save_normalization(model.get_env(), run_dir / NORMALIZE_FILE)
    if replay_buffer and getattr(model, "replay_buffer", None) is not None:
        save_replay_buffer(model.replay_buffer, run_dir / BUFFER_FILE, model.num_timesteps)
    save_resume_state(model, run_dir / RESUME_FILE)
    os.replace(tmp, run_dir / MODEL_FILE)


class RunLogger(BaseCallback):
    """Evaluates every ``eval_freq`` env steps (and at the start and the end), checkpoints every
    ``save_freq`` env steps, and keeps ``eval.csv`` and ``status.json`` of the run folder current.

    A checkpoint due at a step is written when the next rollout starts: after SB3 has stored that
    step's transition and taken its updates (SAC), or finished the rollout's update (PPO), so that
    the step count, the replay buffer and the update count of a checkpoint agree. ``resume``: the
    checkpoint's :mod:`~m2r.rl.resume_state`, put back at the training start (after SB3 has reset the
    envs), so that the resumed run continues as the uninterrupted one would have."""

    def __init__(self, eval_env: VecEnv, run_dir: Path, total_steps: int, eval_freq: int, episodes: int,
                 eval_seed: int, save_freq: int, save_replay_buffer: bool, progress: Any = None,
                 env_id: str | None = None, stop_at_score: float | None = None,
                 final_episodes: int = 0, resume: Any = None) -> None:  # fmt: skip
        super().__init__()
        self.resume = resume
        self.env_id, self.stop_at_score, self.reached = env_id, stop_at_score, False
        self.final_episodes = int(final_episodes)
        self.eval_env, self.run_dir, self.total_steps = eval_env, Path(run_dir), int(total_steps)
        self.eval_freq, self.episodes, self.eval_seed = int(eval_freq), int(episodes), int(eval_seed)
        self.save_freq, self.save_replay_buffer, self.progress = int(save_freq), bool(save_replay_buffer), progress
        self.rows = read_eval_csv(self.run_dir / EVAL_FILE)
        self.episode_rows = read_eval_csv(self.run_dir / EPISODES_FILE)
        last_clock = self.rows[-1].get("wall_clock", float("nan")) if self.rows else 0.0
        self._clock_offset = last_clock if np.isfinite(last_clock) else 0.0  # a resume continues the clock
        self._started = time.perf_counter()

    def _evaluate(self) -> None:
        clock = self._clock_offset + time.perf_counter() - self._started
        sync_normalization(self.model.get_env(), self.eval_env)
        result = evaluate(self.model, self.eval_env, self.episodes, self.eval_seed, self.env_id)
        row = {"timesteps": float(self.num_timesteps), **{c: result[c] for c in RESULT_COLUMNS}}
        row["wall_clock"] = clock
        if self.stop_at_score is not None and row["score"] >= self.stop_at_score:
            self.reached = True
        self.rows.append(row)
        self.episode_rows += episode_rows(result, row["timesteps"])
        write_eval_csv(self.run_dir / EPISODES_FILE, self.episode_rows, EPISODE_COLUMNS)
        write_eval_csv(self.run_dir / EVAL_FILE, self.rows)
        for key in RESULT_COLUMNS:
            self.logger.record(f"eval/{key}", row[key])
        if self.progress is not None:
            self.progress.set_postfix(eval_return=f"{row['mean_return']:.1f}", score=format_score(row["score"]))

    def _checkpoint(self, state: str) -> None:
        save_checkpoint(self.model, self.run_dir, self.save_replay_buffer)
        write_status(self.run_dir, state, self.num_timesteps, self.total_steps)

    def _on_training_start(self) -> None:
        if self.resume is not None:
            from m2r.rl.resume_state import restore_resume_state

            restore_resume_state(self.model, self.resume, str(self.run_dir / RESUME_FILE))
            self.resume = None
        self._next_eval = (self.num_timesteps // self.eval_freq + 1) * self.eval_freq
        self._next_save = (self.num_timesteps // self.save_freq + 1) * self.save_freq
        self._save_due = False
        if not self.rows:
            self._evaluate()
        write_status(self.run_dir, RUNNING, self.num_timesteps, self.total_steps)

    def _on_step(self) -> bool:
        if self.progress is not None:
            self.progress.update(min(self.num_timesteps, self.total_steps) - self.progress.n)
        # the last evaluation waits for finish(): the model still takes its final update after this step
        if self._next_eval <= self.num_timesteps < self.total_steps:
            self._evaluate()
            self._next_eval += self.eval_freq
        if self.num_timesteps >= self._next_save:
            self._save_due = True  # written at the next rollout start (see the class docstring)
            self._next_save += self.save_freq
        return not self.reached  # --stop-at-score: training ends at the evaluation that reached it

    def _on_rollout_start(self) -> None:
        if getattr(self, "_save_due", False):
            self._checkpoint(RUNNING)
            self._save_due = False

    def finish(self) -> None:
        """Final evaluation (unless one was just made), checkpoint and the evaluation on fresh episodes (with
        ``final_episodes``); marks the run done. Killed before that, a resume does what is left."""
        self.num_timesteps = self.model.num_timesteps  # also when nothing was left to learn (no step ran)
        if not self.rows or self.rows[-1]["timesteps"] < self.num_timesteps:
            self._evaluate()
        save_checkpoint(self.model, self.run_dir, self.save_replay_buffer)
        if self.final_episodes:
            path = self.run_dir / fresh_episodes_file(self.final_episodes)
            evaluate_saved(self.run_dir / MODEL_FILE, self.final_episodes, device=str(self.model.device), csv=path)
        write_status(self.run_dir, DONE, self.num_timesteps, self.total_steps)
