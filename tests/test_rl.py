"""RL stage: every algorithm and mode trains briefly on a real task, saves, loads, evaluates."""

from __future__ import annotations

import csv
import json
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml
from stable_baselines3.common.preprocessing import preprocess_obs

import m2r
from m2r.checkpoint import save_encoder
from m2r.cli import main
from m2r.nn.encoders import MultimodalEncoder
from m2r.rl import M2RPPO, M2RSAC, M2RExtractor
from m2r.rl.auxiliary import ImageShift, contrastive_loss
from m2r.rl.build import extractors, make_run_env
from m2r.rl.loading import load_model
from m2r.run_folder import TB_DIR, read_eval_csv
from m2r.scores import expert_score

ENV = "m2r/EdgeFollow-v0"
TINY = ["--image-size", "64", "--features-dim", "32", "--net-arch", "32 32", "--hidden-dim", "64", "--proj-dim", "16",
        "--eval-episodes", "1", "--env-kwargs", '{"max_episode_steps": 40}', "--batch-size", "16"]  # fmt: skip
SAC_TINY = ["--learning-starts", "60", "--buffer-size", "500"]
PPO_TINY = ["--n-steps", "64", "--n-epochs", "2"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("runs")


@pytest.fixture(scope="module")
def encoder_ckpt(tmp_path_factory) -> Path:
    """A real m2r encoder export for visuotactile 64x64 observations."""
    torch.manual_seed(0)
    enc = MultimodalEncoder.build(
        {"tactile": {"in_channels": 1, "image_size": 64}, "visual": {"in_channels": 3, "image_size": 64}},
        features_dim=32,
    )
    return save_encoder(tmp_path_factory.mktemp("enc") / "encoder.pt", enc)


def finetune(runs: Path, algo: str, *extra: str, steps: int = 160, seed: int = 0) -> Path:
    family = SAC_TINY if algo.endswith("sac") else PPO_TINY
    args = ["finetune", "--env", ENV, "--algo", algo, "--steps", str(steps), "--eval-freq", "80", "--seed", str(seed),
            "--runs-dir", str(runs), *TINY, *family, *extra]  # fmt: skip
    assert main(args) == 0
    cfg_mode = next((extra[i + 1] for i, a in enumerate(extra) if a == "--mode"), None)
    mode = cfg_mode or ("joint" if algo.startswith("m2curl") else ("finetune" if "--encoder" in extra else "scratch"))
    obs = next((extra[i + 1] for i, a in enumerate(extra) if a == "--obs-mode"), "visuotactile")
    return runs / f"m2r-EdgeFollow-v0__{algo}__{mode}__{obs}__s{seed}"


def _load(run: Path):
    """The run's model as m2r loads it: rebuilt from config.yaml, tensors from model.zip (no pickle)."""
    cfg = yaml.safe_load((run / "config.yaml").read_text())
    env = make_run_env(cfg, run, 1, 0, subproc=False, training=False)
    model = load_model(run / "model.zip", env, cfg, device="cpu")
    assert isinstance(model, M2RSAC if cfg["algo"].endswith("sac") else M2RPPO)
    env.close()
    return model, cfg


def _check_run(run: Path, steps: int = 160) -> None:
    status = json.loads((run / "status.json").read_text())
    assert status["state"] == "done"
    done = status["timesteps"]
    assert steps <= done < steps + 64  # PPO finishes its last rollout of n_steps
    rows = (run / "eval.csv").read_text().strip().splitlines()
    assert rows[0] == "timesteps,mean_return,std_return,mean_length,success_rate,score,wall_clock"
    clock = [float(r.split(",")[-1]) for r in rows[1:]]
    assert clock == sorted(clock) and clock[0] >= 0
    timesteps = [float(r.split(",")[0]) for r in rows[1:]]
    assert timesteps[0] == 0 and timesteps[-1] == done and timesteps == sorted(set(timesteps))
    _check_episodes(run)
    model, cfg = _load(run)
    assert model.num_timesteps == done
    env = make_run_env(cfg, run, 1, 0, subproc=False)
    action, _ = model.predict(env.reset(), deterministic=True)
    assert action.shape == (1, 2) and np.all(np.abs(action) <= 1)
    env.close()


def _check_episodes(run: Path) -> None:
    """eval_episodes.csv holds each evaluation's episodes, once, and they average to its eval.csv row."""
    evals = read_eval_csv(run / "eval.csv")
    episodes = read_eval_csv(run / "eval_episodes.csv")
    assert (run / "eval_episodes.csv").read_text().splitlines()[0] == "timesteps,episode,return,length,success"
    for row in evals:
        mine = [e for e in episodes if e["timesteps"] == row["timesteps"]]
        assert [e["episode"] for e in mine] == list(range(len(mine))) and mine
        assert np.mean([e["return"] for e in mine]) == pytest.approx(row["mean_return"])
        assert np.std([e["return"] for e in mine]) == pytest.approx(row["std_return"])
        assert np.mean([e["length"] for e in mine]) == pytest.approx(row["mean_length"])
        assert np.mean([e["success"] for e in mine]) == pytest.approx(row["success_rate"])
    assert {e["timesteps"] for e in episodes} == {r["timesteps"] for r in evals}  # no episodes of a dropped evaluation


def test_a_resume_drops_the_evaluations_and_episodes_after_its_checkpoint(tmp_path) -> None:
    from m2r.run_folder import EPISODE_COLUMNS, drop_evaluations_after, write_eval_csv

    write_eval_csv(tmp_path / "eval.csv", [{"timesteps": t, "mean_return": -t} for t in (0, 60, 120)])
    episodes = [{"timesteps": t, "episode": i, "return": -t - i} for t in (0, 60, 120) for i in range(2)]
    write_eval_csv(tmp_path / "eval_episodes.csv", episodes, EPISODE_COLUMNS)
    drop_evaluations_after(tmp_path, 60)
    assert [r["timesteps"] for r in read_eval_csv(tmp_path / "eval.csv")] == [0, 60]
    kept = read_eval_csv(tmp_path / "eval_episodes.csv")
    assert [(e["timesteps"], e["episode"], e["return"]) for e in kept] == [(0, 0, 0), (0, 1, -1), (60, 0, -60),
                                                                          (60, 1, -61)]  # fmt: skip
    assert np.isnan(kept[0]["success"])  # a column the rows lack is written as nan, not dropped
    drop_evaluations_after(tmp_path / "none", 0)  # a run without evaluations yet: nothing to do


def test_same_seed_same_run_other_seed_other_run(tmp_path) -> None:
    """A run is a function of its command and seed: M2CURL's random shifts, the sampled actions and the envs all
    draw from the seed, so the same command gives the same evaluations, episode by episode."""
    returns = {}
    for name, seed in (("a", 5), ("b", 5), ("c", 6)):
        run = finetune(tmp_path / name, "m2curl_ppo", seed=seed, steps=128)
        returns[name] = [(e["timesteps"], e["return"]) for e in read_eval_csv(run / "eval_episodes.csv")]
    assert len(returns["a"]) == 3 and returns["a"] == returns["b"]
    assert [r for _, r in returns["a"][1:]] != [r for _, r in returns["c"][1:]]


@pytest.mark.parametrize("algo", ["sac", "ppo", "rad_sac", "rad_ppo"])
def test_scratch_baselines_train_save_load_evaluate(runs, algo) -> None:
    run = finetune(runs, algo)
    _check_run(run)
    if algo.startswith("rad"):  # the default shifts at 64 px: visual 4 (--shift-padding), tactile 64 / 64
        assert _load(run)[0].augmentation.padding == {"visual": 4, "tactile": 1}


def test_target_entropy_reaches_sac_and_its_saved_model(tmp_path) -> None:
    """--target-entropy sets what SAC tunes its temperature toward; unset, SB3's minus the action dimension."""
    run = finetune(tmp_path, "sac", "--obs-mode", "state", "--target-entropy", "-4", steps=80)
    model, cfg = _load(run)
    assert cfg["target_entropy"] == -4.0 and model.target_entropy == -4.0
    model, cfg = _load(finetune(tmp_path, "sac", "--obs-mode", "state", seed=1, steps=80))
    assert cfg["target_entropy"] is None and model.target_entropy == -2.0  # EdgeFollow: 2 actions


def test_tactile_shift_is_its_own_option(runs) -> None:
    run = finetune(runs, "m2curl_ppo", "--shift-padding", "3", "--tactile-shift-padding", "2", seed=3, steps=64)
    model, cfg = _load(run)
    assert cfg["tactile_shift_padding"] == 2 and model.augmentation.padding == {"visual": 3, "tactile": 2}


@pytest.mark.parametrize("algo", ["sac", "ppo"])
def test_state_baselines(runs, algo) -> None:
    _check_run(finetune(runs, algo, "--obs-mode", "state"))


@pytest.mark.parametrize("algo", ["m2curl_sac", "m2curl_ppo"])
def test_m2curl_joint_from_scratch_and_from_checkpoint(runs, encoder_ckpt, algo) -> None:
    _check_run(finetune(runs, algo))
    model, _ = _load(finetune(runs, algo, "--encoder", str(encoder_ckpt), seed=1))
    assert model.m2curl is not None and model.m2curl.encoder is extractors(model)[0].encoder


def _encoder_states(model) -> list[dict[str, torch.Tensor]]:
    return [e.encoder.state_dict() for e in extractors(model)]


@pytest.mark.parametrize("algo", ["sac", "ppo", "rad_sac", "rad_ppo"])
def test_frozen_encoders_stay_bit_identical(runs, encoder_ckpt, algo) -> None:
    """Without feature caching: every extractor (SAC: actor, critic, target) keeps the checkpoint."""
    reference = m2r.load_encoder(encoder_ckpt).state_dict()
    run = finetune(runs, algo, "--mode", "frozen", "--encoder", str(encoder_ckpt), "--no-cache-features")
    _check_run(run)
    model, _ = _load(run)
    states = _encoder_states(model)
    assert len(states) == (3 if algo.endswith("sac") else 1)
    for state in states:
        for key, value in reference.items():
            assert torch.equal(state[key], value), key
    assert all(not e.encoder.training for e in extractors(model))


@pytest.mark.parametrize("algo", ["sac", "ppo"])
def test_frozen_with_cached_features(runs, encoder_ckpt, algo, tmp_path) -> None:
    """The default frozen path: the env encodes once; the run keeps the encoder; eval and load work."""
    reference = m2r.load_encoder(encoder_ckpt).state_dict()
    run = finetune(runs, algo, "--mode", "frozen", "--encoder", str(encoder_ckpt), seed=5)
    _check_run(run)
    model, _ = _load(run)
    assert list(model.observation_space.spaces) == ["features"]
    assert all(e.encoder is None for e in extractors(model))  # the policy holds no encoder copy
    for loaded in (m2r.load_encoder(run / "encoder.pt"), m2r.load_encoder(run / "model.zip")):
        for key, value in reference.items():
            assert torch.equal(loaded.state_dict()[key], value), key
    gif = tmp_path / "frozen.gif"
    assert main(["eval", str(run / "model.zip"), "--episodes", "2", "--gif", str(gif)]) == 0
    assert gif.stat().st_size > 0


def test_frozen_features_beside_the_extended_feature(runs, encoder_ckpt, capsys) -> None:
    """ObjectPush with Tactile Gym 2's extended feature: the vector passes the frozen encoder by, is
    normalised with the features, and `m2r eval` replays the run's own last evaluation."""
    args = ["finetune", "--env", "m2r/ObjectPush-v0", "--algo", "sac", "--mode", "frozen",
            "--encoder", str(encoder_ckpt), "--obs-mode", "visuotactile_and_feature", "--normalize-obs",
            "--steps", "160", "--eval-freq", "80", "--seed", "0",
            "--runs-dir", str(runs), *TINY, *SAC_TINY]  # fmt: skip
    assert main(args) == 0
    run = runs / "m2r-ObjectPush-v0__sac__frozen__visuotactile_and_feature__s0"
    model, _ = _load(run)
    assert dict(model.observation_space.spaces) == {
        "extended_feature": gym.spaces.Box(-np.inf, np.inf, (12,), np.float32),
        "features": gym.spaces.Box(-np.inf, np.inf, (64,), np.float32),
    }
    assert extractors(model)[0].features_dim == 12 + 64
    stats = json.loads((run / "vecnormalize.json").read_text())
    assert sorted(stats["norm_obs_keys"]) == ["extended_feature", "features"]
    last = (run / "eval.csv").read_text().strip().splitlines()[-1].split(",")
    capsys.readouterr()
    assert main(["eval", str(run / "model.zip"), "--episodes", "1", "--seed", "10000"]) == 0
    assert f"return {float(last[1]):.2f}" in capsys.readouterr().out


@pytest.mark.parametrize("algo", ["sac", "ppo"])
def test_finetune_changes_the_encoder(runs, encoder_ckpt, algo) -> None:
    reference = m2r.load_encoder(encoder_ckpt).state_dict()
    run = finetune(runs, algo, "--mode", "finetune", "--encoder", str(encoder_ckpt))
    _check_run(run)
    model, _ = _load(run)
    actor_state = _encoder_states(model)[0]
    changed = [k for k, v in reference.items() if k.endswith("weight") and not torch.equal(actor_state[k], v)]
    assert changed, "no encoder weight moved under the RL loss"


def test_sb3_zip_features_equal_load_encoder(runs) -> None:
    run = runs / "m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__s0"
    if not run.exists():
        run = finetune(runs, "m2curl_sac")
    model, _ = _load(run)
    encoder = m2r.load_encoder(run / "model.zip")
    assert encoder.features_dim == 64
    env = gym.make(ENV, obs_mode="visuotactile", image_size=64)
    obs, _ = env.reset(seed=3)
    tensor, _ = model.policy.obs_to_tensor(obs)  # what SB3 feeds its extractor: transposed, then /255
    with torch.no_grad():
        sb3 = model.actor.features_extractor(preprocess_obs(tensor, model.observation_space, normalize_images=True))
        ours = encoder(obs).unsqueeze(0)  # uint8 HWC straight from the env
    torch.testing.assert_close(sb3, ours, rtol=1e-5, atol=1e-6)


def test_joint_contrastive_loss_falls_on_a_fixed_batch(runs) -> None:
    run = finetune(runs, "m2curl_sac", "--beta", "1.0", "--learning-rate", "0.001", seed=2, steps=120)
    model, _ = _load(run)
    env = gym.make(ENV, obs_mode="visuotactile", image_size=64)
    obs = []
    for seed in range(4):
        o, _ = env.reset(seed=seed)
        obs.append(o)
        for _ in range(3):
            o, *_ = env.step(env.action_space.sample())
            obs.append(o)
    batch = {k: torch.as_tensor(np.stack([o[k] for o in obs])).permute(0, 3, 1, 2) for k in obs[0]}

    def fixed_loss() -> float:
        shift = ImageShift(model.image_keys, 4, seed=0)  # the same two views every time
        with torch.no_grad():
            return contrastive_loss(model.m2curl, shift(batch), shift(batch), model.image_keys)["total"].item()

    before = fixed_loss()
    # contrastive steps on that batch through the actor's optimizer, as the joint update takes them
    shift = ImageShift(model.image_keys, 4, seed=1)
    for _ in range(60):
        loss = contrastive_loss(model.m2curl, shift(batch), shift(batch), model.image_keys)["total"]
        model.actor.optimizer.zero_grad()
        loss.backward()
        model.actor.optimizer.step()
        model.m2curl.momentum_update()
    after = fixed_loss()
    assert after < 0.8 * before, (before, after)  # measured: 10.06 -> 6.81


def test_hand_built_sb3_ppo_with_m2r_extractor(encoder_ckpt) -> None:
    from stable_baselines3 import PPO

    env = gym.make(ENV, obs_mode="visuotactile", image_size=64, max_episode_steps=30)
    model = PPO(
        "MultiInputPolicy", env, n_steps=32, batch_size=16, n_epochs=1, seed=0, device="cpu",
        policy_kwargs=dict(features_extractor_class=M2RExtractor,
                           features_extractor_kwargs=dict(encoder=str(encoder_ckpt), freeze=True)),
    )  # fmt: skip
    reference = m2r.load_encoder(encoder_ckpt).state_dict()
    for key, value in reference.items():  # survived PPO's orthogonal init
        assert torch.equal(model.policy.features_extractor.encoder.state_dict()[key], value), key
    model.learn(64)
    for key, value in reference.items():
        assert torch.equal(model.policy.features_extractor.encoder.state_dict()[key], value), key


@pytest.mark.parametrize(
    "extra, match",
    [
        (["--algo", "sac", "--mode", "joint"], "joint mode"),
        (["--algo", "m2curl_sac", "--mode", "frozen"], "joint mode"),
        (["--algo", "sac", "--mode", "frozen"], "needs --encoder"),
        (["--algo", "rad_sac", "--obs-mode", "state"], "state observations"),
    ],
)
def test_bad_combinations_are_clear_errors(tmp_path, capsys, extra, match) -> None:
    assert main(["finetune", "--env", ENV, "--runs-dir", str(tmp_path), *extra]) == 2
    assert match in capsys.readouterr().err  # input errors: one line on stderr (m2r.cli.main)


def test_eval_of_a_many_env_ppo_run_is_quiet(runs, capsys) -> None:
    """A PPO run of 2 envs whose batch is both envs' rollout: `m2r eval` plays it on one env without SB3's
    warning that one env's rollout is smaller than the batch (evaluation never fills a rollout)."""
    run = finetune(runs, "ppo", "--obs-mode", "state", "--n-envs", "2", "--no-subproc", "--n-steps", "32",
                   "--batch-size", "64", seed=7)  # fmt: skip
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert main(["eval", str(run / "model.zip"), "--episodes", "1"]) == 0
    assert not [str(w.message) for w in caught if "mini-batch" in str(w.message)]
    assert "1 episodes: return" in capsys.readouterr().out


@pytest.mark.parametrize("algo", ["sac", "ppo"])
def test_normalization_round_trip(runs, algo, capsys, tmp_path) -> None:
    """Train with VecNormalize and a reward scale → save → `m2r eval` replays the run's own last evaluation."""
    extra = ("--obs-mode", "state", "--normalize-obs", "--normalize-reward", "--reward-scale", "10")
    run = finetune(runs, algo, *extra, seed=5)
    stats = json.loads((run / "vecnormalize.json").read_text())
    assert stats["norm_obs_keys"] == ["state"] and stats["obs_rms"]["state"]["count"] > 100
    last = (run / "eval.csv").read_text().strip().splitlines()[-1].split(",")
    capsys.readouterr()
    assert main(["eval", str(run / "model.zip"), "--episodes", "1", "--seed", "10005"]) == 0
    printed = capsys.readouterr().out
    assert f"return {float(last[1]):.2f}" in printed  # eval.csv has raw (unscaled) returns, so does m2r eval
    score = expert_score(ENV, float(last[1]))
    assert f"score {score:.2f}" in printed and float(last[5]) == pytest.approx(score)

    # --csv: the same episode as a row of eval_episodes.csv; an existing file is kept without --overwrite
    episodes = tmp_path / "more" / "episodes.csv"
    args = ["eval", str(run / "model.zip"), "--episodes", "1", "--seed", "10005", "--csv", str(episodes)]
    assert main(args) == 0
    (row,) = read_eval_csv(episodes)
    assert row["timesteps"] == float(last[0]) and row["episode"] == 0
    assert row["return"] == pytest.approx(float(last[1])) and row["length"] == pytest.approx(float(last[3]))
    assert episodes.read_text().splitlines()[0] == "timesteps,episode,return,length,success"
    before = episodes.read_bytes()
    capsys.readouterr()
    assert main([*args[:-2], "--episodes", "2", "--csv", str(episodes)]) == 2
    assert "--overwrite" in capsys.readouterr().err and episodes.read_bytes() == before
    assert main([*args, "--overwrite"]) == 0 and episodes.read_bytes() == before

    # the saved statistics are what the loaded model's observations go through
    model, cfg = _load(run)
    env = make_run_env(cfg, run, 1, 0, subproc=False, training=False)
    raw = env.venv.reset()
    mean, var = (np.asarray(stats["obs_rms"]["state"][k]) for k in ("mean", "var"))
    by_hand = np.clip((raw["state"] - mean) / np.sqrt(var + stats["epsilon"]), -stats["clip_obs"], stats["clip_obs"])
    np.testing.assert_allclose(env.normalize_obs(raw)["state"], by_hand, rtol=1e-5, atol=1e-6)
    with_stats = model.predict({"state": by_hand.astype(np.float32)}, deterministic=True)[0]
    assert np.array_equal(with_stats, model.predict(env.normalize_obs(raw), deterministic=True)[0])
    env.close()


def test_stop_at_score_ends_training_at_the_evaluation_that_reached_it(runs) -> None:
    # every score is above -1e9: the evaluation at step 0 reaches it, so training ends after one env step
    run = finetune(runs, "sac", "--obs-mode", "state", "--stop-at-score=-1e9", seed=7)
    status = json.loads((run / "status.json").read_text())
    assert status["state"] == "done" and status["timesteps"] == 1
    rows = (run / "eval.csv").read_text().strip().splitlines()[1:]
    assert [float(r.split(",")[0]) for r in rows] == [0.0, 1.0]


def _update_rows(run: Path) -> list[dict[str, str]]:
    """The progress.csv rows that log a PPO update."""
    with open(run / TB_DIR / "progress.csv") as fh:
        return [r for r in csv.DictReader(fh) if r.get("train/approx_kl")]


def _learning_rates(run: Path) -> list[float]:
    """The learning rate of each PPO update, as SB3 logged it in the run's progress.csv."""
    return [float(r["train/learning_rate"]) for r in _update_rows(run)]


def test_linear_lr_schedule_falls_to_zero_at_steps_and_carries_on_after_a_resume(tmp_path) -> None:
    from m2r.errors import InputError
    from m2r.rl.train import finetune as train

    args = ["finetune", "--env", ENV, "--algo", "ppo", "--obs-mode", "state", "--eval-freq", "128",
            "--eval-episodes", "1", "--env-kwargs", '{"max_episode_steps": 40}', "--n-steps", "64", "--n-epochs", "1",
            "--batch-size", "32", "--learning-rate", "0.001"]  # fmt: skip
    assert main([*args, "--steps", "256", "--out", str(tmp_path / "constant")]) == 0
    assert main([*args, "--steps", "256", "--lr-schedule", "linear", "--out", str(tmp_path / "linear")]) == 0
    # updates after 64, 128, 192 and 256 steps (the last one's rate is trained with but never logged)
    assert _learning_rates(tmp_path / "constant") == pytest.approx([1e-3] * 3)
    assert _learning_rates(tmp_path / "linear") == pytest.approx([7.5e-4, 5e-4, 2.5e-4])
    assert yaml.safe_load((tmp_path / "linear" / "config.yaml").read_text())["lr_schedule"] == "linear"
    # resumed to a new target, the rate follows the steps done against that target, not a fresh line; progress.csv
    # keeps the rows before the resume (SB3's own CSV writer would start it afresh)
    assert main(["finetune", "--out", str(tmp_path / "linear"), "--resume", "--steps", "512"]) == 0
    before, after = [7.5e-4, 5e-4, 2.5e-4], [3.75e-4, 2.5e-4, 1.25e-4]  # 64, 128, 192 of 256; 320, 384, 448 of 512
    assert _learning_rates(tmp_path / "linear") == pytest.approx(before + after)
    with open(tmp_path / "linear" / TB_DIR / "progress.csv") as fh:
        assert [float(r["time/total_timesteps"]) for r in csv.DictReader(fh)] == [64 * i for i in range(1, 9)]
    with pytest.raises(InputError, match="--lr-schedule: expected one of constant, linear, got 'cosine'"):
        train(env=ENV, algo="ppo", obs_mode="state", lr_schedule="cosine", out=str(tmp_path / "bad"))
    assert not (tmp_path / "bad").exists()


def test_shape_per_goal_needs_shape_reward(tmp_path) -> None:
    from m2r.errors import InputError
    from m2r.rl.train import finetune as train

    with pytest.raises(InputError, match="--shape-per-goal changes how --shape-reward shapes; expected --shape-reward"):
        train(env=ENV, algo="ppo", obs_mode="state", shape_per_goal=True, out=str(tmp_path / "bad"))
    assert not (tmp_path / "bad").exists()


def test_a_resumed_progress_csv_drops_the_rows_after_its_checkpoint_and_appends(tmp_path) -> None:
    from m2r.rl.training_log import training_logger

    progress = tmp_path / "tb" / "progress.csv"
    progress.parent.mkdir()
    progress.write_text('time/total_timesteps,train/loss\n64,0.5\n128,"0.25"\n192,0.125\n')  # logged past 128
    logger = training_logger(tmp_path / "tb", resumed_at=128)
    logger.record("time/total_timesteps", 192)
    logger.record("train/loss", 0.75)
    logger.record("train/approx_kl", 0.01)  # a key the old rows lack: SB3 pads them
    logger.dump(192)
    logger.record("time/total_timesteps", 256)
    logger.dump(256)
    logger.close()
    with open(progress) as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:2] == ["time/total_timesteps", "train/loss"] and rows[0][2] == "train/approx_kl"
    assert rows[1:] == [["64", "0.5", ""], ["128", "0.25", ""], ["192", "0.75", "0.01"], ["256", "", ""]]
    assert any(p.name.startswith("events.out.tfevents") for p in progress.parent.iterdir())
    training_logger(tmp_path / "fresh", resumed_at=0).close()  # a resume without a progress.csv starts one
    assert (tmp_path / "fresh" / "progress.csv").read_text() == ""


@pytest.mark.parametrize("algo", ["rad_ppo", "m2curl_ppo", "ppo"])
def test_a_kl_cap_reads_the_policy_change_on_the_rollouts_own_observations(runs, algo) -> None:
    """Shifted minibatches against unshifted old log-probabilities have a large KL before any step; the cap must not
    read it, or an augmented run stops every update at its first minibatch without a step."""
    run = finetune(runs, algo, "--target-kl", "1e-9", seed=7, steps=192)
    rows = _update_rows(run)
    assert len(rows) == 2  # updates after 64, 128 and 192 steps; SB3 logs the last one at the next rollout
    assert all(r["train/loss"] for r in rows)  # the first minibatch (the rollout's own policy) always steps
    assert [float(r["train/n_updates"]) for r in rows] == [1, 2]  # and the cap ends each update in its first epoch
    if algo == "ppo":
        assert not any(r.get("train/rollout_kl") for r in rows)  # no augmentation: the surrogate's KL is the one
    else:
        assert all(float(r["train/rollout_kl"]) >= 0 for r in rows)


def test_vecnormalize_file_errors_name_the_file(tmp_path) -> None:
    from m2r.rl.envs import make_vec_env
    from m2r.rl.normalize import load_normalization, wrap_normalization
    from m2r.run_folder import NORMALIZE_FILE

    venv = wrap_normalization(make_vec_env(ENV, {"obs_mode": "state"}, 1, 0, subproc=False),
                              {"normalize_obs": True}, training=False)  # fmt: skip
    bad = tmp_path / NORMALIZE_FILE
    bad.write_text('{"format": "m2r-vecnormalize", "obs_rms": {"state": {"mean": [0, 1], "var": [1, 1], '
                   '"count": 3}}, "ret_rms": {"mean": 0, "var": 1, "count": 1}}')  # fmt: skip
    with pytest.raises(ValueError, match=r"vecnormalize.json: not a valid .*state has shape \(2,\), expected \(14,\)"):
        load_normalization(venv, bad)
    bad.write_text("{truncated")
    with pytest.raises(ValueError, match=r"vecnormalize.json: not a valid"):
        load_normalization(venv, bad)
    venv.close()


def test_existing_run_is_never_overwritten_silently(runs, capsys) -> None:
    run = runs / "m2r-EdgeFollow-v0__sac__scratch__visuotactile__s0"
    if not run.exists():
        finetune(runs, "sac")
    before = (run / "eval.csv").read_text()
    assert main(["finetune", "--env", ENV, "--algo", "sac", "--runs-dir", str(runs)]) == 2
    assert "already holds a run" in capsys.readouterr().err
    assert (run / "eval.csv").read_text() == before


def test_report_on_test_runs(runs, tmp_path) -> None:
    if not any(runs.iterdir()):
        finetune(runs, "m2curl_sac")
        finetune(runs, "sac")
    out = tmp_path / "report"
    assert main(["report", str(runs), "--out", str(out), "--milestones", "80", "160"]) == 0
    assert (out / "report.md").exists() and (out / "report.csv").exists()
    pngs = list(out.glob("*.png"))
    assert pngs and all(p.stat().st_size > 1000 for p in pngs)


def test_final_episodes_are_the_fresh_episodes_m2r_eval_plays(tmp_path) -> None:
    """``--final-episodes N``: after its last step the run plays N fresh episodes as ``m2r eval --episodes N
    --csv`` does (the saved model, seed 12345), into eval_N_episodes.csv, before it is marked done."""
    run = tmp_path / "run"
    args = ["finetune", "--env", ENV, "--algo", "ppo", "--obs-mode", "state", "--steps", "64", "--eval-freq", "64",
            "--final-episodes", "3", "--out", str(run), *TINY, *PPO_TINY]  # fmt: skip
    assert main(args) == 0
    rows = read_eval_csv(run / "eval_3_episodes.csv")
    assert [r["episode"] for r in rows] == [0, 1, 2] and {r["timesteps"] for r in rows} == {64.0}
    assert json.loads((run / "status.json").read_text())["state"] == "done"
    assert yaml.safe_load((run / "config.yaml").read_text())["final_episodes"] == 3
    assert main(["eval", str(run / "model.zip"), "--episodes", "3", "--csv", str(tmp_path / "again.csv")]) == 0
    assert (tmp_path / "again.csv").read_text() == (run / "eval_3_episodes.csv").read_text()
