"""``m2r pretrain --state-weight``: the auxiliary linear state head, its loss by hand, and a real run with it."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch

import m2r
import m2r.envs
from m2r.cli import main
from m2r.data import FrameDataset
from m2r.pretrain.state_head import StateHead, state_stats

ROOT = Path(__file__).resolve().parents[1]
TINY = [
    "--features-dim", "32", "--hidden-dim", "128", "--proj-dim", "32",
    "--batch-size", "32", "--val-batch-size", "32", "--val-fraction", "0.25",
    "--no-progress-bar", "--log-every-n-steps", "5", "--momentum", "0.9",
]  # fmt: skip


def _pretrain(data: Path, out: Path, *extra: str) -> dict:
    argv = ["pretrain", "--config", str(ROOT / "pretrain/default.yaml"), "--data", str(data), "--out", str(out)]
    assert main([*argv, *TINY, *extra]) == 0
    return json.loads((out / "summary.json").read_text())


def test_state_stats_leave_out_the_fields_that_do_not_move():
    states = np.array([[0.0, 5.0, 1.0], [2.0, 5.0, 1.0 + 1e-9], [4.0, 5.0, 1.0]])
    mean, std = state_stats(states)
    assert mean == pytest.approx([2.0, 5.0, 1.0])
    assert std[0] == pytest.approx(np.sqrt(8 / 3))
    assert std[1] == 0.0 and std[2] == 0.0  # constant, and jitter far below 1 % of the moving field's std
    with pytest.raises(ValueError, match="expected"):
        state_stats(np.zeros(3))


def test_state_head_loss_matches_a_hand_computation():
    head = StateHead(2, mean=[1.0, 0.0, 3.0], std=[2.0, 0.0, 0.5])
    with torch.no_grad():
        head.linear.weight.copy_(torch.tensor([[1.0, 0.0], [5.0, 5.0], [0.0, -1.0]]))
        head.linear.bias.zero_()
    features = torch.tensor([[1.0, 2.0], [0.0, -1.0]])
    state = torch.tensor([[3.0, 9.0, 4.0], [-1.0, 9.0, 2.0]])
    # standardised targets: field 0 (x - 1) / 2, field 2 (x - 3) / 0.5; field 1 (std 0) is left out
    # predictions: field 0 = f0, field 2 = -f1
    # frame 0: (1 - 1)² + (-2 - 2)² = 16; frame 1: (0 - (-1))² + (1 - (-2))² = 1 + 9 = 10
    expected = (16 + 10) / 2 / 2  # mean over frames, then over the 2 moving fields
    assert head.loss(features, state).item() == pytest.approx(expected)
    with pytest.raises(ValueError, match="no state field moves"):
        StateHead(2, mean=[0.0], std=[0.0])


def test_frame_dataset_low_dim_is_the_states_in_sample_order(edge_rollouts):
    ds = FrameDataset(edge_rollouts, keys=("visual", "state"))
    states = ds.low_dim("state")
    assert states.shape == (len(ds), len(m2r.envs.env_class("m2r/EdgeFollow-v0").state_names))
    for i in (0, 7, len(ds) - 1):
        np.testing.assert_array_equal(states[i], ds[i]["state"].numpy())
    assert not states.flags.writeable
    with pytest.raises(KeyError, match="not a low-dimensional key"):
        ds.low_dim("visual")


@pytest.fixture(scope="module")
def state_run(edge_rollouts: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("pretrain_state") / "edge"
    extra = ("--max-steps", "40", "--val-every", "20", "--state-weight", "5")
    return out, _pretrain(edge_rollouts, out, *extra)


def test_the_state_head_learns_the_state_beside_the_contrastive_loss(state_run, edge_rollouts):
    out, summary = state_run
    initial, final = summary["initial"], summary["final"]
    assert final["val/loss_state"] < 0.7 * initial["val/loss_state"]
    assert final["val/loss"] < initial["val/loss"]  # L_MM still falls beside it
    ckpt = torch.load(out / "checkpoints" / "last.ckpt", weights_only=True)
    hp = ckpt["hyper_parameters"]
    assert hp["state_weight"] == 5.0
    ds = FrameDataset(edge_rollouts, keys=("state",))
    assert len(hp["state_mean"]) == len(hp["state_std"]) == ds.low_dim("state").shape[1]
    assert "state_head.linear.weight" in ckpt["state_dict"]


def test_the_exported_encoder_is_the_trained_one_without_the_head(state_run):
    out, _ = state_run
    encoder = m2r.load_encoder(out / "encoder.pt")
    ckpt = torch.load(out / "checkpoints" / "last.ckpt", weights_only=True)["state_dict"]
    for name, value in encoder.state_dict().items():
        torch.testing.assert_close(value, ckpt[f"model.encoder.{name}"], rtol=0, atol=0)
    assert not any(name.startswith("state_head") for name in encoder.state_dict())


def test_a_resumed_run_with_the_state_head_continues_exactly(edge_rollouts, tmp_path):
    few = ("--val-every", "1000", "--ckpt-every", "1000", "--state-weight", "2")
    _pretrain(edge_rollouts, tmp_path / "straight", "--max-steps", "8", *few)
    _pretrain(edge_rollouts, tmp_path / "resumed", "--max-steps", "3", *few)
    _pretrain(edge_rollouts, tmp_path / "resumed", "--max-steps", "8", "--resume", *few)
    a = torch.load(tmp_path / "straight" / "checkpoints" / "last.ckpt", weights_only=True)["state_dict"]
    b = torch.load(tmp_path / "resumed" / "checkpoints" / "last.ckpt", weights_only=True)["state_dict"]
    assert a.keys() == b.keys()
    for key in a:  # the encoders, the momentum side and the state head
        assert torch.equal(a[key], b[key]), key


def test_without_the_weight_nothing_reads_the_state(edge_rollouts, tmp_path):
    _pretrain(edge_rollouts, tmp_path / "plain", "--max-steps", "2", "--val-every", "1000")
    ckpt = torch.load(tmp_path / "plain" / "checkpoints" / "last.ckpt", weights_only=True)
    assert ckpt["hyper_parameters"]["state_weight"] == 0.0
    assert not any(k.startswith("state_head") for k in ckpt["state_dict"])
    metrics = (tmp_path / "plain" / "csv" / "version_0" / "metrics.csv").read_text().splitlines()[0]
    assert "loss_state" not in metrics


def test_state_readout_keeps_the_heads_rows_of_the_moving_fields(edge_rollouts, tmp_path):
    out = tmp_path / "readout"
    _pretrain(edge_rollouts, out, "--max-steps", "4", "--val-every", "1000", "--state-weight", "5", "--state-readout")
    state_dict = torch.load(out / "checkpoints" / "last.ckpt", weights_only=True)["state_dict"]
    moving = state_dict["state_head.mask"] > 0
    names = m2r.envs.env_class("m2r/EdgeFollow-v0").state_names
    fields = tuple(name for name, keep in zip(names, moving.tolist()) if keep)
    assert 0 < len(fields) < len(names)  # EdgeFollow holds some axes still: they are left out
    encoder = m2r.load_encoder(out / "encoder.pt")
    assert encoder.state_readout.fields == fields
    ds = FrameDataset(edge_rollouts, keys=("visual", "tactile"))
    batch = {k: torch.stack([ds[i][k] for i in (0, 5, 9)]) for k in ("visual", "tactile")}
    features = encoder(batch)
    image = torch.cat([encoder.encode(m, batch[m]) for m in encoder.modalities], dim=1)
    assert features.shape == (3, image.shape[1] + len(fields))
    estimate = image @ state_dict["state_head.linear.weight"][moving].T + state_dict["state_head.linear.bias"][moving]
    torch.testing.assert_close(features[:, image.shape[1] :], estimate)
    # the checkpoint and an exported folder give the same encoder
    torch.testing.assert_close(m2r.load_encoder(out / "checkpoints" / "last.ckpt")(batch), features)
    assert main(["export", str(out), "--out", str(tmp_path / "folder")]) == 0
    torch.testing.assert_close(m2r.load_encoder(tmp_path / "folder")(batch), features)


def test_state_readout_needs_the_state_weight(edge_rollouts, tmp_path, capsys):
    argv = ["pretrain", "--config", str(ROOT / "pretrain/default.yaml"), "--data", str(edge_rollouts)]
    assert main([*argv, "--out", str(tmp_path / "r"), *TINY, "--max-steps", "2", "--state-readout"]) == 2
    assert "--state-readout needs --state-weight > 0" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()
