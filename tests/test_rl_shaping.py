"""Potential-based reward shaping (m2r.rl.normalize.ShapeReward) against a hand computation."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

from m2r.rl.normalize import ShapeReward, wrap_normalization


class CostSteps(gym.Env):
    """Rewards ``-costs[t]``; terminates after the last cost, or is truncated there when ``truncate``."""

    observation_space = spaces.Box(-1, 1, (1,), np.float32)
    action_space = spaces.Box(-1, 1, (1,), np.float32)

    def __init__(self, costs: list[float], truncate: bool) -> None:
        self.costs, self.truncate, self.t = costs, truncate, 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.zeros(1, np.float32), {}

    def step(self, action):
        reward = -self.costs[self.t]
        self.t += 1
        last = self.t == len(self.costs)
        return np.zeros(1, np.float32), reward, last and not self.truncate, last and self.truncate, {}


class GoalSteps(CostSteps):
    """``CostSteps`` whose info gives ``reward_previous_goal``: ``-previous_costs[t]``."""

    def __init__(self, costs: list[float], previous_costs: list[float]) -> None:
        super().__init__(costs, truncate=False)
        self.previous_costs = previous_costs

    def step(self, action):
        previous = -self.previous_costs[self.t]
        obs, reward, terminated, truncated, info = super().step(action)
        return obs, reward, terminated, truncated, {**info, "reward_previous_goal": previous}


def _shaped(costs: list[float], truncate: bool, gamma: float, episodes: int = 2, env=None, **kw) -> list[float]:
    env = env or (lambda: CostSteps(costs, truncate))
    venv = ShapeReward(VecMonitor(DummyVecEnv([env])), gamma, **kw)
    venv.reset()
    out = []
    for _ in range(episodes * len(costs)):
        _, reward, _, _ = venv.step(np.zeros((1, 1), np.float32))
        out.append(float(reward[0]))
    return out


def test_shaping_is_the_cost_decrease_over_one_minus_gamma() -> None:
    g = 0.9
    # r = -3, -2, -1 (terminates): first step 0, then (r_t - r_{t-1}) / (1 - g), the last r_t - r_{t-1} / (1 - g)
    expected = [0.0, (-2 + 3) / (1 - g), -1 - (-2) / (1 - g)]
    assert _shaped([3.0, 2.0, 1.0], truncate=False, gamma=g) == pytest.approx(expected * 2, rel=1e-6)
    # truncated: the episode would go on, so the last step is an ordinary difference; the next episode starts anew
    expected = [0.0, (-2 + 3) / (1 - g), (-1 + 2) / (1 - g)]
    assert _shaped([3.0, 2.0, 1.0], truncate=True, gamma=g) == pytest.approx(expected * 2, rel=1e-6)


def test_shaped_return_telescopes_to_the_raw_one_minus_the_start_potential() -> None:
    """Σ γ^t r'_t = Σ γ^t r_t - Φ(s_1) for a terminating episode (Φ(s) = -c(s) / (1 - γ), first step given 0)."""
    g, costs = 0.95, [5.0, 4.5, 4.0, 2.0, 2.5, 0.5]
    shaped = _shaped(costs, truncate=False, gamma=g, episodes=1)
    raw = [-c for c in costs]
    disc = [g**t for t in range(len(costs))]
    # steps 1..T-1 telescope from Φ(s_1) = r_0 / (1 - γ); step 0 contributes 0 instead of r_0
    lhs = sum(d * r for d, r in zip(disc, shaped))
    rhs = sum(d * r for d, r in zip(disc[1:], raw[1:])) * 1 - g * raw[0] / (1 - g)
    assert lhs == pytest.approx(rhs, rel=1e-6)


def test_per_goal_shaping_measures_the_step_that_reaches_a_goal_against_that_goal() -> None:
    """A goal reached at step 2: the cost against the next goal jumps to 3.0 (against the goal reached, 0.5).
    Plain shaping gives the jump as a penalty; per-goal shaping the progress to the goal reached, then the
    progress towards the next goal from the jumped cost."""
    g, costs, previous = 0.9, [2.0, 1.0, 3.0, 2.0], [2.0, 1.0, 0.5, 2.0]
    goal = lambda: GoalSteps(costs, previous)  # noqa: E731
    plain = _shaped(costs, truncate=False, gamma=g, episodes=1, env=goal)
    per_goal = _shaped(costs, truncate=False, gamma=g, episodes=1, env=goal, per_goal=True)
    assert plain == pytest.approx([0.0, 1 / (1 - g), -2 / (1 - g), -2 - (-3) / (1 - g)], rel=1e-6)
    assert per_goal == pytest.approx([0.0, 1 / (1 - g), 0.5 / (1 - g), -2 - (-3) / (1 - g)], rel=1e-6)
    # without the info key (a task with one goal) per-goal shaping is plain shaping
    assert _shaped([3.0, 2.0, 1.0], False, g, per_goal=True) == pytest.approx(_shaped([3.0, 2.0, 1.0], False, g))
    cfg = {"shape_reward": True, "shape_per_goal": True, "gamma": 0.9}
    assert wrap_normalization(VecMonitor(DummyVecEnv([goal])), cfg, training=True).per_goal


def test_shaping_only_in_training_and_needs_a_discount_below_one() -> None:
    make = lambda: VecMonitor(DummyVecEnv([lambda: CostSteps([1.0, 2.0], False)]))  # noqa: E731
    assert isinstance(wrap_normalization(make(), {"shape_reward": True, "gamma": 0.9}, training=True), ShapeReward)
    assert not isinstance(wrap_normalization(make(), {"shape_reward": True}, training=False), ShapeReward)
    with pytest.raises(ValueError, match=r"gamma in \[0, 1\), got 1.0"):
        ShapeReward(make(), 1.0)
