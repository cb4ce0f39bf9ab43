"""SAC for m2r: plain, RAD (augmented batches) and M2CURL (L'_actor = L_actor + β L_MM), on SB3's SAC.

The update follows SB3's SAC step for step (entropy coefficient, critic, actor, Polyak target), on
features: each network's extractor runs once per input it needs (a frozen encoder shared by actor,
critic and target runs once per batch and observation), and it adds:
- ``n_steps`` > 1: n-step returns (:mod:`m2r.rl.nstep`);
- ``augment``: every batch's observations and next observations get independent random shifts;
- ``contrastive``: M2CURL settings; L_MM on two independent augmentations of the batch (the first
  one is also the actor's input), added to the actor's loss with weight β; the momentum encoders and
  heads are updated after every actor step; the critic's encoder is copied from the actor's every
  ``critic_encoder_copy_interval`` gradient steps (the paper: "periodically");
- Polyak averaging skips frozen parameters, so a frozen encoder stays bit-identical in the target.
"""

from __future__ import annotations

import warnings
from collections import defaultdict
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from stable_baselines3 import SAC
from stable_baselines3.common.utils import polyak_update
from stable_baselines3.sac.policies import LOG_STD_MAX, LOG_STD_MIN

from m2r.rl.auxiliary import AuxiliaryLosses, contrastive_loss
from m2r.settings import M2CURLSettings


class M2RSAC(AuxiliaryLosses, SAC):
    """SB3 SAC with optional augmentation and the online M2CURL loss (see the module docstring)."""

    def __init__(
        self,
        policy: Any,
        env: Any,
        augment: bool = False,
        aug_padding: int | None = 4,
        tactile_aug_padding: int | None = None,
        contrastive: M2CURLSettings | dict[str, float] | None = None,
        critic_encoder_copy_interval: int = 1000,
        **kwargs: Any,
    ) -> None:
        self._init_auxiliary(augment, aug_padding, tactile_aug_padding, contrastive)
        self.critic_encoder_copy_interval = int(critic_encoder_copy_interval)
        super().__init__(policy, env, **kwargs)

    def _setup_model(self) -> None:
        if self.n_steps > 1 and self.replay_buffer_class is None:  # n-step returns on dict observations
            from m2r.rl.nstep import DictNStepReplayBuffer

            self.replay_buffer_class = DictNStepReplayBuffer
            self.replay_buffer_kwargs = {**self.replay_buffer_kwargs, "n_steps": self.n_steps, "gamma": self.gamma}
            with warnings.catch_warnings():  # SB3 says it sets up no n-step buffer of its own: m2r's is set
                warnings.filterwarnings("ignore", message=r"`n_steps=\d+` is ignored because a custom")
                super()._setup_model()
        else:
            super()._setup_model()
        if self.use_sde:
            raise ValueError("m2r's SAC update does not support gSDE (use_sde=True)")
        self._frozen_shared: bool | None = None
        self._setup_auxiliary(self.actor.features_extractor, self.actor.optimizer)

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_frozen_shared"]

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

    # --- the update, on features: each network's extractor runs once per input it needs -------------
    def _features(self, net: Any, obs: dict[str, torch.Tensor], grad: bool) -> torch.Tensor:
        with torch.set_grad_enabled(grad):
            return net.extract_features(obs, net.features_extractor)

    def _act(self, features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Sampled actions and log-probabilities from actor features (SB3's ``Actor.action_log_prob``)."""
        latent = self.actor.latent_pi(features)
        log_std = torch.clamp(self.actor.log_std(latent), LOG_STD_MIN, LOG_STD_MAX)
        actions, log_prob = self.actor.action_dist.log_prob_from_params(self.actor.mu(latent), log_std)
        return actions, log_prob.reshape(-1, 1)

    @staticmethod
    def _q(critic: Any, features: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        """(B, n_critics) Q-values from critic features (SB3's ``ContinuousCritic.forward``)."""
        x = torch.cat([features, actions], dim=1)
        return torch.cat([q(x) for q in critic.q_networks], dim=1)

    def _shared_frozen(self) -> bool:
        """Whether actor, critic and target hold one frozen encoder (then features are computed once)."""
        if self._frozen_shared is None:
            nets = [self.actor, self.critic, self.critic_target]
            ext = [n.features_extractor for n in nets]
            self._frozen_shared = all(e.freeze and e.encoder is not None and not e.vector_keys for e in ext) and all(
                all(torch.equal(a, b) for a, b in zip(ext[0].state_dict().values(), e.state_dict().values()))
                for e in ext[1:]
            )
        return self._frozen_shared

    def _update(self, data: Any, metrics: dict[str, list[float]]) -> None:
        obs, next_obs = data.observations, data.next_observations
        view2 = None
        if self.augmentation is not None:
            raw = obs
            obs, next_obs = self.augmentation(raw), self.augmentation(next_obs)
            if self.m2curl is not None:
                view2 = self.augmentation(raw)
        discounts = data.discounts if getattr(data, "discounts", None) is not None else self.gamma
        shared = self._shared_frozen()

        f_actor = self._features(self.actor, obs, grad=not shared)
        with torch.no_grad():
            f_next = self._features(self.actor, next_obs, grad=False)
            f_next_target = f_next if shared else self._features(self.critic_target, next_obs, grad=False)
        actions_pi, log_prob = self._act(f_actor)
        ent_coef = self._entropy_step(log_prob, metrics)

        # critic
        with torch.no_grad():
            next_actions, next_log_prob = self._act(f_next)
            next_q = self._q(self.critic_target, f_next_target, next_actions).min(dim=1, keepdim=True).values
            target_q = data.rewards + (1 - data.dones) * discounts * (next_q - ent_coef * next_log_prob)
        f_critic = f_actor if shared else self._features(self.critic, obs, grad=True)
        current_q = self._q(self.critic, f_critic, data.actions)
        critic_loss = 0.5 * sum(F.mse_loss(current_q[:, i : i + 1], target_q) for i in range(current_q.shape[1]))
        self.critic.optimizer.zero_grad()
        critic_loss.backward()
        self.critic.optimizer.step()
        metrics["train/critic_loss"].append(critic_loss.item())

        # actor (+ β L_MM); the critic's features are constants for the actor's loss, as in SB3
        f_critic_pi = f_critic if shared else self._features(self.critic, obs, grad=False)
        min_q_pi = self._q(self.critic, f_critic_pi, actions_pi).min(dim=1, keepdim=True).values
        actor_loss = (ent_coef * log_prob - min_q_pi).mean()
        metrics["train/actor_loss"].append(actor_loss.item())
        if self.m2curl is not None:
            online = self.actor.features_extractor.split_image_features(f_actor)
            terms = contrastive_loss(self.m2curl, None, view2, self.image_keys, online_features=online)
            actor_loss = actor_loss + self.m2curl_settings.beta * terms["total"]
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
