"""Pictures of episodes: visual and tactile streams side by side, as a PNG contact sheet or a GIF."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import gymnasium as gym
import numpy as np
from PIL import Image, ImageDraw

from m2r.images import IMAGE_KEYS, frame_indices, image_grid


def _image_keys(obs: dict[str, np.ndarray]) -> list[str]:
    keys = [k for k in IMAGE_KEYS if k in obs]
    if not keys:
        raise ValueError(f"the observation has no image (keys: {sorted(obs)}); use obs_mode visuotactile")
    return keys


def side_by_side(obs: dict[str, np.ndarray], size: int = 192) -> np.ndarray:
    """One RGB panel per image modality of an observation (tactile in grey), scaled to ``size``."""
    keys = _image_keys(obs)
    return image_grid([obs[k] for k in keys], len(keys), size)


def record_episode(
    env: gym.Env, policy: Callable[[dict, dict], np.ndarray], seed: int, max_steps: int | None = None
) -> tuple[list[dict[str, np.ndarray]], float]:
    """Run one episode; returns its observations (reset first) and its return."""
    obs, info = env.reset(seed=seed)
    frames, total, done, steps = [obs], 0.0, False, 0
    while not done and (max_steps is None or steps < max_steps):
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        frames.append(obs)
        total += reward
        steps += 1
        done = terminated or truncated
    return frames, total


def contact_sheet(frames: Sequence[dict[str, np.ndarray]], n: int = 6, size: int = 192) -> Image.Image:
    """``n`` evenly spaced frames, one row each (visual | tactile), labelled with the step."""
    picks = frame_indices(len(frames), n)
    keys = _image_keys(frames[0])
    sheet = Image.fromarray(image_grid([frames[i][k] for i in picks for k in keys], len(keys), size))
    draw = ImageDraw.Draw(sheet)
    for row, i in enumerate(picks):
        draw.text((6, 4 + row * size), f"step {i}", fill=(255, 255, 255))
    return sheet


def write_gif(frames: Sequence[dict[str, np.ndarray]], path: str | Path, size: int = 192, fps: int = 10) -> None:
    """The frames (visual | tactile each) as an animated GIF, looping."""
    images = [Image.fromarray(side_by_side(f, size)) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
