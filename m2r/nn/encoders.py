"""Image encoders per modality and the multimodal encoder the RL stage uses as its features.

Input convention (:func:`to_float_chw`): ``uint8`` images are channel-last ``(..., H, W, C)`` as the
env gives them, scaled by 1/255; floating images are channel-first ``(..., C, H, W)`` in [0, 1], as
SB3 hands them to a features extractor after ``VecTransposeImage``. Either may be unbatched (3-d) or
batched (4-d), a tensor or a numpy array. Frame stacks are plain channels (``C * k``).

Each :class:`ImageEncoder` owns its normalisation (per-channel mean and std, as buffers), so features
are the same whether the input came from an augmentation, a replay buffer or the env.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import torch
from torch import nn

from m2r.augment import normalize
from m2r.choices import ARCHITECTURES


def to_float_chw(x: torch.Tensor | np.ndarray, in_channels: int) -> torch.Tensor:
    """An image batch as float ``(B, C, H, W)`` in [0, 1] (see the module docstring for the rules)."""
    x = torch.as_tensor(x)
    if x.dim() == 3:
        x = x.unsqueeze(0)
    if x.dim() != 4:
        raise ValueError(f"expected an image of 3 or 4 dims, got shape {tuple(x.shape)}")
    if x.dtype == torch.uint8:
        if x.shape[-1] == in_channels:
            x = x.permute(0, 3, 1, 2)
        elif x.shape[1] != in_channels:
            raise ValueError(f"uint8 image of shape {tuple(x.shape)} has no axis of {in_channels} channels")
        return x.float().div_(255.0)
    if not x.is_floating_point():
        raise TypeError(f"images must be uint8 (HWC) or floating (CHW in [0, 1]), got {x.dtype}")
    if x.shape[1] != in_channels:
        if x.shape[-1] == in_channels:
            raise ValueError(
                f"float image of shape {tuple(x.shape)} looks channel-last; float images must be "
                f"channel-first (B, C, H, W) in [0, 1] (uint8 images may be channel-last)"
            )
        raise ValueError(f"float image of shape {tuple(x.shape)} does not have {in_channels} channels")
    return x


# (out channels, kernel, stride) of each convolution of an architecture's trunk (each followed by a ReLU)
CONVOLUTIONS: dict[str, tuple[tuple[int, int, int], ...]] = {
    "nature": ((32, 8, 4), (64, 4, 2), (64, 3, 1)),  # Mnih et al. 2015, SB3 NatureCNN (Tactile Gym 2 / M2CURL setup)
    "curl": ((32, 3, 2), (32, 3, 1), (32, 3, 1), (32, 3, 1)),  # CURL / SAC-AE / DrQ
}


def _convolutions(architecture: str) -> tuple[tuple[int, int, int], ...]:
    if architecture not in CONVOLUTIONS:
        raise ValueError(f"unknown architecture {architecture!r}; expected one of {ARCHITECTURES}")
    return CONVOLUTIONS[architecture]


def _conv_trunk(architecture: str, in_channels: int) -> nn.Sequential:
    layers: list[nn.Module] = []
    for out_channels, kernel, stride in _convolutions(architecture):
        layers += [nn.Conv2d(in_channels, out_channels, kernel, stride=stride), nn.ReLU()]
        in_channels = out_channels
    return nn.Sequential(*layers, nn.Flatten())


def min_image_size(architecture: str) -> int:
    """The smallest square image the ``architecture``'s convolutions leave at least one pixel of (nature: 36).
    Read from :data:`CONVOLUTIONS`, so that checking a size builds no layer and draws no random number."""
    size = 1
    for _, kernel, stride in reversed(_convolutions(architecture)):  # the input that gives ``size`` out of each layer
        size = (size - 1) * stride + kernel
    return size


def check_image_size(image_size: int, architecture: str, flag: str = "--image-size") -> None:
    """An :class:`~m2r.errors.InputError` naming ``flag`` when the images are too small for the encoder."""
    from m2r.errors import InputError

    smallest = min_image_size(architecture)
    if image_size < smallest:
        others = [a for a in ARCHITECTURES if a != architecture and min_image_size(a) <= image_size]
        alt = f", or --architecture {others[0]}" if others else ""
        raise InputError(
            f"{flag} {image_size}: images of {image_size}x{image_size} are too small for the {architecture!r} encoder "
            f"(its convolutions leave nothing of them); expected {flag} {smallest} or more{alt}"
        )


class ImageEncoder(nn.Module):
    """Conv trunk + linear projection to ``features_dim`` for one image modality.

    ``nature``: Linear → ReLU (SB3's NatureCNN). ``curl``: Linear → LayerNorm → tanh (CURL/DrQ).
    The input is float ``(B, C, H, W)`` in [0, 1]; it is normalised with the stored mean and std.
    """

    def __init__(
        self,
        in_channels: int,
        image_size: int,
        features_dim: int = 512,
        architecture: str = "nature",
        mean: Sequence[float] | None = None,
        std: Sequence[float] | None = None,
    ) -> None:
        super().__init__()
        self.in_channels, self.image_size, self.features_dim = in_channels, image_size, features_dim
        self.architecture = architecture
        mean = [0.0] * in_channels if mean is None else [float(m) for m in mean]
        std = [1.0] * in_channels if std is None else [float(s) for s in std]
        if len(mean) != in_channels or len(std) != in_channels:
            raise ValueError(f"mean/std need {in_channels} values, got {len(mean)}/{len(std)}")
        self.register_buffer("mean", torch.tensor(mean).view(1, -1, 1, 1))
        self.register_buffer("std", torch.tensor(std).view(1, -1, 1, 1))
        self.trunk = _conv_trunk(architecture, in_channels)
        check_image_size(image_size, architecture, "image_size")
        with torch.no_grad():
            n_flat = self.trunk(torch.zeros(1, in_channels, image_size, image_size)).shape[1]
        if architecture == "nature":
            self.project = nn.Sequential(nn.Linear(n_flat, features_dim), nn.ReLU())
        else:
            self.project = nn.Sequential(nn.Linear(n_flat, features_dim), nn.LayerNorm(features_dim), nn.Tanh())

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = normalize(x, self.mean, self.std)
        return self.project(self.trunk(x))

    def config(self) -> dict[str, Any]:
        """Primitive description from which :meth:`from_config` rebuilds this encoder (weights aside)."""
        return {
            "in_channels": self.in_channels,
            "image_size": self.image_size,
            "features_dim": self.features_dim,
            "architecture": self.architecture,
            "mean": self.mean.flatten().tolist(),
            "std": self.std.flatten().tolist(),
        }

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> ImageEncoder:
        return cls(**config)


class StateReadout(nn.Module):
    """A linear estimate of named state fields (standardised) from the image features.

    ``m2r pretrain --state-weight W --state-readout`` trains it as the state loss's head; the encoder then
    appends its estimate to the features, so a policy sees the state as read off its own images.
    """

    def __init__(self, in_features: int, fields: Sequence[str]) -> None:
        super().__init__()
        if not fields:
            raise ValueError("a StateReadout needs at least one state field")
        self.fields: tuple[str, ...] = tuple(str(f) for f in fields)
        self.linear = nn.Linear(in_features, len(self.fields))

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        return self.linear(features)


class MultimodalEncoder(nn.Module):
    """One :class:`ImageEncoder` per image modality; features are concatenated in modality order.

    ``forward(obs)`` takes a mapping with (at least) the modality keys (other keys, e.g. ``state``,
    are ignored) and returns ``(B, features_dim)``, or ``(features_dim,)`` for an unbatched obs. With
    ``state_fields``, a :class:`StateReadout` of those fields follows the image features (its estimate is
    the last ``len(state_fields)`` of them).
    """

    def __init__(self, encoders: Mapping[str, ImageEncoder], state_fields: Sequence[str] | None = None) -> None:
        super().__init__()
        if not encoders:
            raise ValueError("a MultimodalEncoder needs at least one modality")
        self.encoders = nn.ModuleDict(dict(encoders))
        self.modalities: tuple[str, ...] = tuple(encoders)
        width = sum(e.features_dim for e in self.encoders.values())
        self.state_readout = StateReadout(width, state_fields) if state_fields is not None else None
        self.features_dim = width + (len(self.state_readout.fields) if self.state_readout else 0)

    @classmethod
    def build(
        cls,
        modalities: Mapping[str, Mapping[str, Any]],
        features_dim: int = 512,
        architecture: str = "nature",
    ) -> MultimodalEncoder:
        """Build from ``{modality: {"in_channels", "image_size", optional "mean", "std", ...}}``.

        ``features_dim`` and ``architecture`` are defaults that a modality's own entry overrides.
        """
        encoders = {}
        for name, spec in modalities.items():
            kw = {"features_dim": features_dim, "architecture": architecture, **spec}
            encoders[name] = ImageEncoder(**kw)
        return cls(encoders)

    def encode(self, name: str, x: torch.Tensor | np.ndarray) -> torch.Tensor:
        """Features of one modality from an image in either input convention."""
        enc = self.encoders[name]
        x = to_float_chw(x, enc.in_channels).to(device=enc.mean.device, dtype=enc.mean.dtype)
        return enc(x)

    def forward(self, obs: Mapping[str, Any]) -> torch.Tensor:
        missing = [m for m in self.modalities if m not in obs]
        if missing:
            raise KeyError(f"observation lacks modality {missing}; it has {sorted(obs)}")
        unbatched = np.ndim(obs[self.modalities[0]]) == 3
        feats = torch.cat([self.encode(m, obs[m]) for m in self.modalities], dim=-1)
        if self.state_readout is not None:
            feats = torch.cat([feats, self.state_readout(feats)], dim=-1)
        return feats[0] if unbatched else feats

    def with_state_readout(self, fields: Sequence[str], weight: torch.Tensor, bias: torch.Tensor) -> MultimodalEncoder:
        """A copy of this encoder (its image encoders' weights) followed by a :class:`StateReadout` of ``fields``
        with the given ``(len(fields), width)`` weight and ``(len(fields),)`` bias."""
        config = {**self.config(), "state_readout": {"fields": list(fields)}}
        encoder = MultimodalEncoder.from_config(config).to(device=weight.device)
        encoder.encoders.load_state_dict(self.encoders.state_dict())
        with torch.no_grad():
            encoder.state_readout.linear.weight.copy_(weight)
            encoder.state_readout.linear.bias.copy_(bias)
        return encoder

    def config(self) -> dict[str, Any]:
        """Primitive config: ``{"modalities": {name: ImageEncoder.config()}}`` (ordered), and
        ``"state_readout": {"fields": [...]}`` when the encoder has one."""
        config: dict[str, Any] = {"modalities": {name: enc.config() for name, enc in self.encoders.items()}}
        if self.state_readout is not None:
            config["state_readout"] = {"fields": list(self.state_readout.fields)}
        return config

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> MultimodalEncoder:
        readout = config.get("state_readout")
        fields = readout["fields"] if readout is not None else None
        return cls({name: ImageEncoder.from_config(c) for name, c in config["modalities"].items()}, fields)
