"""Offline M2CURL pretraining with Lightning (``m2r pretrain``).

:func:`pretrain` runs it from Python (``pretrain(data="data/edge.h5", out="data/pretrain/edge", max_steps=500)``);
attributes are imported on first use, so that :mod:`m2r.pretrain.settings` stays light for the CLI.
"""

from __future__ import annotations

import importlib
from typing import Any

_LAZY = {
    "RolloutDataModule": "m2r.pretrain.datamodule",
    "LastCheckpoint": "m2r.pretrain.module",
    "M2CURLModule": "m2r.pretrain.module",
    "MomentumUpdate": "m2r.pretrain.module",
    "PretrainSettings": "m2r.pretrain.settings",
    "pretrain": "m2r.pretrain.train",
}

__all__ = ["LastCheckpoint", "M2CURLModule", "MomentumUpdate", "PretrainSettings", "RolloutDataModule", "pretrain"]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'm2r.pretrain' has no attribute {name!r}")
