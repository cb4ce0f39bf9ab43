"""Projection heads of the M2CURL loss: 2-layer MLPs on an encoder's features (the paper: hidden 2048)."""

from __future__ import annotations

from torch import nn


class ProjectionHead(nn.Sequential):
    """``Linear(in_dim, hidden_dim) → ReLU → Linear(hidden_dim, out_dim)``."""

    def __init__(self, in_dim: int, hidden_dim: int = 2048, out_dim: int = 128) -> None:
        super().__init__(nn.Linear(in_dim, hidden_dim), nn.ReLU(), nn.Linear(hidden_dim, out_dim))
        self.in_dim, self.hidden_dim, self.out_dim = in_dim, hidden_dim, out_dim
