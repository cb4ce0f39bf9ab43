"""Random crop / normalisation: per sample, per modality, reproducible, layout-preserving."""

import pytest
import torch
import torch.nn.functional as F

from m2r.augment import RandomCrop, center_crop, default_shift, modality_shifts, normalize, random_crop


def _images(b=8, c=3, h=16, seed=0):
    g = torch.Generator().manual_seed(seed)
    return torch.randint(0, 256, (b, c, h, h), generator=g, dtype=torch.uint8)


def _windows(x, size, padding):
    """Every window of ``size`` in ``x`` (C, H, W) edge-padded by ``padding``."""
    p = F.pad(x[None].float(), (padding,) * 4, mode="replicate")[0].to(x.dtype)
    n = p.shape[-1] - size + 1
    return [p[:, i : i + size, j : j + size] for i in range(n) for j in range(n)]


def test_random_crop_is_a_window_of_the_edge_padded_image():
    x = _images()
    out = random_crop(x, padding=3, generator=torch.Generator().manual_seed(1))
    assert out.shape == x.shape and out.dtype == torch.uint8
    for i in range(len(x)):
        assert any(torch.equal(out[i], w) for w in _windows(x[i], 16, 3))
    small = random_crop(x, size=12, generator=torch.Generator().manual_seed(1))
    assert small.shape == (8, 3, 12, 12)
    for i in range(len(x)):
        assert any(torch.equal(small[i], w) for w in _windows(x[i], 12, 0))


def test_random_crop_is_reproducible_and_independent_per_sample_and_call():
    x = _images(b=1).expand(32, -1, -1, -1)  # the same image 32 times
    a = random_crop(x, padding=4, generator=torch.Generator().manual_seed(7))
    b = random_crop(x, padding=4, generator=torch.Generator().manual_seed(7))
    assert torch.equal(a, b)
    distinct = {a[i].numpy().tobytes() for i in range(32)}
    assert len(distinct) > 10  # offsets are drawn per sample
    g = torch.Generator().manual_seed(7)
    first, second = random_crop(x, padding=4, generator=g), random_crop(x, padding=4, generator=g)
    assert not torch.equal(first, second)  # a second draw (the other view / modality) differs


def test_channel_last_and_channel_first_crops_agree():
    x = _images()
    chw = random_crop(x, size=10, padding=2, generator=torch.Generator().manual_seed(3))
    hwc = random_crop(
        x.permute(0, 2, 3, 1),
        size=10,
        padding=2,
        generator=torch.Generator().manual_seed(3),
        channels_last=True,
    )
    assert torch.equal(chw, hwc.permute(0, 3, 1, 2))


def test_center_crop():
    x = _images()
    assert center_crop(x) is x
    assert torch.equal(center_crop(x, 10), x[:, :, 3:13, 3:13])


def test_normalize_per_channel():
    x = torch.rand(2, 3, 4, 4)
    mean = torch.tensor([0.1, 0.2, 0.3]).view(1, 3, 1, 1)
    std = torch.tensor([0.5, 1.0, 2.0]).view(1, 3, 1, 1)
    y = normalize(x, mean, std)
    assert torch.allclose(y[:, 2], (x[:, 2] - 0.3) / 2.0)


def test_random_crop_transform_on_observation_dicts():
    g = torch.Generator().manual_seed(0)
    batch = {
        "visual": torch.randint(0, 256, (4, 16, 16, 3), generator=g, dtype=torch.uint8),
        "tactile": torch.randint(0, 256, (4, 16, 16, 1), generator=g, dtype=torch.uint8),
        "state": torch.zeros(4, 5),
    }
    aug = RandomCrop(("visual", "tactile"), padding=2)
    v1 = aug(batch, torch.Generator().manual_seed(5))
    assert set(v1) == {"visual", "tactile"}
    assert v1["visual"].shape == (4, 3, 16, 16) and v1["tactile"].shape == (4, 1, 16, 16)
    assert v1["visual"].dtype == torch.float32 and v1["visual"].min() >= 0.0 and v1["visual"].max() <= 1.0
    center = aug.center(batch)
    assert torch.equal(center["visual"], batch["visual"].permute(0, 3, 1, 2).float() / 255)
    # float CHW input (as SB3 gives it) is cropped in place of layout and stays float
    f = aug({"visual": center["visual"], "tactile": center["tactile"]}, torch.Generator().manual_seed(5))
    assert torch.allclose(f["visual"], v1["visual"]) and torch.allclose(f["tactile"], v1["tactile"])


def test_random_crop_padding_per_modality():
    g = torch.Generator().manual_seed(1)
    batch = {
        "visual": torch.randint(0, 256, (8, 16, 16, 3), generator=g, dtype=torch.uint8),
        "tactile": torch.randint(0, 256, (8, 16, 16, 1), generator=g, dtype=torch.uint8),
    }
    aug = RandomCrop(("visual", "tactile"), padding={"visual": 3})  # tactile not named: no shift
    assert aug.padding == {"visual": 3, "tactile": 0}
    out = aug(batch, torch.Generator().manual_seed(2))
    assert torch.equal(out["tactile"], aug.center(batch)["tactile"])
    assert not torch.equal(out["visual"], aug.center(batch)["visual"])
    # the visual draw is the same one a uniform padding of 3 makes: per-key streams in key order
    same = RandomCrop(("visual", "tactile"), padding=3)(batch, torch.Generator().manual_seed(2))
    assert torch.equal(out["visual"], same["visual"])


def test_default_shift_per_modality():
    assert [default_shift("visual", n) for n in (16, 64, 84, 128)] == [1, 4, 5, 8]
    assert [default_shift("tactile", n) for n in (16, 64, 128, 256)] == [1, 1, 2, 4]
    assert modality_shifts({"visual": 64, "tactile": 128}) == {"visual": 4, "tactile": 2}
    assert modality_shifts({"visual": 64, "tactile": 128}, tactile=0) == {"visual": 4, "tactile": 0}
    assert modality_shifts({"tactile": 64}, visual=7) == {"tactile": 1}
    with pytest.raises(ValueError, match="'depth'"):
        default_shift("depth", 64)
