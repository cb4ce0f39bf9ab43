"""Shared fixtures: small real datasets collected with the tasks' scripted experts."""

from __future__ import annotations

from pathlib import Path

import lightning.pytorch  # noqa: F401
import pytest

# Lightning's logger writes to the sys.stderr of the moment it is first imported. Imported here, that is
# pytest's run-wide capture; imported inside a test, it was that test's capsys stream, closed at its
# end, and every later Lightning log line printed "--- Logging error --- ... I/O operation on closed
# file" into the next test's stderr (tests/test_safety.py then tests/test_errors.py failed that way).


@pytest.fixture(scope="package")
def edge_rollouts(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """16 short EdgeFollow episodes (31 frames each), visuotactile at 64x64, from the noisy expert."""
    import m2r.envs  # noqa: F401  (registers the tasks)
    from m2r.data import collect

    out = tmp_path_factory.mktemp("rollouts") / "edge.h5"
    collect(
        "m2r/EdgeFollow-v0",
        {"obs_mode": "visuotactile", "image_size": 64},
        policy="expert",
        episodes=16,
        out=out,
        seed=0,
        max_episode_steps=30,
        expert_noise=0.3,
        progress=False,
        fsync=False,
    )
    return out


@pytest.fixture(scope="package")
def tiny_quickstart(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """What ``m2r quickstart`` writes (``dataset/``, ``pretrain/``, ``runs/`` with its two runs), made by the
    same real commands at tiny budgets: 4 EdgeFollow episodes of 30 steps, 3 pretraining steps, 16 RL steps
    on 20-step episodes."""
    from m2r.cli import main

    out = tmp_path_factory.mktemp("quickstart")
    data, pretrain, runs = out / "dataset", out / "pretrain", out / "runs"
    env = ["--env", "m2r/EdgeFollow-v0", "--image-size", "64", "--seed", "0"]
    rl = [*env, "--steps", "16", "--eval-freq", "8", "--eval-episodes", "1", "--runs-dir", str(runs),
          "--env-kwargs", '{"max_episode_steps": 20}', "--learning-starts", "8", "--buffer-size", "200",
          "--batch-size", "8", "--train-freq", "4", "--net-arch", "32 32", "--hidden-dim", "32",
          "--proj-dim", "16"]  # fmt: skip
    commands = [
        ["collect", *env, "--policy", "expert", "--episodes", "4", "--workers", "1", "--max-episode-steps", "30",
         "--out", str(data), "--no-progress"],
        ["pretrain", "--data", str(data), "--out", str(pretrain), "--max-steps", "3", "--batch-size", "16",
         "--val-batch-size", "16", "--features-dim", "16", "--hidden-dim", "32", "--proj-dim", "16", "--val-every", "3",
         "--ckpt-every", "3", "--log-every-n-steps", "1", "--no-progress-bar", "--seed", "0"],
        ["finetune", "--algo", "sac", "--mode", "frozen", "--encoder", str(pretrain / "encoder.pt"), *rl],
        ["finetune", "--algo", "m2curl_sac", "--features-dim", "16", *rl],
    ]  # fmt: skip
    for argv in commands:
        assert main(argv) == 0, f"m2r {' '.join(argv)} failed"
    return out
