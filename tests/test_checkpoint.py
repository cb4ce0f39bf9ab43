"""m2r encoder exports: save → load gives identical features; wrong files give clear errors."""

import pytest
import torch

import m2r
from m2r.checkpoint import (
    _LOADERS,
    FORMAT,
    FORMAT_VERSION,
    CheckpointError,
    load_encoder,
    register_loader,
    save_encoder,
)
from m2r.nn import MultimodalEncoder


def _encoder(architecture="nature"):
    torch.manual_seed(0)
    spec = {
        "visual": {"in_channels": 6, "image_size": 64, "mean": [0.4] * 6, "std": [0.2] * 6},
        "tactile": {"in_channels": 2, "image_size": 64, "features_dim": 24},
    }
    return MultimodalEncoder.build(spec, features_dim=32, architecture=architecture)


def _obs(b=3):
    g = torch.Generator().manual_seed(1)
    return {
        "visual": torch.randint(0, 256, (b, 64, 64, 6), generator=g, dtype=torch.uint8),
        "tactile": torch.randint(0, 256, (b, 64, 64, 2), generator=g, dtype=torch.uint8),
    }


@pytest.mark.parametrize("architecture", ["nature", "curl"])
def test_save_then_load_gives_identical_features(tmp_path, architecture):
    enc = _encoder(architecture).eval()
    path = save_encoder(tmp_path / "encoder.pt", enc, metadata={"steps": 3})
    loaded = m2r.load_encoder(path)
    assert isinstance(loaded, torch.nn.Module) and loaded.features_dim == 56 == enc.features_dim
    assert not loaded.training
    obs = _obs()
    with torch.no_grad():
        assert torch.equal(loaded(obs), enc(obs))
    frozen = load_encoder(path, freeze=True)
    assert not any(p.requires_grad for p in frozen.parameters())


def test_export_is_primitive_and_weights_only_loadable(tmp_path):
    path = save_encoder(tmp_path / "encoder.pt", _encoder())
    obj = torch.load(path, weights_only=True)
    assert obj["format"] == FORMAT and obj["format_version"] == FORMAT_VERSION
    vis = obj["config"]["modalities"]["visual"]
    assert vis == {
        "in_channels": 6,
        "image_size": 64,
        "features_dim": 32,
        "architecture": "nature",
        "mean": pytest.approx([0.4] * 6),
        "std": pytest.approx([0.2] * 6),
    }
    assert list(obj["config"]["modalities"]) == ["visual", "tactile"]


def test_wrong_files_give_clear_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"missing\.pt"):
        load_encoder(tmp_path / "missing.pt")
    text = tmp_path / "notes.txt"
    text.write_text("hello")
    with pytest.raises(CheckpointError, match=r"notes\.txt.*expected an m2r encoder export"):
        load_encoder(text)
    other = tmp_path / "other.pt"
    torch.save({"weights": torch.zeros(2)}, other)
    with pytest.raises(CheckpointError, match=r"other\.pt: not an encoder checkpoint.*weights"):
        load_encoder(other)
    future = tmp_path / "future.pt"
    torch.save({"format": FORMAT, "format_version": 99, "config": {}, "state_dict": {}}, future)
    with pytest.raises(CheckpointError, match="format_version 99"):
        load_encoder(future)
    bad_weights = tmp_path / "bad.pt"
    save_encoder(bad_weights, _encoder())
    obj = torch.load(bad_weights, weights_only=True)
    obj["config"]["modalities"]["visual"]["features_dim"] = 8
    torch.save(obj, bad_weights)
    with pytest.raises(CheckpointError, match="weights do not match"):
        load_encoder(bad_weights)


def test_registered_loaders_are_dispatched_by_file_type(tmp_path):
    enc = _encoder()
    path = tmp_path / "weights.custom"
    path.write_bytes(b"custom")
    register_loader("custom-test", lambda p: p.suffix == ".custom", lambda p, **kw: enc)
    try:
        assert load_encoder(path) is enc
    finally:
        _LOADERS.pop("custom-test")


def test_a_loader_named_by_module_is_imported_when_a_file_needs_it(tmp_path):
    # how m2r.checkpoint names the SB3 zip loader of m2r.rl without importing m2r.rl
    path = tmp_path / "weights.lazy"
    path.write_bytes(b"lazy")
    register_loader("lazy-test", lambda p: p.suffix == ".lazy", "m2r_no_such_module:load")
    try:
        with pytest.raises(CheckpointError, match=r"weights\.lazy: its loader m2r_no_such_module:load is not"):
            load_encoder(path)
    finally:
        _LOADERS.pop("lazy-test")
