"""A run killed with SIGKILL mid-episode and resumed continues as the uninterrupted run: the same evaluations and
the same final weights (the checkpoint's resume_state.npz: generators, SB3's observation, the VecEnv wrappers'
state, each env's episode replayed); an env episode replays to the same state; a bad or stale file is handled."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from model_helpers import assert_same_weights

from m2r.checkpoint import CheckpointError
from m2r.cli import main
from m2r.errors import M2RWarning
from m2r.rl.envs import EpisodeRecorder
from m2r.rl.resume_state import load_resume_state
from m2r.run_folder import MODEL_FILE, RESUME_FILE, read_eval_csv

ENV = "m2r/EdgeFollow-v0"
SMALL = ["--env", ENV, "--image-size", "64", "--features-dim", "32", "--net-arch", "32 32", "--hidden-dim", "64",
         "--proj-dim", "16", "--eval-episodes", "1", "--env-kwargs", '{"max_episode_steps": 50}',
         "--threads", "1"]  # fmt: skip


def _killed_then_resumed(run: Path, args: list[str], kill_at: int) -> int:
    """``m2r finetune ARGS --out RUN`` killed with SIGKILL once a checkpoint at ``kill_at`` steps or more exists,
    then ``m2r finetune --out RUN --resume``; returns the step of the checkpoint it resumed from."""
    command = [sys.executable, "-m", "m2r", "finetune", *args, "--out", str(run)]
    proc = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 300
    while True:
        assert proc.poll() is None, "the run ended before it was killed"
        assert time.monotonic() < deadline, "no checkpoint in time"
        status = run / "status.json"
        if (run / MODEL_FILE).exists() and status.exists() and json.loads(status.read_text())["timesteps"] >= kill_at:
            break
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    killed_at = json.loads((run / "status.json").read_text())
    step = int(killed_at["timesteps"])
    assert killed_at["state"] == "running"
    before = [row for row in read_eval_csv(run / "eval.csv") if row["timesteps"] <= step]
    assert main(["finetune", "--out", str(run), "--resume"]) == 0
    # it continued from the checkpoint: the evaluations made before it are kept as they were, wall clocks and all
    assert read_eval_csv(run / "eval.csv")[: len(before)] == before
    return step


def _evaluations(run: Path) -> list[dict[str, float]]:
    return [{k: v for k, v in row.items() if k != "wall_clock"} for row in read_eval_csv(run / "eval.csv")]


@pytest.mark.parametrize(
    "name, args, kill_at",
    [
        # M2CURL-SAC: random actions, then updates with random shifts; episodes of 50 steps, killed at 120 or later
        ("m2curl_sac", ["--algo", "m2curl_sac", "--steps", "300", "--eval-freq", "60", "--save-freq", "60",
                        "--batch-size", "16", "--learning-starts", "60", "--buffer-size", "500"], 120),
        # M2CURL-PPO on 2 envs in subprocesses, 2 stacked frames, normalised rewards: killed mid-episode in each env
        ("m2curl_ppo", ["--algo", "m2curl_ppo", "--steps", "512", "--eval-freq", "128", "--save-freq", "128",
                        "--batch-size", "32", "--n-steps", "64", "--n-epochs", "2", "--n-envs", "2", "--subproc",
                        "--frame-stack", "2", "--normalize-reward"], 256),
    ],
)  # fmt: skip
def test_a_killed_run_resumed_is_the_uninterrupted_run(
    tmp_path: Path, name: str, args: list[str], kill_at: int
) -> None:
    reference = tmp_path / "uninterrupted"
    assert main(["finetune", *SMALL, *args, "--out", str(reference)]) == 0
    resumed = tmp_path / "killed"
    step = _killed_then_resumed(resumed, [*SMALL, *args], kill_at)
    assert step % 50 != 0 and step < int(args[args.index("--steps") + 1])  # mid-episode, mid-run
    assert _evaluations(resumed) == _evaluations(reference)
    assert len(_evaluations(reference)) >= 5
    assert_same_weights(resumed, reference)


def _steps(env: gym.Env, actions: np.ndarray) -> list[dict[str, np.ndarray]]:
    return [env.step(a)[0] for a in actions]


def test_an_episode_replays_to_the_same_state_in_a_new_env() -> None:
    """Seeded, then unseeded (as a VecEnv's automatic reset draws from the env's generator): the recorded episode,
    replayed in a fresh env, leads to the same observations afterwards."""
    rng = np.random.default_rng(0)
    env = EpisodeRecorder(gym.make(ENV, max_episode_steps=50))
    env.reset(seed=3)
    _steps(env, rng.uniform(-1, 1, (4, *env.action_space.shape)).astype(np.float32))
    env.reset()  # unseeded: from the generator's state after the first episode
    _steps(env, rng.uniform(-1, 1, (6, *env.action_space.shape)).astype(np.float32))
    episode = env.m2r_episode()
    assert episode["seed"] is None and episode["rng"] is not None and episode["actions"].shape == (6, 2)
    fresh = EpisodeRecorder(gym.make(ENV, max_episode_steps=50))
    fresh.reset(seed=99)  # a different history first, as SB3's reset of a resumed run gives
    fresh.m2r_replay(episode)
    later = rng.uniform(-1, 1, (3, *env.action_space.shape)).astype(np.float32)
    for want, got in zip(_steps(env, later), _steps(fresh, later)):
        assert want.keys() == got.keys() and all(np.array_equal(want[k], got[k]) for k in want)
    assert env.unwrapped.np_random.bit_generator.state == fresh.unwrapped.np_random.bit_generator.state
    env.close()
    fresh.close()


def test_a_missing_stale_or_bad_resume_state_is_said(tmp_path: Path, capsys) -> None:
    run = tmp_path / "run"
    args = [*SMALL, "--algo", "sac", "--steps", "40", "--eval-freq", "20", "--learning-starts", "20",
            "--buffer-size", "100", "--batch-size", "8"]  # fmt: skip
    assert main(["finetune", *args, "--out", str(run)]) == 0
    meta, arrays = load_resume_state(run / RESUME_FILE, 40)
    assert meta["num_timesteps"] == 40 and arrays["env/0/actions"].shape[1:] == (2,)
    with pytest.warns(M2RWarning, match=r"resume_state.npz was saved at step 40, the model at step 60"):
        assert load_resume_state(run / RESUME_FILE, 60) is None
    with pytest.warns(M2RWarning, match=r"nothing.npz: no such file"):
        assert load_resume_state(tmp_path / "nothing.npz", 40) is None
    with np.load(run / RESUME_FILE) as npz:  # a state that lacks a generator: refused before any step, run kept
        kept = {k: npz[k] for k in npz.files if k != "array/rng/torch"}
    np.savez(run / RESUME_FILE, **kept)
    before = (run / MODEL_FILE).read_bytes()
    assert main(["finetune", "--out", str(run), "--resume", "--steps", "60"]) == 2
    assert "resume_state.npz: does not fit this run's model and envs (KeyError: 'rng/torch')" in capsys.readouterr().err
    assert (run / MODEL_FILE).read_bytes() == before
    (run / RESUME_FILE).write_bytes(b"not a zip")
    with pytest.raises(CheckpointError, match=r"resume_state.npz: not a readable m2r resume state"):
        load_resume_state(run / RESUME_FILE, 40)
