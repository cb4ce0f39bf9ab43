"""Pictures of episodes: visual and tactile streams side by side, as a PNG contact sheet or a GIF."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import gymnasium as gym
import numpy as np
from PIL import Image, ImageDraw


def side_by_side(obs: dict[str, np.ndarray], size: int = 192) -> np.ndarray:
    """One RGB panel per image modality of an observation (tactile in grey), scaled to ``size``."""
    panels = []
    for key in ("visual", "tactile"):
        if key in obs:
            img = obs[key] if obs[key].shape[-1] == 3 else np.repeat(obs[key], 3, axis=-1)
            panels.append(np.asarray(Image.fromarray(img).resize((size, size), Image.NEAREST)))
    if not panels:
        raise ValueError(f"the observation has no image (keys: {sorted(obs)}); use obs_mode visuotactile")
    return np.concatenate(panels, axis=1)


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
    picks = np.unique(np.linspace(0, len(frames) - 1, n).round().astype(int))
    rows = []
    for i in picks:
        row = Image.fromarray(side_by_side(frames[i], size))
        ImageDraw.Draw(row).text((6, 4), f"step {i}", fill=(255, 255, 255))
        rows.append(np.asarray(row))
    return Image.fromarray(np.concatenate(rows, axis=0))


def write_gif(frames: Sequence[dict[str, np.ndarray]], path: str | Path, size: int = 192, fps: int = 10) -> None:
    images = [Image.fromarray(side_by_side(f, size)) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
