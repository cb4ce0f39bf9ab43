"""n-step returns for SAC (``--n-steps``): the buffer's targets against a hand computation, and a real run."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import yaml
from stable_baselines3.common.buffers import DictReplayBuffer

from m2r.cli import main
from m2r.rl.build import make_run_env
from m2r.rl.loading import load_model
from m2r.rl.nstep import DictNStepReplayBuffer

SPACE = gym.spaces.Dict({"x": gym.spaces.Box(-100, 100, (1,), np.float32)})
ACTIONS = gym.spaces.Box(-1, 1, (1,), np.float32)


def _buffer(size: int, n_steps: int, steps: int, ends: dict[int, str], cls: type = DictNStepReplayBuffer):
    """A buffer holding transitions t = 0 .. steps-1: observation t, next observation t + 1, reward t + 1; the
    transitions in ``ends`` end an episode ("done": terminal, "timeout": the time limit)."""
    kwargs = {"n_steps": n_steps, "gamma": 0.5} if cls is DictNStepReplayBuffer else {}
    buffer = cls(size, SPACE, ACTIONS, device="cpu", handle_timeout_termination=True, **kwargs)
    for t in range(steps):
        end = ends.get(t)
        buffer.add({"x": np.array([[t]], np.float32)}, {"x": np.array([[t + 1]], np.float32)},
                   np.array([[0.1 * t]], np.float32), np.array([t + 1.0]), np.array([end is not None]),
                   [{"TimeLimit.truncated": end == "timeout"}])  # fmt: skip
    return buffer


def _targets(buffer, rows: list[int]) -> list[tuple[float, float, float, float, float]]:
    """(observation, n-step return, next observation, done, discount) of each sampled row."""
    s = buffer._get_samples(np.array(rows))
    cols = [s.observations["x"], s.rewards, s.next_observations["x"], s.dones, s.discounts]
    cols = [c[:, 0] for c in cols]
    return [tuple(round(float(c[i]), 6) for c in cols) for i in range(len(rows))]


def test_returns_stop_at_the_episode_end_and_at_the_newest_transition() -> None:
    buffer = _buffer(10, 3, 6, {2: "done"})
    assert _targets(buffer, [0, 1, 2, 3, 4, 5]) == [
        (0, 1 + 0.5 * 2 + 0.25 * 3, 3, 1, 0.125),  # three rewards, the last one terminal
        (1, 2 + 0.5 * 3, 3, 1, 0.25),  # the window stops at the terminal transition
        (2, 3, 3, 1, 0.5),
        (3, 4 + 0.5 * 5 + 0.25 * 6, 6, 0, 0.125),  # a full window, bootstrapped from observation 6
        (4, 5 + 0.5 * 6, 6, 0, 0.25),  # transition 5 is the newest: nothing after it yet
        (5, 6, 6, 0, 0.5),
    ]


def test_a_time_limit_ends_the_sum_and_bootstraps() -> None:
    buffer = _buffer(10, 3, 5, {1: "timeout"})
    assert _targets(buffer, [0, 2]) == [(0, 1 + 0.5 * 2, 2, 0, 0.25), (2, 3 + 0.5 * 4 + 0.25 * 5, 5, 0, 0.125)]


def test_a_full_buffer_wraps_and_never_runs_into_older_transitions() -> None:
    buffer = _buffer(4, 3, 6, {})  # rows hold transitions 4, 5, 2, 3; the next write goes to row 2
    assert buffer.full and buffer.pos == 2
    assert _targets(buffer, [2, 3, 1]) == [
        (2, 3 + 0.5 * 4 + 0.25 * 5, 5, 0, 0.125),  # the oldest transition: its window wraps to rows 0 and 1
        (3, 4 + 0.5 * 5 + 0.25 * 6, 6, 0, 0.125),
        (5, 6, 6, 0, 0.5),  # the newest: row 2 after it holds the older transition 2
    ]


def test_one_step_is_the_plain_buffers_target() -> None:
    one, plain = _buffer(10, 1, 6, {2: "done"}), _buffer(10, 1, 6, {2: "done"}, cls=DictReplayBuffer)
    rows = np.arange(6)
    a, b = one._get_samples(rows), plain._get_samples(rows)
    for name in ("actions", "rewards", "dones"):
        np.testing.assert_array_equal(getattr(a, name).numpy(), getattr(b, name).numpy())
    np.testing.assert_array_equal(a.next_observations["x"].numpy(), b.next_observations["x"].numpy())
    np.testing.assert_array_equal(a.discounts.numpy(), np.full((6, 1), 0.5, np.float32))
    with pytest.raises(ValueError, match="n_steps must be 1 or more, got 0"):
        DictNStepReplayBuffer(10, SPACE, ACTIONS, n_steps=0)


def test_a_sac_run_with_n_steps_trains_on_the_n_step_buffer_and_records_it(tmp_path) -> None:
    out = tmp_path / "run"
    argv = ["finetune", "--env", "m2r/EdgeFollow-v0", "--algo", "sac", "--obs-mode", "state", "--n-steps", "3",
            "--steps", "120", "--eval-freq", "120", "--eval-episodes", "1", "--env-kwargs", '{"max_episode_steps": 30}',
            "--learning-starts", "40", "--batch-size", "16", "--buffer-size", "200", "--net-arch", "16",
            "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    cfg = yaml.safe_load((out / "config.yaml").read_text())
    assert cfg["n_steps"] == 3
    env = make_run_env(cfg, out, 1, 0, subproc=False, training=False)
    try:
        model = load_model(out / "model.zip", env, cfg, device="cpu")
    finally:
        env.close()
    assert model.n_steps == 3 and model.replay_buffer_class is DictNStepReplayBuffer
    assert model.replay_buffer.n_steps == 3 and model.replay_buffer.gamma == model.gamma
