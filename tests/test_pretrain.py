"""``m2r pretrain`` end to end on a small real dataset: learning, logs, exports, exact resume."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
import warnings
from pathlib import Path

import pytest
import torch
import yaml

import m2r
import m2r.envs
from m2r.cli import main
from m2r.errors import M2RWarning
from m2r.pretrain import M2CURLModule
from m2r.settings import M2CURLSettings

ROOT = Path(__file__).resolve().parents[1]
TINY = [
    "--features-dim", "32", "--hidden-dim", "128", "--proj-dim", "32",
    "--batch-size", "32", "--val-batch-size", "32", "--val-fraction", "0.25",
    "--no-progress-bar", "--log-every-n-steps", "10",
]  # fmt: skip


def _pretrain(data: Path, out: Path, *extra: str) -> dict:
    argv = ["pretrain", "--config", str(ROOT / "pretrain/default.yaml"), "--data", str(data), "--out", str(out)]
    assert main([*argv, *TINY, *extra]) == 0
    return json.loads((out / "summary.json").read_text())


@pytest.fixture(scope="module")
def run(edge_rollouts: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("pretrain") / "edge"
    return out, _pretrain(edge_rollouts, out, "--max-steps", "60", "--val-every", "30", "--momentum", "0.9")


def test_pretraining_lowers_the_loss_and_beats_chance_at_retrieval(run):
    _, summary = run
    initial, final = summary["initial"], summary["final"]
    assert summary["global_step"] == 60
    assert final["val/loss"] < initial["val/loss"] - 1.0
    chance = final["val/retrieval_chance"]
    assert chance == pytest.approx(1 / 32)
    for key in ("val/retrieval_v2t", "val/retrieval_t2v"):
        assert final[key] > max(2 * chance, initial[key]), key


def test_run_folder_has_logs_config_checkpoint_and_export(run):
    out, _ = run
    rows = list(csv.DictReader((out / "csv" / "version_0" / "metrics.csv").open()))
    columns = set(rows[0])
    for term in ("vv", "tt", "vt", "tv"):
        assert f"train/loss_{term}" in columns and f"val/loss_{term}" in columns
    assert {"train/loss", "lr-AdamW", "val/retrieval_v2t", "val/retrieval_t2v"} <= columns
    assert list((out / "tensorboard" / "version_0").glob("events.out.tfevents.*"))
    config = (out / "config.yaml").read_text()
    assert "lambda_vt: 1.0" in config and "shift_padding: 4" in config and "tactile_shift_padding: 1" in config
    ckpt = torch.load(out / "checkpoints" / "last.ckpt", weights_only=True)  # primitives only
    assert ckpt["global_step"] == 60 and ckpt["hyper_parameters"]["temperature"] == 0.1


def test_export_and_lightning_checkpoint_load_to_the_trained_encoder(run, edge_rollouts):
    from m2r.data import FrameDataset

    out, _ = run
    hparams = torch.load(out / "checkpoints" / "last.ckpt", weights_only=True)["hyper_parameters"]
    module = M2CURLModule(**hparams)
    # the CLI stores the default shifts it resolved (64 px: visual 64 / 16, tactile 64 / 64)
    assert (hparams["shift_padding"], hparams["tactile_shift_padding"]) == (4, 1)
    assert module.augment.padding == {"visual": 4, "tactile": 1}
    unset = hparams | {"shift_padding": None, "tactile_shift_padding": None}  # the library resolves the same
    assert M2CURLModule(**unset).augment.padding == {"visual": 4, "tactile": 1}
    assert M2CURLModule(**hparams | {"tactile_shift_padding": 4}).augment.padding == {"visual": 4, "tactile": 4}
    # a checkpoint of an older m2r: the shifts under their old names
    old = {k: v for k, v in hparams.items() if "shift_padding" not in k}
    old |= {"crop_padding": 3, "tactile_crop_padding": 2}
    assert M2CURLModule(**old).augment.padding == {"visual": 3, "tactile": 2}
    assert module.model.settings == M2CURLSettings.from_flat(hparams)  # the flat hyperparameters are the settings
    state = torch.load(out / "checkpoints" / "last.ckpt", weights_only=True)["state_dict"]
    module.load_state_dict(state)
    trained = module.model.encoder.eval()
    frames = FrameDataset(edge_rollouts, keys=("visual", "tactile"))
    batch = {k: torch.stack([frames[i][k] for i in range(8)]) for k in ("visual", "tactile")}
    with torch.no_grad():
        expected = trained(batch)
        for path in (out / "encoder.pt", out / "checkpoints" / "last.ckpt"):
            encoder = m2r.load_encoder(path)
            assert encoder.features_dim == 64
            assert torch.equal(encoder(batch), expected), path
        # the env's own observation (one frame, numpy uint8 HWC) works too
        single = m2r.load_encoder(out / "encoder.pt")({k: v[0].numpy() for k, v in batch.items()})
        assert torch.allclose(single, expected[0], atol=1e-6)
    # momentum weights were EMA-updated: neither the initial copy nor the online weights
    assert not torch.equal(state["model.momentum_encoder.encoders.visual.trunk.0.weight"],
                           state["model.encoder.encoders.visual.trunk.0.weight"])  # fmt: skip


def test_resume_continues_exactly_where_it_stopped(edge_rollouts, tmp_path):
    # 11 training batches per epoch: stopping at step 4 is mid-epoch; the runs cross epoch 1 after it.
    few = ["--val-every", "1000", "--ckpt-every", "1000", "--momentum", "0.9"]
    _pretrain(edge_rollouts, tmp_path / "straight", "--max-steps", "14", *few)
    _pretrain(edge_rollouts, tmp_path / "resumed", "--max-steps", "4", *few)
    resumed = _pretrain(edge_rollouts, tmp_path / "resumed", "--max-steps", "14", "--resume", *few)
    assert resumed["global_step"] == 14
    a = torch.load(tmp_path / "straight" / "checkpoints" / "last.ckpt", weights_only=True)
    b = torch.load(tmp_path / "resumed" / "checkpoints" / "last.ckpt", weights_only=True)
    assert a["global_step"] == b["global_step"] == 14
    assert a["state_dict"].keys() == b["state_dict"].keys()
    for key in a["state_dict"]:  # online and momentum weights
        assert torch.equal(a["state_dict"][key], b["state_dict"][key]), key
    opt_a, opt_b = a["optimizer_states"][0]["state"], b["optimizer_states"][0]["state"]
    assert opt_b[0]["step"].item() == 14
    for i in opt_a:
        assert torch.equal(opt_a[i]["exp_avg_sq"], opt_b[i]["exp_avg_sq"])
    assert len(list((tmp_path / "resumed" / "csv").iterdir())) == 2  # version_0, version_1


def test_ddp_through_lightnings_own_strategy(edge_rollouts, tmp_path):
    """`--strategy ddp --devices 2` on CPU (gloo): Lightning launches the second rank by rerunning the command."""
    out = tmp_path / "ddp"
    argv = [sys.executable, "-m", "m2r", "pretrain", "--config", str(ROOT / "pretrain/default.yaml")]
    argv += ["--data", str(edge_rollouts), "--out", str(out), *TINY, "--max-steps", "10", "--val-every", "10"]
    argv += ["--accelerator", "cpu", "--devices", "2", "--strategy", "ddp"]
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "GLOBAL_RANK: 1, MEMBER: 2/2" in proc.stdout + proc.stderr  # two processes trained
    summary = json.loads((out / "summary.json").read_text())
    assert summary["global_step"] == 10 and summary["final"]["val/loss"] < summary["initial"]["val/loss"]
    assert m2r.load_encoder(out / "encoder.pt").features_dim == 64


def test_a_bare_resume_finishes_the_run_with_its_own_options(edge_rollouts, tmp_path, capsys):
    out = tmp_path / "run"
    _pretrain(edge_rollouts, out, "--max-steps", "4", "--val-every", "1000", "--ckpt-every", "1000")
    # what an interrupted `--max-steps 10` run leaves on disk: its config.yaml and an earlier checkpoint
    config = yaml.safe_load((out / "config.yaml").read_text())
    (out / "config.yaml").write_text(yaml.safe_dump(config | {"max_steps": 10}))
    with warnings.catch_warnings():
        warnings.simplefilter("error", M2RWarning)  # nothing given differs from the run
        assert main(["pretrain", "--out", str(out), "--resume"]) == 0  # no --data, no --max-steps
    assert json.loads((out / "summary.json").read_text())["global_step"] == 10  # its target, not the default
    saved = yaml.safe_load((out / "config.yaml").read_text())
    assert saved["data"] == str(edge_rollouts) and saved["max_steps"] == 10
    assert (saved["val_every"], saved["features_dim"], saved["progress_bar"]) == (1000, 32, False)
    assert main(["pretrain", "--out", str(out), "--resume", "--max-steps", "12"]) == 0  # a flag sets a new target
    assert json.loads((out / "summary.json").read_text())["global_step"] == 12
    # no --data and no run to take it from
    assert main(["pretrain", "--out", str(tmp_path / "new")]) == 2
    assert "m2r pretrain: error: needs --data" in capsys.readouterr().err
    assert not (tmp_path / "new").exists()


def test_several_datasets_train_as_one(edge_rollouts, tmp_path):
    """``--data A B``: one dataset of both collections (an expert's and a random policy's), recorded as a list."""
    from m2r.data import collect
    from m2r.pretrain.datamodule import RolloutDataModule
    from m2r.pretrain.settings import PretrainSettings

    other = tmp_path / "random.h5"
    collect("m2r/EdgeFollow-v0", {"obs_mode": "visuotactile", "image_size": 64}, policy="random", episodes=4,
            out=other, seed=0, max_episode_steps=30, progress=False, fsync=False)  # fmt: skip
    argv = ["pretrain", "--config", str(ROOT / "pretrain/default.yaml"), "--data", str(edge_rollouts), str(other),
            "--out", str(tmp_path / "two"), *TINY, "--max-steps", "2", "--val-every", "1000"]  # fmt: skip
    assert main(argv) == 0
    config = yaml.safe_load((tmp_path / "two" / "config.yaml").read_text())
    assert config["data"] == [str(edge_rollouts), str(other)]
    assert json.loads((tmp_path / "two" / "summary.json").read_text())["data"] == config["data"]
    assert PretrainSettings(data=[str(other)], out="x").data == str(other)  # one stays a path
    one, two = (
        RolloutDataModule(str(edge_rollouts), val_batch_size=8),
        RolloutDataModule(config["data"], val_batch_size=8),
    )
    one.setup(), two.setup()
    assert len(two.train_set) + len(two.val_set) == len(one.train_set) + len(one.val_set) + 4 * 31


def test_resume_without_a_checkpoint_is_an_error(edge_rollouts, tmp_path, capsys):
    argv = ["pretrain", "--data", str(edge_rollouts), "--out", str(tmp_path / "none"), *TINY, "--resume"]
    assert main(argv) == 2
    assert "m2r pretrain: error: --resume: nothing to resume at" in capsys.readouterr().err
    assert not (tmp_path / "none").exists()


def test_probe_cli_on_the_pretrained_and_a_random_encoder(run, edge_rollouts, tmp_path):
    out, _ = run
    results = {}
    for name, extra in (("pretrained", []), ("random", ["--random-init", "--init-seed", "3"])):
        path = tmp_path / f"{name}.json"
        argv = ["probe", "--encoder", str(out / "encoder.pt"), "--data", str(edge_rollouts), "--out", str(path)]
        assert main([*argv, "--val-fraction", "0.25", *extra]) == 0
        results[name] = json.loads(path.read_text())
    for result in results.values():
        assert list(result["r2"])[:3] == ["tcp_x", "tcp_y", "tcp_z"]  # the dataset's state names
        assert result["n_test_frames"] == 4 * 31 and result["features_dim"] == 64
        assert all(math.isnan(v) or v <= 1.0 for v in result["r2"].values())
        assert list(result["std"]) == list(result["r2"]) and all(v >= 0 for v in result["std"].values())
    assert results["pretrained"]["std"] == results["random"]["std"]  # the same held-out frames
    assert (results["pretrained"]["init_seed"], results["random"]["init_seed"]) == (None, 3)
    for result in results.values():  # the mean leaves out EdgeFollow's tcp_vz and edge_heading
        assert result["unscored"] == m2r.envs.unscored_state("m2r/EdgeFollow-v0")
        scored = [v for f, v in result["r2"].items() if f not in result["unscored"] and not math.isnan(v)]
        assert result["mean_r2"] == pytest.approx(sum(scored) / len(scored))
        every = [v for v in result["r2"].values() if not math.isnan(v)]
        assert result["mean_r2_all"] == pytest.approx(sum(every) / len(every))
    # features and states line up frame by frame: the edge's direction (one per episode, 0.7-0.85 here)
    # is read from both encoders. At this size (12 training episodes) the means do not rank them.
    for result in results.values():
        assert result["r2"]["goal_x"] > 0.5 and result["r2"]["edge_heading_cos"] > 0.5


def test_probe_defaults_to_the_encoders_pretraining_split(run, edge_rollouts, tmp_path):
    from m2r.checkpoint import pretraining_split, save_encoder

    out, _ = run
    for path in (out / "encoder.pt", out / "checkpoints" / "last.ckpt"):  # the run used --val-fraction 0.25
        assert pretraining_split(path) == {"val_fraction": 0.25, "seed": 0}
    bare = save_encoder(tmp_path / "bare.pt", m2r.load_encoder(out / "encoder.pt"))  # no metadata
    assert pretraining_split(bare) is None
    assert pretraining_split(tmp_path / "bare.pt") is None
    other = save_encoder(tmp_path / "s3.pt", m2r.load_encoder(bare), {"split": {"val_fraction": 0.5, "seed": 3}})
    assert pretraining_split(other) == {"val_fraction": 0.5, "seed": 3}
    (tmp_path / "not-torch.pt").write_text("hello")
    assert pretraining_split(tmp_path / "not-torch.pt") is None
    result = tmp_path / "probe.json"
    argv = ["probe", "--encoder", str(out / "encoder.pt"), "--data", str(edge_rollouts), "--out", str(result)]
    assert main(argv) == 0  # no --val-fraction: the run's own split
    probe = json.loads(result.read_text())
    assert probe["split"] == {"val_fraction": 0.25, "seed": 0} and probe["n_test_frames"] == 4 * 31
    assert main([*argv, "--all-fields"]) == 0  # every field in the mean
    every = json.loads(result.read_text())
    assert every["unscored"] == {} and every["mean_r2"] == every["mean_r2_all"]


@pytest.mark.parametrize("preset", sorted((ROOT / "pretrain").glob("*.yaml")), ids=lambda p: p.name)
def test_pretrain_presets_parse(preset: Path) -> None:
    from m2r.cli import build_parser
    from m2r.config import apply_preset, load_yaml

    args = apply_preset(build_parser(), ["pretrain", "--config", str(preset), "--data", "d.h5", "--out", "o"])
    for key, value in load_yaml(preset).items():
        assert getattr(args, key) == value, key
