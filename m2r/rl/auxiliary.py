"""What RAD and M2CURL add to an SB3 update: batched image augmentation and the online L_MM term."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import torch

from m2r.augment import random_crop
from m2r.nn.m2curl import M2CURL

# The M2CURL settings an algorithm takes (``contrastive`` kwargs); anything else is an error.
CONTRASTIVE_DEFAULTS: dict[str, float] = {
    "beta": 0.1, "temperature": 0.1, "momentum": 0.99, "lambda_vv": 1.0, "lambda_tt": 1.0,
    "lambda_vt": 1.0, "lambda_tv": 1.0, "proj_dim": 128, "hidden_dim": 2048,
}  # fmt: skip


class ImageShift:
    """Random shifts (edge-padded crops at full size) of the image keys of an SB3 observation batch.

    Each sample and each key gets its own draw, from a seeded generator; stacked frames of one sample
    move together (they are channels). Works on uint8 (replay buffer) and float (rollout buffer) CHW.
    """

    def __init__(self, keys: tuple[str, ...], padding: int = 4, seed: int = 0) -> None:
        self.keys, self.padding = tuple(keys), int(padding)
        self.generator = torch.Generator().manual_seed(int(seed))

    def __call__(self, obs: Mapping[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        return {k: random_crop(v, None, self.padding, self.generator) if k in self.keys else v for k, v in obs.items()}


def contrastive_settings(settings: Mapping[str, Any] | None) -> dict[str, float]:
    """The full M2CURL settings from partial ones (unknown keys raise)."""
    settings = dict(settings or {})
    unknown = sorted(set(settings) - set(CONTRASTIVE_DEFAULTS))
    if unknown:
        raise ValueError(f"unknown M2CURL setting(s) {unknown}; known: {sorted(CONTRASTIVE_DEFAULTS)}")
    return {**CONTRASTIVE_DEFAULTS, **settings}


def build_m2curl(encoder: torch.nn.Module, settings: Mapping[str, float], device: torch.device) -> M2CURL:
    """An :class:`M2CURL` whose online encoder *is* ``encoder`` (the policy's), with its own heads."""
    kw = {k: v for k, v in settings.items() if k != "beta"}
    kw["proj_dim"], kw["hidden_dim"] = int(kw["proj_dim"]), int(kw["hidden_dim"])
    return M2CURL(encoder, **kw).to(device)


def as_unit_float(obs: Mapping[str, torch.Tensor], keys: tuple[str, ...]) -> dict[str, torch.Tensor]:
    """Image keys as float CHW in [0, 1] (buffers hold raw 0-255 values)."""
    return {k: obs[k].float() / 255.0 for k in keys}


def contrastive_loss(
    m2curl: M2CURL,
    view1: Mapping[str, torch.Tensor] | None,
    view2: Mapping[str, torch.Tensor],
    keys: tuple[str, ...],
    online_features: Mapping[str, torch.Tensor] | None = None,
) -> dict[str, torch.Tensor]:
    """L_MM and its terms for two augmented views of one batch (view 1 online, view 2 momentum).

    ``online_features``: the online encoder's output on view 1 when the RL loss has computed it
    already (it is then shared, gradients and all, instead of encoding view 1 twice).
    """
    first = None if view1 is None else as_unit_float(view1, keys)
    return m2curl.loss(first, as_unit_float(view2, keys), online_features)
