"""EdgeFollow from its state: the return and score of hand-written policies, 10 episodes each (reset seeds
777000-777009), printed as the Markdown table of docs/rl-tuning.md: how precise a policy must be.

    python docs/results/rl-tuning/sensitivity.py
"""

import math
from collections.abc import Callable

import gymnasium as gym
import numpy as np

import m2r.envs  # noqa: F401  (registers the m2r/ environments)
from m2r.scores import expert_score

ENV = "m2r/EdgeFollow-v0"
EPISODES = 10
Policy = Callable[[np.ndarray], np.ndarray]


def mean_return(env: gym.Env, policy: Policy) -> float:
    """The policy's mean return over the fixed reset seeds."""
    returns = []
    for seed in range(777000, 777000 + EPISODES):
        obs, _ = env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(policy(obs["state"]))
            total, done = total + float(reward), terminated or truncated
        returns.append(total)
    return float(np.mean(returns))


def unit_box(v: np.ndarray) -> np.ndarray:
    """``v`` scaled into the action box [-1, 1]² along its direction (unchanged when inside)."""
    return (v / max(1.0, float(np.max(np.abs(v))))).astype(np.float32)


def heading(state: np.ndarray, error_deg: float = 0.0) -> np.ndarray:
    """The edge's direction (state[9], the scripted expert's heading) turned by ``error_deg``."""
    angle = state[9] + math.radians(error_deg)
    return np.array([math.cos(angle), math.sin(angle)])


POLICIES: list[tuple[str, Policy]] = [
    ("along the edge heading, exact (the scripted direction, no offset correction)", lambda s: unit_box(heading(s))),
    ("… with the heading off by 2°", lambda s: unit_box(heading(s, 2))),
    ("… off by 5°", lambda s: unit_box(heading(s, 5))),
    ("… off by 10°", lambda s: unit_box(heading(s, 10))),
    (
        "the direction ×2, clipped per component (what a Gaussian mean beyond the box does)",
        lambda s: np.clip(2 * heading(s), -1, 1).astype(np.float32),
    ),
    ("half speed along the heading", lambda s: (0.5 * heading(s)).astype(np.float32)),
    (
        "full speed toward the goal (closed loop on the goal position)",
        lambda s: unit_box(100 * np.array([s[6] - s[0], s[7] - s[1]])),
    ),
]

if __name__ == "__main__":
    env = gym.make(ENV, obs_mode="state")
    print("| EdgeFollow policy (state) | return | score |\n|---|---:|---:|")
    for label, policy in POLICIES:
        value = mean_return(env, policy)
        print(f"| {label} | {value:.2f} | {expert_score(ENV, value):.2f} |".replace("| -", "| −"))
