"""The settings of one RL run (``m2r finetune``), with the library's defaults; light to import.

``m2r finetune``'s flags take their defaults from :class:`FinetuneSettings`, a run's ``config.yaml``
is :meth:`FinetuneSettings.config`, and :func:`m2r.rl.train.finetune` takes the same options as
keyword arguments. SB3 arguments left ``None`` take SB3's defaults.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from m2r.rl.algorithms import algorithm
from m2r.settings import M2CURLSettings, as_text, settings_from

_M2CURL = M2CURLSettings()


@dataclass
class FinetuneSettings:
    """Everything ``m2r finetune`` takes (see its ``--help``); ``env`` and ``algo`` are required."""

    env: str
    algo: str
    # run
    mode: str | None = None  # None: the algorithm's default (joint for M2CURL, finetune with an encoder, scratch)
    encoder: str | None = None
    obs_mode: str = "visuotactile"
    cache_features: bool = True
    image_size: int = 64
    env_kwargs: dict[str, Any] | None = None
    steps: int = 100_000
    seed: int = 0
    n_envs: int = 1
    subproc: bool = True
    frame_stack: int = 1
    feature_stack: int = 1  # frozen, cached features: the policy sees the k most recent feature vectors
    eval_freq: int = 10_000
    stop_at_score: float | None = None
    eval_episodes: int = 10
    save_freq: int | None = None
    save_replay_buffer: bool = True
    runs_dir: str = "data/runs"
    variant: str | None = None
    out: str | None = None
    resume: bool = False
    overwrite: bool = False
    device: str = "auto"
    threads: int | None = None
    # networks
    features_dim: int = 512
    architecture: str = "nature"
    net_arch: list[int] = field(default_factory=lambda: [256, 256])
    # SB3 (None: SB3's default)
    learning_rate: float | None = None
    lr_schedule: str = "constant"  # or "linear": from the learning rate down to 0 at `steps`
    batch_size: int | None = None
    gamma: float | None = None
    ent_coef: float | str | None = None
    buffer_size: int = 100_000
    learning_starts: int | None = None
    tau: float | None = None
    train_freq: int | None = None
    gradient_steps: int | None = None
    target_update_interval: int | None = None
    n_steps: int | None = None
    n_epochs: int | None = None
    gae_lambda: float | None = None
    clip_range: float | None = None
    vf_coef: float | None = None
    max_grad_norm: float | None = None
    target_kl: float | None = None
    normalize_obs: bool = False
    normalize_reward: bool = False
    shape_reward: bool = False
    reward_scale: float = 1.0
    # augmentation (RAD, M2CURL): random shifts in pixels; tactile None: image size / 64
    shift_padding: int = 4
    tactile_shift_padding: int | None = None
    # M2CURL (flat, as config.yaml stores them; beta and temperature None: the family's, from the registry)
    beta: float | None = None
    temperature: float | None = None
    momentum: float = _M2CURL.momentum
    lambda_vv: float = _M2CURL.lambdas["vv"]
    lambda_tt: float = _M2CURL.lambdas["tt"]
    lambda_vt: float = _M2CURL.lambdas["vt"]
    lambda_tv: float = _M2CURL.lambdas["tv"]
    proj_dim: int = _M2CURL.proj_dim
    hidden_dim: int = _M2CURL.hidden_dim
    critic_encoder_copy_interval: int = 1000

    def __post_init__(self) -> None:
        as_text(self, "encoder", "runs_dir", "out")

    @classmethod
    def from_config(cls, values: Mapping[str, Any]) -> FinetuneSettings:
        """Settings from options or a saved ``config.yaml`` (older key names accepted; missing: defaults)."""
        return settings_from(cls, values, "finetune")

    def resolved(self) -> FinetuneSettings:
        """A copy with β and τ set (the algorithm family's defaults where unset)."""
        base = algorithm(self.algo).base
        beta = base.beta if self.beta is None else self.beta
        temperature = base.temperature if self.temperature is None else self.temperature
        return dataclasses.replace(self, beta=beta, temperature=temperature)

    def m2curl(self) -> M2CURLSettings:
        """The M2CURL settings of the run (β and τ: the family's defaults where unset)."""
        r = self.resolved()
        return M2CURLSettings.from_flat({k: getattr(r, k) for k in M2CURLSettings().flat()})

    def config(self) -> dict[str, Any]:
        """The options as a plain dict (what ``config.yaml`` holds)."""
        return dataclasses.asdict(self)


def complete_config(values: Mapping[str, Any]) -> dict[str, Any]:
    """A complete run config from partial or older options (a saved ``config.yaml``, a caller's dict)."""
    return FinetuneSettings.from_config(values).config()
