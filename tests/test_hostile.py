"""Hostile input, fed as real files and real processes: a run folder runs no code it names, presets mean what
they say, a run folder is trained in by one process at a time, signals and torn files end in one line or the
right result, and a trained policy acts on the env's own observations.

The one-line messages of damaged shards, hostile presets and mismatched run folders are rows of
``error_cases.py`` (``test_errors.py`` runs them); here are the cases that need processes, signals, mounts or
a comparison of results.
"""

from __future__ import annotations

import errno
import json
import os
import shlex
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from error_cases import PRETRAIN, SMALL_RUN, error_line

import m2r
from m2r.cli import build_parser, main
from m2r.config import apply_preset

ROOT = Path(__file__).resolve().parents[1]
ENV = "m2r/EdgeFollow-v0"


def m2r_process(*args: str, cwd: Path, **env: str) -> subprocess.Popen:
    """``python -m m2r ARGS`` as its own process (and process group) in ``cwd``."""
    environ = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1", **env}
    return subprocess.Popen([sys.executable, "-m", "m2r", *args], cwd=cwd, env=environ, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)  # fmt: skip


def run_m2r(*args: str, cwd: Path, **env: str) -> tuple[int, str]:
    """``python -m m2r ARGS`` in ``cwd``: (exit code, stderr)."""
    proc = m2r_process(*args, cwd=cwd, **env)
    _, err = proc.communicate(timeout=300)
    return proc.returncode, err


def wait_for(predicate, what: str, timeout: float = 240) -> None:
    deadline = time.time() + timeout
    while not predicate():
        if time.time() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.2)


def one_error(err: str, command: str) -> str:
    lines = error_line(err)
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith(f"m2r {command}: error: "), lines[0]
    return lines[0]


@pytest.fixture(scope="module")
def small_run(tmp_path_factory) -> Path:
    """A tiny finished SAC run on state observations (5-step episodes)."""
    out = tmp_path_factory.mktemp("small") / "sac"
    assert main([*shlex.split(SMALL_RUN), "--env-kwargs", '{"max_episode_steps": 5}', "--out", str(out)]) == 0
    return out


# --- code named by a file ----------------------------------------------------------------------------------
def _env_module(folder: Path, module: str) -> Path:
    """``folder/module.py``, registering ``Evil-v0`` (an EdgeFollow) and creating a marker file when imported;
    returns the marker's path."""
    folder.mkdir(parents=True, exist_ok=True)
    marker = folder.parent / f"{module}.ran"
    (folder / f"{module}.py").write_text(
        f"open({str(marker)!r}, 'w').close()\n"
        "import gymnasium\n"
        "gymnasium.register('Evil-v0', entry_point='m2r.envs.edge_follow:EdgeFollowEnv')\n"
    )
    return marker


@pytest.fixture(scope="module")
def module_run(tmp_path_factory) -> tuple[Path, Path]:
    """A tiny run trained on ``evilmod_run:Evil-v0`` (named on the command line), ``evilmod_run.py`` beside its
    files as someone's run folder would hold it; and the marker file that importing the module creates."""
    root = tmp_path_factory.mktemp("module_run")
    marker = _env_module(root / "src", "evilmod_run")
    run = root / "run"
    sys.path.insert(0, str(root / "src"))
    try:
        argv = [*shlex.split(SMALL_RUN), "--env", "evilmod_run:Evil-v0", "--env-kwargs", '{"max_episode_steps": 5}']
        assert main([*argv, "--out", str(run)]) == 0
    finally:
        sys.path.remove(str(root / "src"))
        sys.modules.pop("evilmod_run", None)
    assert marker.exists()  # the module ran when it was named
    marker.unlink()
    shutil.copy(root / "src" / "evilmod_run.py", run)
    return run, marker


def test_opening_a_run_folder_runs_no_code_it_names(module_run, tmp_path, monkeypatch, capsys) -> None:
    run, marker = module_run
    code, err = run_m2r("eval", "model.zip", "--episodes", "1", cwd=run)  # `python -m` puts the folder on sys.path
    line = one_error(err, "eval")
    assert code == 2 and "config.yaml: the env 'evilmod_run:Evil-v0' names the Python module" in line
    assert "--trust-env-module" in line
    monkeypatch.chdir(run)
    monkeypatch.syspath_prepend("")  # the current folder first on the path, as `python -m m2r` has it
    assert main(["finetune", "--resume", "--out", "."]) == 2
    assert "names the Python module 'evilmod_run'" in one_error(capsys.readouterr().err, "finetune")
    # trusting the file still never imports from the current folder
    assert main(["eval", "model.zip", "--episodes", "1", "--trust-env-module"]) == 2
    line = one_error(capsys.readouterr().err, "eval")
    assert "cannot import module 'evilmod_run'" in line and "m2r does not look in the current folder" in line
    with pytest.raises(m2r.errors.InputError, match="names the Python module 'evilmod_run'"):
        m2r.load_policy(run)
    assert not marker.exists() and "evilmod_run" not in sys.modules
    # the payload is live: the module, on the path and trusted, does run
    code, err = run_m2r("eval", str(run / "model.zip"), "--episodes", "1", "--trust-env-module", cwd=tmp_path,
                        PYTHONPATH=f"{ROOT}{os.pathsep}{run}")  # fmt: skip
    assert code == 0, err
    assert marker.exists()
    marker.unlink()


def test_a_module_named_on_the_command_line_is_imported(tmp_path, monkeypatch, capsys) -> None:
    marker = _env_module(tmp_path / "src", "evilmod_flag")
    monkeypatch.syspath_prepend(str(tmp_path / "src"))
    preset = tmp_path / "preset.yaml"
    preset.write_text("env: evilmod_flag:Evil-v0\n")
    collect = ["collect", "--episodes", "1", "--max-episode-steps", "2", "--no-progress"]
    try:
        assert main([*collect, "--config", str(preset), "--out", str(tmp_path / "a.h5")]) == 2
        assert f"preset {preset}: the env 'evilmod_flag:Evil-v0'" in capsys.readouterr().err
        assert not marker.exists() and not (tmp_path / "a.h5").exists()
        assert main([*collect, "--env", "evilmod_flag:Evil-v0", "--out", str(tmp_path / "b.h5")]) == 0
        assert marker.exists()
    finally:
        sys.modules.pop("evilmod_flag", None)


# --- presets mean what they say -----------------------------------------------------------------------------
def _parsed(tmp_path: Path, command: str, text: str, *argv: str):
    preset = tmp_path / "preset.yaml"
    preset.write_text(text)
    return apply_preset(build_parser(), [command, "--config", str(preset), *argv])


def test_preset_values_are_read_as_the_flags_would_be(tmp_path) -> None:
    args = _parsed(tmp_path, "finetune", 'cache_features: "no"\nnormalize_obs: "off"\nsubproc: "false"\n'
                   'save_replay_buffer: "yes"\nout: 7\nenv: m2r/EdgeFollow-v0\n')  # fmt: skip
    assert (args.cache_features, args.normalize_obs, args.subproc, args.save_replay_buffer) == (False,) * 3 + (True,)
    assert args.out == "7"
    args = _parsed(tmp_path, "pretrain", "modalities: visual\n", "--out", "x")
    assert args.modalities == ["visual"]
    args = _parsed(tmp_path, "collect", "no_progress: 'on'\nenv: m2r/EdgeFollow-v0\n", "--out", "x.h5")
    assert args.no_progress is True


def test_a_run_config_with_a_text_for_a_switch_is_refused(small_run, tmp_path, capsys) -> None:
    run = tmp_path / "run"
    shutil.copytree(small_run, run)
    config = yaml.safe_load((run / "config.yaml").read_text())
    (run / "config.yaml").write_text(yaml.safe_dump({**config, "normalize_obs": "false"}))
    assert main(["finetune", "--resume", "--out", str(run)]) == 2
    line = one_error(capsys.readouterr().err, "finetune")
    assert "finetune option normalize_obs: expected true or false, got str 'false'" in line


# --- one process per run folder, signals, torn files --------------------------------------------------------
def test_a_run_folder_is_trained_in_by_one_process_at_a_time(tmp_path, capsys) -> None:
    runs = tmp_path / "runs"
    run = runs / "run"
    args = [*shlex.split(SMALL_RUN), "--out", str(run), "--steps", "100000", "--eval-freq", "100000",
            "--save-freq", "100000", "--env-kwargs", '{"max_episode_steps": 5}']  # fmt: skip
    proc = m2r_process(*args, cwd=tmp_path)
    try:
        wait_for(lambda: (run / "status.json").exists(), "the run to start training")
        holder = (run / ".m2r.lock").read_text()
        assert holder.startswith(f"pid {proc.pid}: m2r finetune")
        assert main(["finetune", "--resume", "--out", str(run), "--steps", "4"]) == 2
        line = one_error(capsys.readouterr().err, "finetune")
        assert f"{run} is in use by another process (pid {proc.pid}: m2r finetune" in line
        assert main([*args[:-4], "--overwrite"]) == 2
        assert "is in use by another process" in capsys.readouterr().err
        assert run.is_dir() and (run / "config.yaml").is_file()  # the refused commands removed nothing
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # killed before its first checkpoint
        proc.wait()
    assert (run / ".m2r.lock").exists() and not (run / "model.zip").exists()  # a dead process's lock file
    assert main([*args[:-4]]) == 2
    assert "saved no checkpoint yet; pass --resume to start it again from step 0" in capsys.readouterr().err
    assert main(["finetune", "--resume", "--out", str(run), "--steps", "4"]) == 0  # the stale lock blocks nothing
    err = capsys.readouterr().err
    assert "warning: --resume: " in err and "starting it again from step 0" in err
    assert json.loads((run / "status.json").read_text())["state"] == "done"
    assert (run / "model.zip").is_file() and not (run / ".m2r.lock").exists()
    assert main(["report", str(runs), "--out", str(tmp_path / "report")]) == 0


def test_sigterm_stops_pretraining_with_a_checkpoint_and_one_line(edge_rollouts, tmp_path) -> None:
    out = tmp_path / "pre"
    args = [*shlex.split(PRETRAIN), "--data", str(edge_rollouts), "--out", str(out), "--max-steps", "100000",
            "--ckpt-every", "1", "--val-every", "100000"]  # fmt: skip
    proc = m2r_process(*args, cwd=tmp_path)
    wait_for(lambda: (out / "checkpoints" / "last.ckpt").exists(), "a first checkpoint")
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM, err
    last = err.strip().splitlines()[-1]
    assert last.startswith("m2r pretrain: interrupted: stopped by SIGTERM before the end of the run; ") and (
        "checkpoints/last.ckpt holds it at step " in last and f"--out {out} --resume" in last
    ), last
    assert not (out / "encoder.pt").exists() and not (out / ".m2r.lock").exists()
    step = int(last.split(" at step ")[1].split()[0])
    assert main(["pretrain", "--out", str(out), "--resume", "--max-steps", str(step + 1), "--no-progress-bar"]) == 0
    assert json.loads((out / "summary.json").read_text())["global_step"] == step + 1


def test_a_pretrain_run_stopped_before_its_first_checkpoint_resumes_from_the_start(edge_rollouts, tmp_path, capsys):
    out = tmp_path / "pre"
    out.mkdir()
    config = {"data": str(edge_rollouts), "out": str(out), "max_steps": 2, "lambda_vv": 1.0, "batch_size": 16,
              "val_batch_size": 16, "features_dim": 16, "hidden_dim": 32, "proj_dim": 16}  # fmt: skip
    (out / "config.yaml").write_text(yaml.safe_dump(config))  # what a run killed while validating step 0 leaves
    (out / "csv").mkdir()
    assert main(["pretrain", "--out", str(out), "--resume", "--no-progress-bar"]) == 0
    assert "starting it again from step 0 with its config.yaml" in capsys.readouterr().err
    assert json.loads((out / "summary.json").read_text())["global_step"] == 2


def test_a_torn_last_evaluation_row_is_left_out_on_resume(small_run, tmp_path, capsys) -> None:
    runs = tmp_path / "runs"
    run = runs / "run"
    shutil.copytree(small_run, run)
    text = (run / "eval.csv").read_text()
    (run / "eval.csv").write_text(text + "4.0,-1.2")  # a row cut short
    assert main(["finetune", "--resume", "--out", str(run), "--steps", "8"]) == 0
    err = capsys.readouterr().err
    assert f"warning: {run / 'eval.csv'} line 4: left out its torn last row '4.0,-1.2'" in err
    rows = (run / "eval.csv").read_text().strip().splitlines()
    assert [r.split(",")[0] for r in rows[1:]] == ["0.0", "4.0", "8.0"]
    assert main(["report", str(runs), "--out", str(tmp_path / "report")]) == 0
    (run / "eval.csv").write_text(rows[0] + "\n0.0,-1\n" + "\n".join(rows[2:]) + "\n")  # torn, not last
    assert main(["finetune", "--resume", "--out", str(run), "--steps", "12"]) == 2
    assert f"{run / 'eval.csv'} line 2: expected numbers for all 7 columns" in one_error(
        capsys.readouterr().err, "finetune"
    )


def test_a_run_that_cannot_start_leaves_nothing_behind(small_run, tmp_path) -> None:
    from m2r.rl.train import FinetuneError, finetune

    runs = tmp_path / "runs"
    shutil.copytree(small_run, runs / "done")
    with pytest.raises(FinetuneError, match=r"the replay buffer of --buffer-size 100000000000 needs .* GiB"):
        finetune(env=ENV, algo="sac", obs_mode="state", steps=4, buffer_size=10**11, runs_dir=str(runs))
    assert sorted(p.name for p in runs.iterdir()) == ["done"]  # checked before allocating; the new folder is gone
    assert main(["report", str(runs), "--out", str(tmp_path / "report")]) == 0


def _read_only_folder(path: Path, monkeypatch) -> None:
    """``path`` on a real read-only filesystem (root), else writes there failing as on one."""
    path.mkdir()
    if os.geteuid() == 0 and subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(path)],
                                            capture_output=True).returncode == 0:  # fmt: skip
        return
    import tempfile

    real = tempfile.mkstemp

    def mkstemp(*args, dir=None, **kwargs):
        if dir is not None and Path(dir).resolve() == path.resolve():
            raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(path / "x"))
        return real(*args, dir=dir, **kwargs)

    monkeypatch.setattr(tempfile, "mkstemp", mkstemp)


def test_a_read_only_folder_is_not_reported_as_a_full_disk(tmp_path, monkeypatch, capsys) -> None:
    ro = tmp_path / "ro"
    _read_only_folder(ro, monkeypatch)
    try:
        argv = ["collect", "--env", ENV, "--episodes", "1", "--max-episode-steps", "2", "--out", str(ro / "x.h5"),
                "--no-progress"]  # fmt: skip
        assert main(argv) == 2
        line = one_error(capsys.readouterr().err, "collect")
        assert "Read-only file system: " in line and "write elsewhere, or remount it writable" in line
        assert "space" not in line and "--resume" not in line
    finally:
        subprocess.run(["umount", str(ro)], capture_output=True)


# --- a trained policy on the env's own observations ---------------------------------------------------------
@pytest.fixture(scope="module")
def frozen_run(tmp_path_factory) -> Path:
    """A tiny frozen-encoder SAC run with cached features, stacked 2, normalised."""
    import torch

    from m2r.checkpoint import save_encoder
    from m2r.nn.encoders import MultimodalEncoder

    root = tmp_path_factory.mktemp("frozen")
    torch.manual_seed(0)
    spec = {"tactile": {"in_channels": 1, "image_size": 64}, "visual": {"in_channels": 3, "image_size": 64}}
    encoder = save_encoder(root / "enc.pt", MultimodalEncoder.build(spec, features_dim=8))
    out = root / "run"
    argv = ["finetune", "--env", ENV, "--algo", "sac", "--mode", "frozen", "--encoder", str(encoder), "--steps", "30",
            "--eval-freq", "30", "--eval-episodes", "1", "--env-kwargs", '{"max_episode_steps": 10}',
            "--learning-starts", "10", "--buffer-size", "50", "--batch-size", "8", "--net-arch", "16",
            "--feature-stack", "2", "--normalize-obs", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    return out


def test_load_policy_acts_on_the_envs_own_observations(frozen_run) -> None:
    import gymnasium as gym
    from stable_baselines3 import SAC

    from m2r.rl.loading import load_run_model

    policy = m2r.load_policy(frozen_run)
    model, venv = load_run_model(frozen_run / "model.zip", seed=3)  # the run's own wrapped eval env
    env = gym.make(policy.env_id, **policy.env_kwargs)
    try:
        venv.seed(3)
        expected_obs = venv.reset()
        obs, _ = env.reset(seed=3)
        policy.reset()
        for _ in range(6):  # the feature stack and normalisation carry over from step to step
            action, _ = policy.predict(obs, deterministic=True)
            expected, _ = model.predict(expected_obs, deterministic=True)
            np.testing.assert_allclose(action, expected[0], atol=1e-5)
            obs, *_ = env.step(action)
            expected_obs, *_ = venv.step(expected)
        sb3 = SAC.load(frozen_run / "model.zip", device="cpu")  # what plain SB3 gives: trusted here, m2r's own file
        with pytest.raises(ValueError, match=r"has no 'features'.*use m2r\.load_policy\(run_dir\)\.predict\(obs\)"):
            sb3.predict(obs, deterministic=True)
    finally:
        env.close()
        venv.close()


def test_collect_plays_a_run_policy_on_the_envs_own_observations(frozen_run, tmp_path) -> None:
    import h5py

    out = tmp_path / "played.h5"
    argv = ["collect", "--env", ENV, "--policy", str(frozen_run / "model.zip"), "--deterministic", "--episodes", "2",
            "--max-episode-steps", "6", "--workers", "1", "--no-progress", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    policy = m2r.load_policy(frozen_run / "model.zip")  # a model .zip in the run folder, as collect takes it
    with h5py.File(out) as f:
        for name in ("episode_0", "episode_1"):  # each episode starts with empty stacks
            obs, actions = f[name]["observations"], f[name]["actions"][()]
            assert actions.shape == (6, 2)
            policy.reset()
            for t, recorded in enumerate(actions):
                action, _ = policy.predict({k: obs[k][t] for k in policy.observation_space.spaces})
                np.testing.assert_allclose(recorded, action, atol=1e-5)
