"""Encoder folders (`m2r export`): config.json + model.safetensors + a model card, loaded by m2r.load_encoder."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch

import m2r
from m2r.checkpoint import CheckpointError
from m2r.cli import main
from m2r.export import CARD, CONFIG_JSON, WEIGHTS


def _obs(size: int = 64, seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {"visual": rng.integers(0, 256, (2, size, size, 3), dtype=np.uint8),
            "tactile": rng.integers(0, 256, (2, size, size, 1), dtype=np.uint8)}  # fmt: skip


@pytest.fixture(scope="module")
def exported(tiny_quickstart: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("export") / "edge-encoder"
    assert main(["export", str(tiny_quickstart / "pretrain"), "--out", str(out)]) == 0
    return out


def test_an_exported_pretraining_run_loads_to_the_same_encoder(exported: Path, tiny_quickstart: Path) -> None:
    assert sorted(p.name for p in exported.iterdir()) == sorted([CARD, CONFIG_JSON, WEIGHTS])
    folder, original = m2r.load_encoder(exported), m2r.load_encoder(tiny_quickstart / "pretrain" / "encoder.pt")
    assert torch.equal(folder(_obs()), original(_obs()))
    assert folder.config() == original.config() and not folder.training
    config = json.loads((exported / CONFIG_JSON).read_text())
    assert list(config["encoder"]["modalities"]) == ["visual", "tactile"]  # the features' order
    assert config["training"]["steps"] == 3 and config["loss"]["lambda_vt"] == 1.0
    card = (exported / CARD).read_text()
    assert "| steps | 3 |" in card and "held-out retrieval" in card and "m2r pretrain " in card
    assert "--max-steps 3" in card and "visual (3×64×64)" in card


def test_an_exported_finetune_run_carries_the_trained_encoder(tiny_quickstart: Path, tmp_path: Path) -> None:
    run = next((tiny_quickstart / "runs").glob("*__m2curl_sac__joint__*"))
    assert main(["export", str(run), "--out", str(tmp_path / "joint")]) == 0
    from_zip = m2r.load_encoder(run / "model.zip")
    assert torch.equal(m2r.load_encoder(tmp_path / "joint")(_obs()), from_zip(_obs()))
    assert "m2r finetune --algo m2curl_sac" in (tmp_path / "joint" / CARD).read_text()


def test_save_and_from_pretrained_round_trip(exported: Path, tmp_path: Path) -> None:
    from m2r.nn.encoders import MultimodalEncoder

    encoder = MultimodalEncoder.from_pretrained(exported)
    encoder.save_pretrained(tmp_path / "again")
    assert torch.equal(MultimodalEncoder.from_pretrained(tmp_path / "again")(_obs()), encoder(_obs()))


def test_the_folder_drives_plain_sb3_sac_through_m2r_extractor(exported: Path) -> None:
    from stable_baselines3 import SAC

    env = gym.make("m2r/EdgeFollow-v0", obs_mode="visuotactile", image_size=64, max_episode_steps=10)
    kwargs = dict(features_extractor_class=m2r.rl.M2RExtractor,
                  features_extractor_kwargs=dict(encoder=str(exported), freeze=True), net_arch=[16, 16])  # fmt: skip
    model = SAC("MultiInputPolicy", env, policy_kwargs=kwargs, buffer_size=50, learning_starts=5, batch_size=4,
                seed=0, device="cpu")  # fmt: skip
    before = {k: v.clone() for k, v in model.actor.features_extractor.encoder.state_dict().items()}
    model.learn(12)
    after = model.actor.features_extractor.encoder.state_dict()
    assert all(torch.equal(before[k], after[k]) for k in before)  # frozen
    assert torch.equal(after["encoders.visual.trunk.0.weight"], m2r.load_encoder(exported).state_dict()[
        "encoders.visual.trunk.0.weight"])  # fmt: skip
    obs, _ = env.reset(seed=0)
    action, _ = model.predict(obs, deterministic=True)
    assert action.shape == (2,) and np.all(np.abs(action) <= 1)
    env.close()


def test_a_config_that_does_not_fit_the_weights_is_one_clear_line(exported: Path, tmp_path: Path) -> None:
    bad = tmp_path / "bad"
    shutil.copytree(exported, bad)
    config = json.loads((bad / CONFIG_JSON).read_text())
    config["encoder"]["modalities"]["visual"]["in_channels"] = 9
    config["encoder"]["modalities"]["visual"]["mean"] = config["encoder"]["modalities"]["visual"]["std"] = [0.5] * 9
    (bad / CONFIG_JSON).write_text(json.dumps(config))
    with pytest.raises(CheckpointError, match=r"model.safetensors does not match config.json: .*shape") as err:
        m2r.load_encoder(bad)
    assert "\n" not in str(err.value)
    (bad / CONFIG_JSON).write_text(json.dumps({**config, "format": "something-else"}))
    with pytest.raises(CheckpointError, match="expected 'm2r-encoder-folder'"):
        m2r.load_encoder(bad)
    (bad / CONFIG_JSON).write_text((exported / CONFIG_JSON).read_text())
    (bad / WEIGHTS).write_bytes(b"not safetensors")
    with pytest.raises(CheckpointError, match="not a readable safetensors file"):
        m2r.load_encoder(bad)
    (bad / WEIGHTS).unlink()
    with pytest.raises(CheckpointError, match=r"no model\.safetensors"):
        m2r.load_encoder(bad)
    with pytest.raises(CheckpointError, match=r"a folder without config\.json"):
        m2r.load_encoder(tmp_path)


def test_an_observation_that_does_not_fit_is_refused(exported: Path) -> None:
    space = gym.spaces.Dict({"visual": gym.spaces.Box(0, 255, (3, 32, 32), np.uint8),
                             "tactile": gym.spaces.Box(0, 255, (1, 32, 32), np.uint8)})  # fmt: skip
    with pytest.raises(Exception, match="expects"):
        m2r.rl.M2RExtractor(space, encoder=str(exported))
    with pytest.raises(KeyError, match="observation lacks modality"):
        m2r.load_encoder(exported)({"visual": _obs()["visual"]})


def test_export_refuses_what_it_cannot_export(tmp_path: Path, exported: Path, capsys) -> None:
    assert main(["export", str(tmp_path), "--out", str(tmp_path / "x")]) == 2
    assert "expected a run folder with encoder.pt" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
    assert main(["export", str(exported), "--out", str(exported)]) == 2  # not empty, no --overwrite
    assert "exists and is not empty" in capsys.readouterr().err
    assert m2r.load_encoder(exported) is not None  # untouched
