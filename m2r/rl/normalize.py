"""How training sees rewards and observations: potential-based shaping, a reward scale, ``VecNormalize``.

``ShapeReward`` turns a dense reward that is minus a cost of the state reached, ``r_t = -c(s_{t+1})``
(all of m2r's tasks), into potential-based shaping with ``Φ(s) = -c(s) / (1 - γ)``:
``r'_t = r_t + γ Φ(s_{t+1}) - Φ(s_t) = (r_t - r_{t-1}) / (1 - γ)``, and ``r_t - Φ(s_t)`` on termination
(Φ of a terminal state is 0). Shaping of this form keeps the optimal policies (Ng, Harada and Russell,
1999), but removes the state-dependent part of the reward that the value function otherwise has to
fit to a precision far below an action's effect. The first step of an episode has no ``r_{t-1}`` and
is given 0. On a task with a sequence of goals (ObjectPush) the cost is measured against the current goal, so
the step that reaches one jumps to the next goal's cost and the shaping turns that jump into a reward of
-jump / (1 - γ) in one step (from −40 to +11 per goal in an expert's episode with the ObjectPush preset, against
about +1 per ordinary step); ``per_goal`` (``--shape-per-goal``) measures each step's progress against the goal
that was current before it (the env's ``info["reward_previous_goal"]``): reaching a goal is then shaped as the
progress made towards it. ``ScaleReward`` multiplies rewards by a constant. ``VecNormalize`` normalises the
non-image keys (``state``, cached ``features``) with running statistics and divides rewards by the
running std of the discounted return. All of them act on training only: evaluation sees the task's
own rewards, and its observations are normalised with the training statistics (copied before every
evaluation).

The statistics are saved beside the model as ``vecnormalize.json`` — plain numbers, never a pickle
(SB3's own ``VecNormalize.save`` pickles the whole wrapper) — and loaded wherever the model is:
``--resume``, ``m2r eval``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper, VecNormalize

from m2r.atomic import atomic_write_text
from m2r.run_folder import NORMALIZE_FILE


class ScaleReward(VecEnvWrapper):
    """Multiply every reward by ``scale`` (inside the monitor's view: episode returns stay raw)."""

    def __init__(self, venv: VecEnv, scale: float) -> None:
        super().__init__(venv)
        self.scale = float(scale)

    def reset(self) -> Any:
        return self.venv.reset()

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        return obs, rewards * self.scale, dones, infos


class ShapeReward(VecEnvWrapper):
    """Potential-based shaping of a cost-like dense reward (see the module docstring)."""

    def __init__(self, venv: VecEnv, gamma: float, per_goal: bool = False) -> None:
        super().__init__(venv)
        if not 0.0 <= gamma < 1.0:
            raise ValueError(f"reward shaping needs a discount gamma in [0, 1), got {gamma}")
        self.gamma = float(gamma)
        self.per_goal = bool(per_goal)
        self.previous = np.full(venv.num_envs, np.nan)

    def reset(self) -> Any:
        self.previous[:] = np.nan
        return self.venv.reset()

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        rewards = np.asarray(rewards, dtype=np.float64)
        reached = rewards  # the reward of the state reached, against the goal the previous one was measured against
        if self.per_goal:
            reached = np.array([i.get("reward_previous_goal", r) for r, i in zip(rewards, infos)], dtype=np.float64)
        previous = np.where(np.isnan(self.previous), reached, self.previous)
        terminal = np.array([d and not i.get("TimeLimit.truncated", False) for d, i in zip(dones, infos)])
        shaped = np.where(terminal, reached - previous / (1 - self.gamma), (reached - previous) / (1 - self.gamma))
        self.previous = np.where(dones, np.nan, rewards)
        return obs, shaped.astype(np.float32), dones, infos


def _options(cfg: Any) -> dict[str, Any]:
    """The run's options: a config dict, or :class:`~m2r.rl.settings.FinetuneSettings`."""
    return cfg if isinstance(cfg, dict) else cfg.config()


def uses_normalization(cfg: Any) -> bool:
    cfg = _options(cfg)
    return bool(cfg.get("normalize_obs")) or bool(cfg.get("normalize_reward"))


def vector_keys(venv: VecEnv) -> list[str]:
    """The Dict keys that are not images: the ones observation normalisation applies to."""
    from m2r.rl.extractor import image_keys

    space = venv.observation_space
    images = set(image_keys(space))
    return [k for k in space.spaces if k not in images]


def wrap_normalization(venv: VecEnv, cfg: Any, training: bool) -> VecEnv:
    """``venv`` with the run's reward shaping and scale (training only) and ``VecNormalize`` (when configured);
    ``cfg``: the run's settings or config."""
    cfg = _options(cfg)
    if training and cfg.get("shape_reward"):
        venv = ShapeReward(venv, float(cfg.get("gamma") or 0.99), per_goal=bool(cfg.get("shape_per_goal")))
    scale = float(cfg.get("reward_scale") or 1.0)
    if training and scale != 1.0:
        venv = ScaleReward(venv, scale)
    keys = vector_keys(venv) if cfg.get("normalize_obs") else []
    if not keys and not cfg.get("normalize_reward"):  # e.g. images only: nothing to normalise
        return venv
    return VecNormalize(
        venv,
        training=training,
        norm_obs=bool(keys),
        norm_reward=bool(cfg.get("normalize_reward")) and training,
        norm_obs_keys=keys or None,
        gamma=float(cfg.get("gamma") or 0.99),
    )


def find_normalization(venv: VecEnv) -> VecNormalize | None:
    """The ``VecNormalize`` in a wrapper stack, if any."""
    while isinstance(venv, VecEnvWrapper):
        if isinstance(venv, VecNormalize):
            return venv
        venv = venv.venv
    return None


def _rms_to_dict(rms: RunningMeanStd) -> dict[str, Any]:
    return {"mean": np.asarray(rms.mean).tolist(), "var": np.asarray(rms.var).tolist(), "count": float(rms.count)}


def _rms_from_dict(data: dict[str, Any], key: str, shape: tuple[int, ...]) -> RunningMeanStd:
    rms = RunningMeanStd(shape=shape)
    mean, var = np.asarray(data["mean"], np.float64), np.asarray(data["var"], np.float64)
    if mean.shape != shape or var.shape != shape:
        raise ValueError(f"{key} has shape {mean.shape}, expected {shape} (another env or obs mode?)")
    rms.mean, rms.var, rms.count = mean, var, float(data["count"])
    return rms


def save_normalization(venv: VecEnv, path: str | Path) -> bool:
    """Write the statistics of ``venv``'s ``VecNormalize`` as JSON (atomically); False when it has none."""
    norm = find_normalization(venv)
    if norm is None:
        return False
    obs_rms = _obs_rms(norm)
    doc = {
        "format": "m2r-vecnormalize",
        "format_version": 1,
        "norm_obs": bool(norm.norm_obs),
        "norm_reward": bool(norm.norm_reward),
        "norm_obs_keys": list(norm.norm_obs_keys or []),
        "clip_obs": float(norm.clip_obs),
        "clip_reward": float(norm.clip_reward),
        "gamma": float(norm.gamma),
        "epsilon": float(norm.epsilon),
        "obs_rms": {k: _rms_to_dict(v) for k, v in obs_rms.items()},
        "ret_rms": _rms_to_dict(norm.ret_rms),
    }
    atomic_write_text(Path(path), json.dumps(doc) + "\n")
    return True


def load_normalization(venv: VecEnv, path: str | Path) -> None:
    """Load saved statistics into ``venv``'s ``VecNormalize`` (which must exist when the file does)."""
    path = Path(path)
    norm = find_normalization(venv)
    if norm is None:
        raise ValueError(f"{path}: the run saved normalisation statistics but its env has no VecNormalize")
    try:
        doc = json.loads(path.read_text())
        if doc.get("format") != "m2r-vecnormalize":
            raise ValueError(f"format {doc.get('format')!r}, expected 'm2r-vecnormalize'")
        obs_rms = {}
        for key, data in doc["obs_rms"].items():
            if key not in (norm.norm_obs_keys or []):
                raise ValueError(f"statistics for observation key {key!r}, which this env does not normalise")
            obs_rms[key] = _rms_from_dict(data, key, norm.obs_rms[key].mean.shape)
        ret_rms = _rms_from_dict(doc["ret_rms"], "ret_rms", ())
    except (ValueError, KeyError, TypeError, AttributeError) as err:  # JSONDecodeError is a ValueError
        raise ValueError(f"{path}: not a valid {NORMALIZE_FILE}: {err}") from None
    if obs_rms:
        norm.obs_rms = obs_rms
    norm.ret_rms = ret_rms


def sync_normalization(source: VecEnv, target: VecEnv) -> None:
    """Give ``target`` (an evaluation env) the observation statistics of ``source`` (the training env)."""
    src, dst = find_normalization(source), find_normalization(target)
    if src is None or dst is None or not _obs_rms(src):
        return
    dst.obs_rms = {k: v.copy() for k, v in _obs_rms(src).items()}


def _obs_rms(norm: VecNormalize) -> dict[str, RunningMeanStd]:
    """Per-key observation statistics (SB3 makes none without ``norm_obs``)."""
    rms = norm.__dict__.get("obs_rms")
    return rms if isinstance(rms, dict) else {}
