"""Encoders: shapes, input conventions (uint8 HWC / float CHW, batched / not), normalisation."""

import numpy as np
import pytest
import torch

from m2r.nn import ImageEncoder, MultimodalEncoder, to_float_chw


def _encoder(architecture="nature", size=64, channels=(3, 1), features_dim=32):
    torch.manual_seed(0)
    spec = {"visual": {"in_channels": channels[0], "image_size": size}}
    if len(channels) > 1:
        spec["tactile"] = {"in_channels": channels[1], "image_size": size}
    return MultimodalEncoder.build(spec, features_dim=features_dim, architecture=architecture).eval()


def _obs(b=4, size=64, channels=(3, 1), seed=0):
    g = torch.Generator().manual_seed(seed)
    names = ("visual", "tactile")
    return {
        n: torch.randint(0, 256, (b, size, size, c), generator=g, dtype=torch.uint8) for n, c in zip(names, channels)
    }


@pytest.mark.parametrize("architecture", ["nature", "curl"])
@pytest.mark.parametrize("size", [64, 128, 72])
def test_feature_shapes(architecture, size):
    enc = _encoder(architecture, size)
    assert enc.features_dim == 64
    out = enc(_obs(size=size))
    assert out.shape == (4, 64) and torch.isfinite(out).all()


def test_uint8_hwc_and_float_chw_give_the_same_features():
    enc = _encoder()
    obs = _obs()
    f_uint8 = enc(obs)
    f_float = enc({k: v.permute(0, 3, 1, 2).float() / 255 for k, v in obs.items()})
    assert torch.allclose(f_uint8, f_float, atol=1e-6)
    single = enc({k: v[1].numpy() for k, v in obs.items()})  # one env observation, numpy HWC
    assert single.shape == (64,) and torch.allclose(single, f_uint8[1], atol=1e-6)


def test_frame_stacked_channels():
    enc = _encoder(channels=(9, 3))  # SB3 VecFrameStack(3) on channel-last obs: channels = C * k
    assert enc(_obs(channels=(9, 3))).shape == (4, 64)


def test_features_are_concatenated_in_modality_order():
    enc = _encoder()
    obs = _obs()
    f = enc(obs)
    assert torch.allclose(f[:, :32], enc.encoders["visual"](to_float_chw(obs["visual"], 3)), atol=1e-6)
    assert torch.allclose(f[:, 32:], enc.encoders["tactile"](to_float_chw(obs["tactile"], 1)), atol=1e-6)


def test_encoder_normalises_with_its_statistics():
    torch.manual_seed(0)
    mean, std = [0.2, 0.4, 0.6], [0.1, 0.2, 0.3]
    normed = ImageEncoder(3, 40, 16, mean=mean, std=std)
    plain = ImageEncoder(3, 40, 16)
    plain.load_state_dict({**normed.state_dict(), "mean": plain.mean, "std": plain.std})
    x = torch.rand(2, 3, 40, 40)
    m, s = torch.tensor(mean).view(1, 3, 1, 1), torch.tensor(std).view(1, 3, 1, 1)
    assert torch.allclose(normed(x), plain((x - m) / s), atol=1e-6)
    assert normed.config()["mean"] == pytest.approx(mean)


def test_config_round_trip():
    enc = _encoder("curl", 64)
    again = MultimodalEncoder.from_config(enc.config())
    assert again.config() == enc.config()
    again.load_state_dict(enc.state_dict())
    obs = _obs()
    assert torch.equal(again.eval()(obs), enc(obs))


def test_input_errors_are_clear():
    enc = _encoder()
    obs = _obs()
    with pytest.raises(ValueError, match="channel-last"):
        enc({k: v.float() for k, v in obs.items()})  # float HWC is not a supported convention
    with pytest.raises(KeyError, match="tactile"):
        enc({"visual": obs["visual"]})
    with pytest.raises(TypeError, match="uint8"):
        to_float_chw(np.zeros((2, 3, 8, 8), dtype=np.int64), 3)
    with pytest.raises(ValueError, match="architecture"):
        ImageEncoder(3, 64, architecture="resnet")
    with pytest.raises(ValueError, match="too small"):
        ImageEncoder(3, 32, architecture="nature")


@pytest.mark.parametrize("architecture", ["nature", "curl"])
def test_checking_an_image_size_draws_no_random_number(architecture) -> None:
    """The size check before an encoder is built leaves torch's generator alone: the weights a seed gives
    do not depend on whether (or how often) a size was checked."""
    from m2r.nn.encoders import check_image_size

    torch.manual_seed(0)
    expected = torch.rand(4)
    torch.manual_seed(0)
    check_image_size(64, architecture)
    assert torch.equal(torch.rand(4), expected)


def test_a_state_readout_appends_its_linear_estimate_and_survives_the_config():
    enc = _encoder()
    weight = torch.arange(2 * 64, dtype=torch.float32).view(2, 64) / 1000
    bias = torch.tensor([0.5, -1.0])
    with_readout = enc.with_state_readout(["cube_x", "cube_y"], weight, bias).eval()
    assert with_readout.features_dim == 64 + 2
    assert with_readout.config()["state_readout"] == {"fields": ["cube_x", "cube_y"]}
    assert "state_readout" not in enc.config()  # encoders without one keep their config
    obs = _obs()
    image = enc(obs)
    out = with_readout(obs)
    torch.testing.assert_close(out[:, :64], image)
    torch.testing.assert_close(out[:, 64:], image @ weight.T + bias)
    rebuilt = MultimodalEncoder.from_config(with_readout.config())
    rebuilt.load_state_dict(with_readout.state_dict())
    torch.testing.assert_close(rebuilt.eval()({k: v[0] for k, v in obs.items()}), out[0])  # unbatched too
    with pytest.raises(ValueError, match="at least one state field"):
        enc.with_state_readout([], weight[:0], bias[:0])
