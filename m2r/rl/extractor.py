"""``M2RExtractor``: m2r's encoders as a Stable-Baselines3 features extractor over Dict observations.

Usable in anyone's SB3 code::

    PPO("MultiInputPolicy", env, policy_kwargs=dict(
        features_extractor_class=M2RExtractor,
        features_extractor_kwargs=dict(encoder="data/pretrain/edge/encoder.pt", freeze=True)))

Image keys go through a :class:`m2r.nn.MultimodalEncoder` (from a checkpoint, or built from the
observation space); other keys are flattened and concatenated after the image features.

Two SB3 traps are handled here: PPO's orthogonal initialisation (``policy.apply(init_weights)``)
would overwrite pretrained weights, so :meth:`apply` restores them afterwards; and SB3 switches all
modules to train mode around updates, so a frozen extractor overrides :meth:`train` to stay in eval
mode. SAC builds one extractor per network (actor, critic, critic target): each loads the checkpoint.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from typing import Any

import gymnasium as gym
import torch
from stable_baselines3.common.preprocessing import is_image_space
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from m2r.checkpoint import CheckpointError, load_encoder
from m2r.nn.encoders import MultimodalEncoder


def image_keys(space: gym.spaces.Dict) -> list[str]:
    """Keys of the Dict space that SB3 treats as images (uint8, 3-D, [0, 255])."""
    return [k for k, s in space.spaces.items() if is_image_space(s, check_channels=False)]


def encoder_spec_from_space(space: gym.spaces.Dict) -> dict[str, dict[str, int]]:
    """``{modality: {"in_channels", "image_size"}}`` of the image keys, channel-first (as SB3 gives them)."""
    spec = {}
    for key in image_keys(space):
        c, h, w = space[key].shape
        if h != w:
            raise ValueError(f"observation '{key}' must be square and channel-first, got shape {space[key].shape}")
        spec[key] = {"in_channels": int(c), "image_size": int(h)}
    return spec


def check_encoder_matches(encoder: MultimodalEncoder, space: gym.spaces.Dict, source: str) -> None:
    """Raise a clear error when a loaded encoder does not fit the observation space."""
    spec = encoder_spec_from_space(space)
    if set(encoder.modalities) != set(spec):
        raise CheckpointError(
            f"{source}: encoder modalities {sorted(encoder.modalities)} do not match the observation's image "
            f"keys {sorted(spec)} (choose --obs-mode to match the checkpoint)"
        )
    for key, want in spec.items():
        enc = encoder.encoders[key]
        got = {"in_channels": enc.in_channels, "image_size": enc.image_size}
        if got != want:
            raise CheckpointError(
                f"{source}: encoder for '{key}' expects {got} but observations have {want} "
                "(image size and frame stack must match the pretraining data)"
            )


class M2RExtractor(BaseFeaturesExtractor):
    """Dict observation → concatenated features (see the module docstring).

    :param encoder: a path to any file :func:`m2r.load_encoder` reads, or ``None`` for a fresh encoder.
    :param encoder_config: the encoder's config (``MultimodalEncoder.config()``), used instead of a path
        when a saved SB3 model is rebuilt; weights then come from the model's own state dict.
    :param freeze: keep the encoder's weights and mode fixed (no gradients, always eval mode).
    :param features_dim: per-modality feature size of a fresh encoder.
    :param architecture: ``nature`` (default) or ``curl`` for a fresh encoder.
    """

    def __init__(
        self,
        observation_space: gym.spaces.Dict,
        encoder: str | os.PathLike | None = None,
        encoder_config: Mapping[str, Any] | None = None,
        freeze: bool = False,
        features_dim: int = 512,
        architecture: str = "nature",
    ) -> None:
        super().__init__(observation_space, features_dim=1)
        self._pretrained: dict[str, torch.Tensor] | None = None
        spec = encoder_spec_from_space(observation_space)
        if encoder is not None:
            net = load_encoder(encoder)
            check_encoder_matches(net, observation_space, str(encoder))
            self._pretrained = {k: v.detach().clone() for k, v in net.state_dict().items()}
        elif encoder_config is not None:
            net = MultimodalEncoder.from_config(encoder_config)
            check_encoder_matches(net, observation_space, "encoder_config")
        elif spec:
            net = MultimodalEncoder.build(spec, features_dim=features_dim, architecture=architecture)
        else:
            net = None
        self.encoder = net
        self.vector_keys = [k for k in observation_space.spaces if k not in spec]
        n_vec = sum(int(torch.tensor(observation_space[k].shape).prod()) for k in self.vector_keys)
        self._features_dim = (net.features_dim if net is not None else 0) + n_vec
        self.freeze = bool(freeze)
        if self.freeze and net is not None:
            net.requires_grad_(False)
            net.eval()

    def encoder_config(self) -> dict[str, Any] | None:
        return None if self.encoder is None else self.encoder.config()

    def forward(self, observations: Mapping[str, torch.Tensor]) -> torch.Tensor:
        parts = []
        if self.encoder is not None:
            if self.freeze:
                with torch.no_grad():
                    parts.append(self.encoder(observations))
            else:
                parts.append(self.encoder(observations))
        parts += [observations[k].flatten(1).float() for k in self.vector_keys]
        return torch.cat(parts, dim=1)

    def split_image_features(self, features: torch.Tensor) -> dict[str, torch.Tensor]:
        """The per-modality parts of this extractor's output (encoder features come first, in order)."""
        out, start = {}, 0
        for name in self.encoder.modalities:
            n = self.encoder.encoders[name].features_dim
            out[name] = features[:, start : start + n]
            start += n
        return out

    def train(self, mode: bool = True) -> M2RExtractor:
        super().train(mode)
        if self.freeze and self.encoder is not None:
            self.encoder.eval()
        return self

    def apply(self, fn: Callable[[nn.Module], None]) -> M2RExtractor:
        """As ``nn.Module.apply``, but pretrained weights survive it (SB3's orthogonal init uses apply)."""
        super().apply(fn)
        if self._pretrained is not None and self.encoder is not None:
            self.encoder.load_state_dict(self._pretrained)
        return self

    def load_pretrained(self, state_dict: Mapping[str, torch.Tensor]) -> None:
        """Load encoder weights (e.g. copy the actor's into the critic)."""
        if self.encoder is not None:
            self.encoder.load_state_dict(state_dict)
