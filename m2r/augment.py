"""Batched image augmentation for contrastive pretraining and RAD: random crop and normalisation.

All ops work on whole batches, draw their randomness per sample from an optional
``torch.Generator`` (the same generator and calls give the same result), and never mix modalities:
call them once per modality for independent draws.

The crop follows DrQ / ``torchvision.transforms.RandomCrop(size, padding, padding_mode="edge")``:
the image is (virtually) padded by ``padding`` pixels with its edge values and a random window of
``size`` is cut out. With ``size == H`` and ``padding > 0`` the output keeps the input size (random
shifts of up to ``padding`` pixels), so the encoder sees the same size in pretraining, RL and
deployment; ``padding=0`` with ``size < H`` is RAD's plain random crop.

The default shifts differ per modality (:func:`default_shift`): a camera image tolerates a shift of
1/16 of its size, but a tactile pixel is about the size of what the tactile image must tell apart
(EdgeFollow's edge offset has a std of one 64-px tactile pixel), so the tactile shift is 1/64.
"""

from __future__ import annotations

from collections.abc import Mapping

import torch

SHIFT_FRACTION: dict[str, float] = {"visual": 1 / 16, "tactile": 1 / 64}


def default_shift(modality: str, image_size: int) -> int:
    """The default random shift (pixels, at least 1) of one modality's ``image_size`` images."""
    if modality not in SHIFT_FRACTION:
        raise ValueError(f"no default shift for modality {modality!r}; known: {sorted(SHIFT_FRACTION)}")
    return max(1, round(image_size * SHIFT_FRACTION[modality]))


def modality_shifts(image_sizes: Mapping[str, int], **given: int | None) -> dict[str, int]:
    """The shift of each modality in ``image_sizes``: ``given[modality]`` if set, else :func:`default_shift`."""
    return {m: default_shift(m, size) if given.get(m) is None else int(given[m]) for m, size in image_sizes.items()}


def padding_per_key(padding: int | Mapping[str, int], keys: tuple[str, ...]) -> dict[str, int]:
    """One shift for every key, or one per key (keys the mapping does not name get 0)."""
    return {k: int(padding.get(k, 0) if isinstance(padding, Mapping) else padding) for k in keys}


def _offsets(n: int, high: int, generator: torch.Generator | None) -> torch.Tensor:
    if high < 0:
        raise ValueError("crop window is larger than the padded image")
    return torch.randint(0, high + 1, (n,), generator=generator)


def random_crop(
    x: torch.Tensor,
    size: int | None = None,
    padding: int = 0,
    generator: torch.Generator | None = None,
    channels_last: bool = False,
) -> torch.Tensor:
    """Random ``size × size`` window per sample of a batch ``(B, C, H, W)`` (or ``(B, H, W, C)``).

    ``size`` defaults to the input height. Edge padding is done by clamping indices, so no padded
    copy is made; the dtype (uint8 or float) and layout are kept. Offsets are drawn on the CPU from
    ``generator`` and the gather runs on the input's device.
    """
    if x.dim() != 4:
        raise ValueError(f"random_crop expects a batch of images (4 dims), got shape {tuple(x.shape)}")
    b = x.shape[0]
    h, w = (x.shape[1], x.shape[2]) if channels_last else (x.shape[2], x.shape[3])
    size = h if size is None else size
    top = _offsets(b, h + 2 * padding - size, generator) - padding
    left = _offsets(b, w + 2 * padding - size, generator) - padding
    return _gather(x, top, left, size, channels_last)


def center_crop(x: torch.Tensor, size: int | None = None, channels_last: bool = False) -> torch.Tensor:
    """The deterministic counterpart of :func:`random_crop` (the centre window; identity at full size)."""
    h, w = (x.shape[1], x.shape[2]) if channels_last else (x.shape[2], x.shape[3])
    size = h if size is None else size
    if size == h == w:
        return x
    b = x.shape[0]
    top = torch.full((b,), (h - size) // 2)
    left = torch.full((b,), (w - size) // 2)
    return _gather(x, top, left, size, channels_last)


def _gather(x: torch.Tensor, top: torch.Tensor, left: torch.Tensor, size: int, channels_last: bool) -> torch.Tensor:
    h, w = (x.shape[1], x.shape[2]) if channels_last else (x.shape[2], x.shape[3])
    ar = torch.arange(size)
    rows = (top[:, None] + ar).clamp_(0, h - 1).to(x.device)  # (B, size)
    cols = (left[:, None] + ar).clamp_(0, w - 1).to(x.device)
    bidx = torch.arange(x.shape[0], device=x.device)[:, None, None]
    if channels_last:
        return x[bidx, rows[:, :, None], cols[:, None, :]]  # (B, size, size, C)
    # Advanced indices around a slice put the indexed dims first: (B, size, size, C) -> (B, C, size, size).
    return x[bidx, :, rows[:, :, None], cols[:, None, :]].permute(0, 3, 1, 2)


def normalize(x: torch.Tensor, mean: torch.Tensor | float, std: torch.Tensor | float) -> torch.Tensor:
    """``(x - mean) / std`` with per-channel statistics broadcast over ``(B, C, H, W)``."""
    return (x - mean) / std


class RandomCrop:
    """A per-modality random crop of observation dicts: uint8 HWC in, float CHW in [0, 1] out.

    ``__call__(batch, generator)`` crops every key in ``keys`` independently (per sample and per
    modality) and leaves other keys out. Normalisation is not applied here: each encoder normalises
    its own input, so augmented and raw observations meet the same statistics.
    """

    def __init__(self, keys: tuple[str, ...], padding: int | Mapping[str, int] = 4, size: int | None = None) -> None:
        """``padding``: one shift for every key, or one per key (keys it does not name get 0)."""
        self.keys, self.size = tuple(keys), size
        self.padding = padding_per_key(padding, self.keys)

    def __call__(
        self, batch: Mapping[str, torch.Tensor], generator: torch.Generator | None = None
    ) -> dict[str, torch.Tensor]:
        return {k: self._view(batch[k], generator, self.padding[k]) for k in self.keys}

    def center(self, batch: Mapping[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        """The unaugmented view (centre crop) in the same output convention."""
        return {k: self._view(batch[k], None, None) for k in self.keys}

    def _view(self, x: torch.Tensor, generator: torch.Generator | None, padding: int | None) -> torch.Tensor:
        last = x.dtype == torch.uint8  # uint8 comes channel-last (env / dataset layout)
        if padding is not None:  # a random view
            x = random_crop(x, self.size, padding, generator, channels_last=last)
        else:
            x = center_crop(x, self.size, channels_last=last)
        return x.permute(0, 3, 1, 2).float().div_(255.0) if last else x
