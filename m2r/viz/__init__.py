"""Analysis pictures for notebooks: frame strips, feature projections, pretrain curves, policy rollouts.

- :mod:`~m2r.viz.frames`: :func:`frame_strip` / :func:`plot_frame_strip`, an episode's visual and tactile
  frames side by side (torchvision's ``make_grid``).
- :mod:`~m2r.viz.embedding`: :func:`heldout_features` of an encoder, :func:`random_init_like` (the probe's
  baseline), :func:`pca` and :func:`project` (t-SNE / UMAP when their packages are installed).
- :mod:`~m2r.viz.pretrain`: :func:`metric_curves` / :func:`plot_pretrain_curves` of an ``m2r pretrain``
  folder, :func:`plot_probe` (R² per state field of several encoders).
- :mod:`~m2r.viz.policy`: :func:`rollout_run`, one episode of an ``m2r finetune`` run's policy as frames.

Attributes are imported on first use (the pretrain and RL helpers pull in Lightning and SB3).
"""

from __future__ import annotations

import importlib
from typing import Any

_LAZY = {
    "IMAGE_KEYS": "frames",
    "frame_indices": "frames",
    "frame_strip": "frames",
    "plot_frame_strip": "frames",
    "stack_frames": "frames",
    "to_rgb": "frames",
    "Projection": "embedding",
    "heldout_features": "embedding",
    "pca": "embedding",
    "project": "embedding",
    "projection_methods": "embedding",
    "random_init_like": "embedding",
    "standardize": "embedding",
    "metric_curves": "pretrain",
    "plot_pretrain_curves": "pretrain",
    "plot_probe": "pretrain",
    "Rollout": "policy",
    "load_policy": "policy",
    "rollout": "policy",
    "rollout_run": "policy",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(f"m2r.viz.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'm2r.viz' has no attribute {name!r}")
