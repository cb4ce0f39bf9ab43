"""Frame strips: an episode's visual and tactile frames side by side, one row per modality.

An episode is given either as a dict of stacked frames (``{"visual": (T, H, W, 3), "tactile": (T, H, W, 1)}``,
what :func:`m2r.data.load_episode` returns under ``"observations"``) or as a list of per-step observation
dicts (what :func:`m2r.envs.viz.record_episode` and :func:`m2r.viz.rollout` return). The grid is laid out
by :func:`m2r.images.image_grid` (torchvision's ``make_grid``), as ``m2r render``'s contact sheets are.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from m2r.images import IMAGE_KEYS, frame_indices, image_grid, to_rgb

__all__ = ["IMAGE_KEYS", "Frames", "frame_indices", "frame_strip", "plot_frame_strip", "stack_frames", "to_rgb"]

Frames = Mapping[str, np.ndarray] | Sequence[Mapping[str, np.ndarray]]


def stack_frames(frames: Frames, keys: Sequence[str] | None = None) -> dict[str, np.ndarray]:
    """``{key: (T, H, W, C) array}`` for the image keys present (``keys`` default: visual, tactile)."""
    if isinstance(frames, Mapping):
        available = {k: np.asarray(v) for k, v in frames.items()}
    else:
        if not frames:
            raise ValueError("no frames")
        available = {k: np.stack([np.asarray(f[k]) for f in frames]) for k in frames[0]}
    wanted = [k for k in (keys or IMAGE_KEYS) if k in available]
    if not wanted:
        raise ValueError(f"none of the image keys {list(keys or IMAGE_KEYS)} among {sorted(available)}")
    out = {k: available[k] for k in wanted}
    lengths = {k: len(v) for k, v in out.items()}
    if len(set(lengths.values())) != 1:
        raise ValueError(f"image keys have different frame counts: {lengths}")
    return out


def frame_strip(
    frames: Frames,
    n: int = 8,
    keys: Sequence[str] | None = None,
    size: int | None = None,
    padding: int = 2,
    pad_value: int = 255,
) -> tuple[np.ndarray, np.ndarray]:
    """``n`` evenly spaced frames of an episode as one RGB image, one row per image key.

    Returns ``(image, indices)``: the grid as an ``(H, W, 3)`` uint8 array and the frame index of each
    column. Every frame is scaled (nearest neighbour) to ``size`` x ``size`` pixels, by default the largest
    image side among the keys, so that 128 px visual and 64 px tactile frames line up.
    """
    stacks = stack_frames(frames, keys)
    picks = frame_indices(len(next(iter(stacks.values()))), n)
    side = size or max(max(v.shape[1:3]) for v in stacks.values())
    tiles = [stack[i] for stack in stacks.values() for i in picks]
    return image_grid(tiles, len(picks), side, padding, pad_value), picks


def plot_frame_strip(
    frames: Frames,
    n: int = 8,
    keys: Sequence[str] | None = None,
    size: int | None = None,
    ax: Any = None,
    title: str | None = None,
    label: str = "t",
) -> Any:
    """Draw :func:`frame_strip` on a matplotlib axes (a new figure without ``ax``), columns labelled with
    their frame index (``label=index``) and rows with their image key; returns the axes."""
    import matplotlib.pyplot as plt

    stacks = stack_frames(frames, keys)
    image, picks = frame_strip(stacks, n, keys, size)
    rows, cols = len(stacks), len(picks)
    if ax is None:
        height = 1.4 * rows
        _, ax = plt.subplots(figsize=(height * image.shape[1] / image.shape[0] + 1.0, height + 0.5))
    ax.imshow(image, interpolation="nearest")
    cell_w, cell_h = image.shape[1] / cols, image.shape[0] / rows
    ax.set_xticks([cell_w * (c + 0.5) for c in range(cols)], [f"{label}={i}" for i in picks], fontsize=8)
    ax.set_yticks([cell_h * (r + 0.5) for r in range(rows)], list(stacks), fontsize=9)
    ax.tick_params(length=0)
    for spine in ax.spines.values():
        spine.set_visible(False)
    if title:
        ax.set_title(title, fontsize=10)
    return ax
