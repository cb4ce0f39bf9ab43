"""The settings of one pretraining run (``m2r pretrain``), with the library's defaults; light to import.

``m2r pretrain``'s flags take their defaults from :class:`PretrainSettings`, its ``config.yaml`` holds
them, and :func:`m2r.pretrain.pretrain` takes the same options as keyword arguments.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from m2r.settings import LAMBDA_KEYS, M2CURLSettings, as_text, settings_from

MODALITIES = ("visual", "tactile")
_M2CURL = M2CURLSettings()


@dataclass
class PretrainSettings:
    """Everything ``m2r pretrain`` takes (see its ``--help``); ``data`` and ``out`` are required."""

    data: str | list[str]  # several: one dataset of them all
    out: str
    # data
    modalities: list[str] = field(default_factory=lambda: list(MODALITIES))
    frame_stack: int = 1
    val_fraction: float = 0.1
    batch_size: int = 128
    val_batch_size: int = 64
    num_workers: int = 0
    cache: bool = False
    # model
    architecture: str = "nature"
    features_dim: int = 512
    proj_dim: int = _M2CURL.proj_dim
    hidden_dim: int = _M2CURL.hidden_dim
    normalize: str = "dataset"  # "dataset" | "none"
    norm_frames: int = 2048
    channels_last: bool = True
    # loss (flat, as config.yaml stores them)
    lambda_vv: float = _M2CURL.lambdas["vv"]
    lambda_tt: float = _M2CURL.lambdas["tt"]
    lambda_vt: float = _M2CURL.lambdas["vt"]
    lambda_tv: float = _M2CURL.lambdas["tv"]
    temperature: float = _M2CURL.temperature
    momentum: float = _M2CURL.momentum
    shift_padding: int | None = None  # None: image size / 16
    tactile_shift_padding: int | None = None  # None: image size / 64
    # optimisation
    lr: float = 1e-3
    weight_decay: float = 0.0
    lr_schedule: str = "constant"
    warmup_steps: int = 0
    seed: int = 0
    threads: int | None = None
    # trainer (lightning.Trainer's)
    max_steps: int = 10_000
    accelerator: str = "auto"
    devices: int | str = "auto"
    strategy: str = "auto"
    precision: str = "32-true"
    num_nodes: int = 1
    accumulate_grad_batches: int = 1
    gradient_clip_val: float | None = None
    log_every_n_steps: int = 50
    val_every: int = 500
    limit_val_batches: int | float = 1.0
    ckpt_every: int = 1000
    progress_bar: bool = True
    resume: str | None = None  # "last": <out>/checkpoints/last.ckpt, or a .ckpt path
    overwrite: bool = False

    def __post_init__(self) -> None:
        if isinstance(self.data, (list, tuple)):  # several datasets (m2r pretrain --data A B); one stays a path
            data = [os.fspath(d) for d in self.data]
            self.data = data[0] if len(data) == 1 else data
        as_text(self, "data", "out", "resume")

    @classmethod
    def from_config(cls, values: Mapping[str, Any]) -> PretrainSettings:
        """Settings from options or a saved ``config.yaml`` (older key names accepted; missing: defaults)."""
        return settings_from(cls, values, "pretrain")

    def m2curl(self) -> M2CURLSettings:
        """The loss's settings."""
        keys = (*LAMBDA_KEYS, "temperature", "momentum", "proj_dim", "hidden_dim")
        return M2CURLSettings.from_flat({k: getattr(self, k) for k in keys})

    def config(self) -> dict[str, Any]:
        """The options as a plain dict (what ``config.yaml`` holds)."""
        return dataclasses.asdict(self)
