"""The M2CURL model: which networks get gradients, the momentum copy and its EMA, term selection."""

import pytest
import torch

from m2r.augment import RandomCrop
from m2r.losses import info_nce
from m2r.nn import M2CURL, MultimodalEncoder
from m2r.settings import M2CURLSettings

SIZE = 40


def _model(modalities=("visual", "tactile"), **kw):
    torch.manual_seed(0)
    channels = {"visual": 3, "tactile": 1}
    spec = {m: {"in_channels": channels[m], "image_size": SIZE} for m in modalities}
    enc = MultimodalEncoder.build(spec, features_dim=16)
    return M2CURL(enc, M2CURLSettings.from_flat({"proj_dim": 8, "hidden_dim": 32, **kw}, strict=True))


def _views(model, b=8, seed=0):
    g = torch.Generator().manual_seed(seed)
    batch = {
        "visual": torch.randint(0, 256, (b, SIZE, SIZE, 3), generator=g, dtype=torch.uint8),
        "tactile": torch.randint(0, 256, (b, SIZE, SIZE, 1), generator=g, dtype=torch.uint8),
    }
    aug = RandomCrop(model.encoder.modalities, padding=2)
    return aug(batch, g), aug(batch, g)


def _momentum_params(model):
    return [*model.momentum_encoder.parameters(), *model.momentum_heads.parameters()]


def test_momentum_side_starts_as_an_exact_copy():
    model = _model()
    for online, target in ((model.encoder, model.momentum_encoder), (model.heads, model.momentum_heads)):
        sd_o, sd_t = online.state_dict(), target.state_dict()
        assert sd_o.keys() == sd_t.keys()
        for k in sd_o:
            assert torch.equal(sd_o[k], sd_t[k]) and sd_o[k].data_ptr() != sd_t[k].data_ptr()
    assert sorted(model.heads) == ["tt", "tv", "vt", "vv"]


def test_gradients_reach_online_encoders_and_heads_but_never_the_momentum_side():
    model = _model()
    out = model.loss(*_views(model))
    assert set(out) == {"total", "vv", "tt", "vt", "tv"}
    out["total"].backward()
    for name, p in [*model.encoder.named_parameters(), *model.heads.named_parameters()]:
        assert p.grad is not None and p.grad.abs().sum() > 0, name
    for p in _momentum_params(model):
        assert not p.requires_grad and p.grad is None
    online_ids = {id(p) for p in model.online_parameters()}
    assert online_ids == {id(p) for p in [*model.encoder.parameters(), *model.heads.parameters()]}
    assert not online_ids & {id(p) for p in _momentum_params(model)}


def test_each_term_pairs_the_right_online_and_momentum_networks():
    model = _model()
    v1, v2 = _views(model)
    with torch.no_grad():
        out = model.loss(v1, v2)
        z = {m: model.encoder.encode(m, v1[m]) for m in ("visual", "tactile")}
        zk = {m: model.momentum_encoder.encode(m, v2[m]) for m in ("visual", "tactile")}
    h, hm, temperature = model.heads, model.momentum_heads, model.criterion.temperature
    expected = {
        "vv": info_nce(h["vv"](z["visual"]), hm["vv"](zk["visual"]), temperature),
        "tt": info_nce(h["tt"](z["tactile"]), hm["tt"](zk["tactile"]), temperature),
        "vt": info_nce(h["vt"](z["visual"]), hm["tv"](zk["tactile"]), temperature),
        "tv": info_nce(h["tv"](z["tactile"]), hm["vt"](zk["visual"]), temperature),
    }
    for t, value in expected.items():
        assert out[t].item() == pytest.approx(value.item(), rel=1e-5), t


def test_momentum_update_is_the_ema_formula_for_encoders_and_heads():
    alpha = 0.9
    model = _model(momentum=alpha)
    opt = torch.optim.SGD(model.online_parameters(), lr=0.5)
    for step in range(2):  # after the first step the momentum side no longer equals the online side
        opt.zero_grad()
        model.loss(*_views(model, seed=step))["total"].backward()
        opt.step()
        before = {k: v.clone() for k, v in model.momentum_encoder.state_dict().items()}
        before_heads = {k: v.clone() for k, v in model.momentum_heads.state_dict().items()}
        model.momentum_update()
    for online, target, old in (
        (model.encoder, model.momentum_encoder, before),
        (model.heads, model.momentum_heads, before_heads),
    ):
        theta = dict(online.named_parameters())
        for k, p_m in target.named_parameters():
            expected = alpha * old[k] + (1 - alpha) * theta[k].detach()
            assert torch.allclose(p_m, expected, atol=1e-7), k
            assert not torch.equal(p_m, theta[k])  # a real average, not a copy


def test_inter_only_and_intra_only_ablations():
    intra = _model(lambda_vt=0.0, lambda_tv=0.0)
    assert intra.active_terms == ("vv", "tt") and sorted(intra.heads) == ["tt", "vv"]
    out = intra.loss(*_views(intra))
    assert set(out) == {"total", "vv", "tt"}
    assert out["total"].item() == pytest.approx((out["vv"] + out["tt"]).item(), rel=1e-6)

    inter = _model(lambda_vv=0.0, lambda_tt=0.0)
    assert inter.active_terms == ("vt", "tv") and sorted(inter.heads) == ["tv", "vt"]


def test_zero_lambda_head_is_frozen_when_its_momentum_copy_makes_keys():
    model = _model(lambda_tv=0.0)  # L_VT's keys come from H*_tv, the EMA of an untrained H_tv
    assert model.active_terms == ("vv", "tt", "vt") and "tv" in model.heads
    assert not any(p.requires_grad for p in model.heads["tv"].parameters())
    model.loss(*_views(model))["total"].backward()
    assert all(p.grad is None for p in model.heads["tv"].parameters())


def test_single_modality_is_curl():
    model = _model(modalities=("tactile",))
    assert model.active_terms == ("tt",) and list(model.heads) == ["tt"]
    out = model.loss(*_views(model))
    assert set(out) == {"total", "tt"}
    assert model.retrieval(*_views(model)) == {}
    with pytest.raises(ValueError, match="no M2CURL term"):
        _model(modalities=("visual",), lambda_vv=0.0)


def test_retrieval_accuracy_is_a_fraction():
    model = _model()
    v1, _ = _views(model)
    acc = model.retrieval(v1, v1)
    assert set(acc) == {"v2t", "t2v"} and all(0.0 <= a.item() <= 1.0 for a in acc.values())
