"""n-step returns for SAC on m2r's dict observations (``--n-steps N``).

SB3's own n-step buffer takes array observations only, and m2r's observations are dicts (images,
cached features, state). :class:`DictNStepReplayBuffer` stores transitions as SB3's
``DictReplayBuffer`` does (so ``replay_buffer.npz`` saves and resumes it unchanged) and computes the
n-step target when it samples: for a transition at row t, the rewards of rows t .. t+k, where k < N
stops at the first episode end (terminal or time limit) or at the newest row (nothing after it yet),

    R = sum_i gamma^i r_(t+i),  next observation and done of row t+k,  discount gamma^(k+1),

and the critic's target is R + (1 - done) * discount * V(next observation) (``M2RSAC.train`` reads the
samples' ``discounts``). A time limit inside the window ends the sum and bootstraps from the observation
there, as a one-step target does.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.buffers import DictReplayBuffer
from stable_baselines3.common.type_aliases import DictReplayBufferSamples


class DictNStepReplayBuffer(DictReplayBuffer):
    """A ``DictReplayBuffer`` whose samples carry ``n_steps``-step returns and their bootstrap discounts."""

    def __init__(self, *args: Any, n_steps: int = 3, gamma: float = 0.99, **kwargs: Any) -> None:
        if int(n_steps) < 1:  # before the buffer's arrays are allocated
            raise ValueError(f"n_steps must be 1 or more, got {n_steps}")
        super().__init__(*args, **kwargs)
        if self.optimize_memory_usage:
            raise ValueError("DictNStepReplayBuffer does not support optimize_memory_usage")
        self.n_steps, self.gamma = int(n_steps), float(gamma)

    def _get_samples(self, batch_inds: np.ndarray, env: Any = None) -> DictReplayBufferSamples:
        envs = np.random.randint(0, self.n_envs, size=len(batch_inds))
        offsets = np.arange(self.n_steps)
        rows = (batch_inds[:, None] + offsets) % self.buffer_size  # [batch, n]: the window of each sample
        ends = np.logical_or(self.dones[rows, envs[:, None]], self.timeouts[rows, envs[:, None]])
        ends |= rows == (self.pos - 1) % self.buffer_size  # the newest row: the next one is older data or empty
        last = np.where(ends.any(axis=1), ends.argmax(axis=1), self.n_steps - 1)  # [batch]: k
        inside = offsets[None, :] <= last[:, None]
        rewards = self._normalize_reward(self.rewards[rows, envs[:, None]], env)
        returns = (rewards * self.gamma**offsets * inside).sum(axis=1, keepdims=True)
        discounts = self.gamma ** (last[:, None] + 1.0)
        end = rows[np.arange(len(rows)), last]
        dones = self.dones[end, envs] * (1 - self.timeouts[end, envs])
        obs = self._normalize_obs({k: v[batch_inds, envs] for k, v in self.observations.items()}, env)
        next_obs = self._normalize_obs({k: v[end, envs] for k, v in self.next_observations.items()}, env)
        return DictReplayBufferSamples(
            observations={k: self.to_torch(v) for k, v in obs.items()},
            actions=self.to_torch(self.actions[batch_inds, envs]),
            next_observations={k: self.to_torch(v) for k, v in next_obs.items()},
            dones=self.to_torch(dones.reshape(-1, 1).astype(np.float32)),
            rewards=self.to_torch(returns.astype(np.float32)),
            discounts=self.to_torch(discounts.astype(np.float32)),
        )
