"""PPO for m2r: plain, RAD (augmented minibatches) and M2CURL (L = L_PPO + β L_MM), on SB3's PPO.

The update follows SB3's PPO (clipped surrogate, value loss, entropy bonus, target-KL early stop,
gradient-norm clipping) and adds, per minibatch:
- ``augment``: the minibatch observations get random shifts before the policy evaluates them (old
  log-probabilities and values come from the unaugmented rollout, as RAD-PPO). The ratio of shifted
  to unshifted log-probabilities is far from 1 before any step, so the target-KL stop instead compares
  the current policy with the rollout's on the minibatch's own, unshifted observations (one more
  forward pass per minibatch, only when ``target_kl`` is set), logged as ``train/rollout_kl``;
- ``contrastive``: L_MM on two independent augmentations of the minibatch (the first is also the
  policy's input, and its online features are shared with the PPO loss), added to the loss with
  weight β; the momentum side is updated after every step.
"""

from __future__ import annotations

from collections import defaultdict
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.utils import explained_variance

from m2r.rl.auxiliary import AuxiliaryLosses, contrastive_loss
from m2r.settings import M2CURLSettings


class M2RPPO(AuxiliaryLosses, PPO):
    """SB3 PPO with optional augmentation and the online M2CURL loss (see the module docstring)."""

    def __init__(
        self,
        policy: Any,
        env: Any,
        augment: bool = False,
        aug_padding: int | None = 4,
        tactile_aug_padding: int | None = None,
        contrastive: M2CURLSettings | dict[str, float] | None = None,
        **kwargs: Any,
    ) -> None:
        self._init_auxiliary(augment, aug_padding, tactile_aug_padding, contrastive)
        super().__init__(policy, env, **kwargs)

    def _setup_model(self) -> None:
        super()._setup_model()
        self._setup_auxiliary(self.policy.pi_features_extractor, self.policy.optimizer)

    def _trainable(self) -> list[torch.nn.Parameter]:
        params = [p for p in self.policy.parameters() if p.requires_grad]
        if self.m2curl is not None:
            params += [p for p in self.m2curl.heads.parameters() if p.requires_grad]
        return params

    def train(self) -> None:
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        clip_range = self.clip_range(self._current_progress_remaining)
        clip_range_vf = None if self.clip_range_vf is None else self.clip_range_vf(self._current_progress_remaining)
        metrics: dict[str, list[float]] = defaultdict(list)
        continue_training = True
        for _ in range(self.n_epochs):
            for batch in self.rollout_buffer.get(self.batch_size):
                if not self._update(batch, clip_range, clip_range_vf, metrics):
                    continue_training = False
                    break
            self._n_updates += 1
            if not continue_training:
                break
        metrics["train/explained_variance"].append(
            float(explained_variance(self.rollout_buffer.values.flatten(), self.rollout_buffer.returns.flatten()))
        )
        for key, values in metrics.items():
            self.logger.record(key, float(np.mean(values)))
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/clip_range", clip_range)

    def _evaluate(self, obs: Any, actions: torch.Tensor) -> tuple[torch.Tensor, ...]:
        """SB3's ``evaluate_actions``, also returning the policy's features (L_MM reuses them)."""
        policy = self.policy
        features = policy.extract_features(obs)
        if policy.share_features_extractor:
            pi_features = features
            latent_pi, latent_vf = policy.mlp_extractor(features)
        else:
            pi_features, vf_features = features
            latent_pi = policy.mlp_extractor.forward_actor(pi_features)
            latent_vf = policy.mlp_extractor.forward_critic(vf_features)
        distribution = policy._get_action_dist_from_latent(latent_pi)
        values = policy.value_net(latent_vf).flatten()
        return values, distribution.log_prob(actions), distribution.entropy(), pi_features

    def _update(self, batch: Any, clip_range: float, clip_range_vf: float | None,
                metrics: dict[str, list[float]]) -> bool:  # fmt: skip
        """One minibatch step; False (and no step) where the KL the cap reads exceeds 1.5 x target_kl."""
        raw = obs = batch.observations
        view2 = None
        if self.augmentation is not None:
            obs = self.augmentation(raw)
            if self.m2curl is not None:
                view2 = self.augmentation(raw)
        actions = batch.actions
        if isinstance(self.action_space, spaces.Discrete):
            actions = actions.long().flatten()
        values, log_prob, entropy, pi_features = self._evaluate(obs, actions)
        advantages = batch.advantages
        if self.normalize_advantage and len(advantages) > 1:
            advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8)
        ratio = torch.exp(log_prob - batch.old_log_prob)
        policy_loss = -torch.min(
            advantages * ratio, advantages * torch.clamp(ratio, 1 - clip_range, 1 + clip_range)
        ).mean()
        if clip_range_vf is not None:
            values = batch.old_values + torch.clamp(values - batch.old_values, -clip_range_vf, clip_range_vf)
        value_loss = F.mse_loss(batch.returns, values)
        entropy_loss = -torch.mean(-log_prob) if entropy is None else -torch.mean(entropy)
        loss = policy_loss + self.ent_coef * entropy_loss + self.vf_coef * value_loss
        with torch.no_grad():
            kl = stop_kl = approx_kl(log_prob - batch.old_log_prob)
            if self.target_kl is not None and self.augmentation is not None:
                stop_kl = approx_kl(self._evaluate(raw, actions)[1] - batch.old_log_prob)
                metrics["train/rollout_kl"].append(stop_kl)
        metrics["train/policy_gradient_loss"].append(policy_loss.item())
        metrics["train/value_loss"].append(value_loss.item())
        metrics["train/entropy_loss"].append(entropy_loss.item())
        metrics["train/approx_kl"].append(kl)
        metrics["train/clip_fraction"].append(float(torch.mean((torch.abs(ratio - 1) > clip_range).float())))
        if self.target_kl is not None and stop_kl > 1.5 * self.target_kl:
            return False
        if self.m2curl is not None:
            online = self.policy.pi_features_extractor.split_image_features(pi_features)
            terms = contrastive_loss(self.m2curl, None, view2, self.image_keys, online_features=online)
            loss = loss + self.m2curl_settings.beta * terms["total"]
            for name, value in terms.items():
                metrics[f"m2curl/{name}"].append(value.item())
        metrics["train/loss"].append(loss.item())
        self.policy.optimizer.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(self._trainable(), self.max_grad_norm)
        self.policy.optimizer.step()
        if self.m2curl is not None:
            self.m2curl.momentum_update()
        return True


def approx_kl(log_ratio: torch.Tensor) -> float:
    """SB3's estimate of KL(old || new) from log(new / old) probabilities of the same actions."""
    return float(torch.mean((torch.exp(log_ratio) - 1) - log_ratio))
