"""Pictures of observations: frames to RGB, evenly spaced picks, and grids of frames.

One grid for every picture m2r draws of episodes (``m2r render``'s contact sheet and GIF, ``m2r eval
--gif``, the notebooks' frame strips): frames are scaled by nearest neighbour (Pillow's) and tiled by
:func:`torchvision.utils.make_grid`. Light to import: Pillow, torch and torchvision load on the first grid.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

IMAGE_KEYS = ("visual", "tactile")  # the image keys of m2r's observations, in the order pictures show them


def to_rgb(image: np.ndarray) -> np.ndarray:
    """An ``(H, W, 1)`` or ``(H, W, 3)`` uint8 frame as ``(H, W, 3)`` RGB (one channel becomes grey)."""
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[-1] not in (1, 3):
        raise ValueError(f"expected an (H, W, 1) or (H, W, 3) image, got shape {image.shape}")
    return np.repeat(image, 3, axis=-1) if image.shape[-1] == 1 else image


def frame_indices(num_frames: int, n: int) -> np.ndarray:
    """``n`` evenly spaced indices from the first frame to the last (all of them when there are fewer)."""
    if num_frames < 1 or n < 1:
        raise ValueError(f"need at least one frame and one pick, got num_frames={num_frames}, n={n}")
    return np.unique(np.linspace(0, num_frames - 1, min(n, num_frames)).round().astype(int))


def image_grid(
    images: Sequence[np.ndarray], ncols: int, size: int, padding: int = 0, pad_value: int = 255
) -> np.ndarray:
    """``images`` (uint8, ``(H, W, 1 | 3)``) scaled to ``size`` x ``size`` and laid out row by row,
    ``ncols`` to a row, ``padding`` pixels of ``pad_value`` around each; an ``(H, W, 3)`` uint8 array."""
    import torch
    from PIL import Image
    from torchvision.utils import make_grid

    tiles = [np.asarray(Image.fromarray(to_rgb(image)).resize((size, size), Image.NEAREST)) for image in images]
    batch = torch.from_numpy(np.stack(tiles)).permute(0, 3, 1, 2).float()
    grid = make_grid(batch, nrow=ncols, padding=padding, pad_value=float(pad_value))
    return grid.round().clamp(0, 255).to(torch.uint8).permute(1, 2, 0).numpy()
