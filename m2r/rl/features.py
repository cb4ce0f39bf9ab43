"""Frozen encoders as part of the environment: observations become feature vectors once, at the source.

With ``--mode frozen`` (and ``--cache-features``, the default) the pretrained encoder runs once per
env step, here, instead of on every replay batch in every network: SAC and PPO then learn on a
``features`` vector, buffers hold features instead of images, and the run folder keeps the encoder
(``encoder.pt``) so that evaluation and ``m2r.load_encoder(model.zip)`` find it. Its model acts on the
features, not on the env's observation: :func:`m2r.load_policy` puts the encoder in front of it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.policies import MultiInputActorCriticPolicy
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper
from stable_baselines3.sac.policies import MultiInputPolicy as SACMultiInputPolicy

from m2r.nn.encoders import MultimodalEncoder


class FrozenFeatures(VecEnvWrapper):
    """Replace the image keys of Dict observations by ``features`` (float32) from a frozen encoder.

    Other keys (e.g. ``state``) pass through. Images arrive as the env gives them (uint8 HWC, frame
    stacks as channels), which :class:`MultimodalEncoder` accepts directly.
    """

    def __init__(self, venv: VecEnv, encoder: MultimodalEncoder) -> None:
        self.encoder = encoder.eval().requires_grad_(False)
        space = venv.observation_space
        missing = [m for m in encoder.modalities if m not in space.spaces]
        if missing:
            raise ValueError(f"the frozen encoder needs observation keys {missing}; the env has {sorted(space.spaces)}")
        self.passthrough = [k for k in space.spaces if k not in encoder.modalities]
        new = {FEATURES_KEY: spaces.Box(-np.inf, np.inf, (encoder.features_dim,), np.float32)}
        new.update({k: space[k] for k in self.passthrough})
        super().__init__(venv, observation_space=spaces.Dict(new))

    def _encode(self, obs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        with torch.no_grad():
            feats = self.encoder({m: obs[m] for m in self.encoder.modalities}).cpu().numpy().astype(np.float32)
        return {FEATURES_KEY: feats, **{k: obs[k] for k in self.passthrough}}

    def reset(self) -> dict[str, np.ndarray]:
        return self._encode(self.venv.reset())

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        for info in infos:  # the terminal observation SB3 bootstraps from must be features too
            if "terminal_observation" in info:
                term = {k: v[None] for k, v in info["terminal_observation"].items()}
                info["terminal_observation"] = {k: v[0] for k, v in self._encode(term).items()}
        return self._encode(obs), rewards, dones, infos


FEATURES_KEY = "features"  # the observation key FrozenFeatures puts the encoder's output under


class _TakesFeatures:
    """A policy of cached frozen features (mixed into SB3's Dict-observation policies): given an observation
    without them (the env's own: images), it says how to act on one instead of failing on a missing key."""

    observation_space: spaces.Dict

    def obs_to_tensor(self, observation: Any) -> Any:
        if isinstance(observation, dict) and FEATURES_KEY in self.observation_space.spaces:
            missing = [k for k in self.observation_space.spaces if k not in observation]
            if missing:
                raise ValueError(
                    f"this policy acts on the {FEATURES_KEY!r} of its run's frozen encoder (m2r finetune --mode frozen "
                    f"caches them in the env), and the observation has no {', '.join(map(repr, missing))} (it has "
                    f"{', '.join(map(repr, observation)) or 'nothing'}): for the env's own observations, use "
                    "m2r.load_policy(run_dir).predict(obs), which applies the encoder, any feature stack and the "
                    "saved normalisation"
                )
        return super().obs_to_tensor(observation)  # type: ignore[misc]


class FeaturesSACPolicy(_TakesFeatures, SACMultiInputPolicy):
    """SB3's SAC ``MultiInputPolicy`` for cached frozen features (see :class:`_TakesFeatures`)."""


class FeaturesPPOPolicy(_TakesFeatures, MultiInputActorCriticPolicy):
    """SB3's PPO ``MultiInputPolicy`` for cached frozen features (see :class:`_TakesFeatures`)."""
