"""SAC for m2r: plain, RAD (augmented batches) and M2CURL (L'_actor = L_actor + β L_MM), on SB3's SAC.

The update follows SB3's SAC step for step (entropy coefficient, critic, actor, Polyak target) and adds:
- ``augment``: every batch's observations and next observations get independent random shifts;
- ``contrastive``: M2CURL settings; L_MM on two independent augmentations of the batch (the first
  one is also the actor's input), added to the actor's loss with weight β; the momentum encoders and
  heads are updated after every actor step; the critic's encoder is copied from the actor's every
  ``critic_encoder_copy_interval`` gradient steps (the paper: "periodically");
- Polyak averaging skips frozen parameters, so a frozen encoder stays bit-identical in the target.
"""

from __future__ import annotations

from collections import defaultdict
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from stable_baselines3 import SAC
from stable_baselines3.common.utils import polyak_update

from m2r.rl.auxiliary import ImageShift, build_m2curl, contrastive_loss, contrastive_settings
from m2r.rl.extractor import image_keys


class M2RSAC(SAC):
    """SB3 SAC with optional augmentation and the online M2CURL loss (see the module docstring)."""

    def __init__(
        self,
        policy: Any,
        env: Any,
        augment: bool = False,
        aug_padding: int = 4,
        contrastive: dict[str, float] | None = None,
        critic_encoder_copy_interval: int = 1000,
        **kwargs: Any,
    ) -> None:
        self.augment = bool(augment or contrastive is not None)
        self.aug_padding = int(aug_padding)
        self.contrastive = None if contrastive is None else contrastive_settings(contrastive)
        self.critic_encoder_copy_interval = int(critic_encoder_copy_interval)
        super().__init__(policy, env, **kwargs)

    def _setup_model(self) -> None:
        super()._setup_model()
        self.image_keys = tuple(image_keys(self.observation_space))
        seed = 0 if self.seed is None else self.seed
        self.augmentation = ImageShift(self.image_keys, self.aug_padding, seed) if self.augment else None
        self.m2curl = None
        if self.contrastive is not None:
            encoder = self.actor.features_extractor.encoder
            if encoder is None:
                raise ValueError("M2CURL needs image observations (visual and/or tactile), got a state-only space")
            self.m2curl = build_m2curl(encoder, self.contrastive, self.device)
            heads = [p for p in self.m2curl.heads.parameters() if p.requires_grad]
            self.actor.optimizer.add_param_group({"params": heads})

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "m2curl", "augmentation", "image_keys"]

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        state_dicts, variables = super()._get_torch_save_params()
        return ([*state_dicts, "m2curl"] if self.m2curl is not None else state_dicts), variables

    def train(self, gradient_steps: int, batch_size: int = 64) -> None:
        self.policy.set_training_mode(True)
        optimizers = [self.actor.optimizer, self.critic.optimizer]
        if self.ent_coef_optimizer is not None:
            optimizers.append(self.ent_coef_optimizer)
        self._update_learning_rate(optimizers)
        metrics: dict[str, list[float]] = defaultdict(list)
        for _ in range(gradient_steps):
            self._update(self.replay_buffer.sample(batch_size, env=self._vec_normalize_env), metrics)
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        for key, values in metrics.items():
            self.logger.record(key, float(np.mean(values)))

    def _update(self, data: Any, metrics: dict[str, list[float]]) -> None:
        obs, next_obs = data.observations, data.next_observations
        view2 = None
        if self.augmentation is not None:
            raw = obs
            obs, next_obs = self.augmentation(raw), self.augmentation(next_obs)
            if self.m2curl is not None:
                view2 = self.augmentation(raw)
        discounts = data.discounts if getattr(data, "discounts", None) is not None else self.gamma
        if self.use_sde:
            self.actor.reset_noise()

        actions_pi, log_prob = self.actor.action_log_prob(obs)
        log_prob = log_prob.reshape(-1, 1)
        ent_coef = self._entropy_step(log_prob, metrics)

        # critic
        with torch.no_grad():
            next_actions, next_log_prob = self.actor.action_log_prob(next_obs)
            next_q = torch.cat(self.critic_target(next_obs, next_actions), dim=1).min(dim=1, keepdim=True).values
            next_q = next_q - ent_coef * next_log_prob.reshape(-1, 1)
            target_q = data.rewards + (1 - data.dones) * discounts * next_q
        current_q = self.critic(obs, data.actions)
        critic_loss = 0.5 * sum(F.mse_loss(q, target_q) for q in current_q)
        self.critic.optimizer.zero_grad()
        critic_loss.backward()
        self.critic.optimizer.step()
        metrics["train/critic_loss"].append(critic_loss.item())

        # actor (+ β L_MM)
        min_q_pi = torch.cat(self.critic(obs, actions_pi), dim=1).min(dim=1, keepdim=True).values
        actor_loss = (ent_coef * log_prob - min_q_pi).mean()
        metrics["train/actor_loss"].append(actor_loss.item())
        if self.m2curl is not None:
            terms = contrastive_loss(self.m2curl, obs, view2, self.image_keys)
            actor_loss = actor_loss + self.contrastive["beta"] * terms["total"]
            for name, value in terms.items():
                metrics[f"m2curl/{name}"].append(value.item())
        self.actor.optimizer.zero_grad()
        actor_loss.backward()
        self.actor.optimizer.step()
        if self.m2curl is not None:
            self.m2curl.momentum_update()

        self._n_updates += 1
        if self._n_updates % self.target_update_interval == 0:
            pairs = [
                (s, t) for s, t in zip(self.critic.parameters(), self.critic_target.parameters()) if s.requires_grad
            ]
            polyak_update([s for s, _ in pairs], [t for _, t in pairs], self.tau)
            polyak_update(self.batch_norm_stats, self.batch_norm_stats_target, 1.0)
        if self.m2curl is not None and self._n_updates % self.critic_encoder_copy_interval == 0:
            self.critic.features_extractor.load_pretrained(self.actor.features_extractor.encoder.state_dict())

    def _entropy_step(self, log_prob: torch.Tensor, metrics: dict[str, list[float]]) -> torch.Tensor:
        """Update the entropy coefficient (when learned) and return its current value."""
        if self.ent_coef_optimizer is not None and self.log_ent_coef is not None:
            ent_coef = torch.exp(self.log_ent_coef.detach())
            ent_coef_loss = -(self.log_ent_coef * (log_prob + self.target_entropy).detach()).mean()
            self.ent_coef_optimizer.zero_grad()
            ent_coef_loss.backward()
            self.ent_coef_optimizer.step()
            metrics["train/ent_coef_loss"].append(ent_coef_loss.item())
        else:
            ent_coef = self.ent_coef_tensor
        metrics["train/ent_coef"].append(ent_coef.item())
        return ent_coef
