"""A small numpy Gymnasium env with an m2r-like Dict observation, for the data tests.

Importable as ``data_toy_env`` (``tests/`` on ``sys.path``); ``gymnasium.make("data_toy_env:ToyDict-v0")``
works in any process that can import it. It follows the m2r task contract: ``obs_mode`` picks the
keys, images are uint8 HWC, ``info["state"]`` is always the float32 privileged state,
``state_names`` names its fields, episodes terminate at random and truncate at the step limit.
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np
from gymnasium import spaces

MAX_STEPS = 30


class ToyDictEnv(gym.Env):
    metadata = {"render_modes": []}  # noqa: RUF012
    state_names = ("x", "y", "vx", "vy")

    def __init__(
        self,
        obs_mode: str = "visuotactile",
        image_size: int = 16,
        step_sleep: float = 0.0,
        terminate_prob: float = 0.04,
    ):
        keys = {
            "visuotactile": ("visual", "tactile"),
            "visual": ("visual",),
            "tactile": ("tactile",),
            "state": ("state",),
        }[obs_mode]
        h = image_size
        all_spaces = {
            "visual": spaces.Box(0, 255, (h, h, 3), np.uint8),
            "tactile": spaces.Box(0, 255, (h, h, 1), np.uint8),
            "state": spaces.Box(-np.inf, np.inf, (4,), np.float32),
        }
        self.observation_space = spaces.Dict({k: all_spaces[k] for k in keys})
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        self._keys, self._h = keys, h
        self._sleep, self._p_term = step_sleep, terminate_prob
        yy, xx = np.mgrid[0:h, 0:h].astype(np.float32) / max(h - 1, 1)
        self._grid = (xx * 2 - 1, yy * 2 - 1)

    def _state(self) -> np.ndarray:
        return np.concatenate([self._pos, self._vel]).astype(np.float32)

    def _obs(self) -> dict[str, np.ndarray]:
        xx, yy = self._grid
        blob = np.exp(-((xx - self._pos[0]) ** 2 + (yy - self._pos[1]) ** 2) / 0.05)
        out = {}
        if "visual" in self._keys:
            img = np.stack([(xx + 1) * 60 + blob * 120, (yy + 1) * 60, blob * 250], axis=-1)
            out["visual"] = img.clip(0, 255).astype(np.uint8)
        if "tactile" in self._keys:
            press = min(1.0, float(np.abs(self._vel).sum()) * 5)
            out["tactile"] = (blob[..., None] * 255 * press).astype(np.uint8)
        if "state" in self._keys:
            out["state"] = self._state()
        return out

    def _info(self) -> dict:
        return {"state": self._state(), "is_success": bool(np.linalg.norm(self._pos) < 0.2)}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._pos = self.np_random.uniform(-0.8, 0.8, 2)
        self._vel = np.zeros(2)
        return self._obs(), self._info()

    def step(self, action):
        if self._sleep:
            time.sleep(self._sleep)
        a = np.clip(np.asarray(action, dtype=np.float64), -1, 1)
        self._vel = 0.8 * self._vel + 0.05 * a + self.np_random.normal(0, 0.005, 2)
        self._pos = np.clip(self._pos + self._vel, -1, 1)
        reward = -float(np.linalg.norm(self._pos))
        terminated = bool(self.np_random.random() < self._p_term)
        return self._obs(), reward, terminated, False, self._info()


def toy_policy_factory(env: gym.Env):
    """A picklable policy factory for the Python collect API: push towards the origin."""

    def act(obs, info):
        return np.clip(-info["state"][:2] * 2, -1, 1).astype(np.float32)

    return act


gym.register("ToyDict-v0", entry_point="data_toy_env:ToyDictEnv", max_episode_steps=MAX_STEPS)
