"""The auxiliary state loss of ``m2r pretrain --state-weight``: a linear head reads the state off the features.

A linear map from the online encoder's features (every modality, concatenated as the policy sees them) to the
dataset's ``state``, standardised with the training frames' mean and std, trained by mean squared error beside
L_MM. It asks the features to hold the state *linearly*, what ``m2r probe`` measures. The state is only a
pretraining target: the encoder, and so the policy, still read nothing but the images. Fields that barely move in
the training frames (held axes, solver jitter) are left out of the loss.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from torch import nn

from m2r.probe import moving_columns


def state_stats(states: np.ndarray) -> tuple[list[float], list[float]]:
    """Per-field mean and std of ``(N, D)`` states; a std of 0 marks a field the loss leaves out (one whose std
    is below 1 % of the median field's, as ``m2r probe`` leaves features out)."""
    x = np.asarray(states, dtype=np.float64)
    if x.ndim != 2 or len(x) < 2:
        raise ValueError(f"state_stats: expected (N >= 2, D) states, got shape {x.shape}")
    mean, std = x.mean(0), x.std(0)
    std = np.where(moving_columns(std), std, 0.0)
    return mean.tolist(), std.tolist()


class StateHead(nn.Module):
    """``loss(features, state)``: the mean squared error of a linear prediction of the standardised state."""

    def __init__(self, features_dim: int, mean: Sequence[float], std: Sequence[float]) -> None:
        super().__init__()
        if len(mean) != len(std):
            raise ValueError(f"StateHead: mean has {len(mean)} fields and std {len(std)}")
        std_t = torch.tensor(std, dtype=torch.float32)
        self.register_buffer("mean", torch.tensor(mean, dtype=torch.float32))
        self.register_buffer("scale", torch.where(std_t > 0, std_t, torch.ones_like(std_t)))
        self.register_buffer("mask", (std_t > 0).float())
        if not self.mask.any():
            raise ValueError("StateHead: no state field moves in the training frames")
        self.linear = nn.Linear(features_dim, len(mean))

    def loss(self, features: torch.Tensor, state: torch.Tensor) -> torch.Tensor:
        """Mean over the batch and the moving fields of (prediction − standardised state)²."""
        target = (state.float() - self.mean) / self.scale
        err = (self.linear(features) - target).pow(2) * self.mask
        return err.sum(1).mean() / self.mask.sum()
