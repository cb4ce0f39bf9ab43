"""InfoNCE and L_MM against hand computations."""

import math

import pytest
import torch

from m2r.losses import TERMS, M2CURLLoss, info_nce, retrieval_accuracy, similarity
from m2r.settings import M2CURLSettings


def test_info_nce_matches_hand_computation():
    q = torch.tensor([[2.0, 0.0], [0.0, 3.0]])  # scale must not matter: cosine similarity
    k = torch.tensor([[1.0, 0.0], [1.0, 1.0]])
    temperature = 0.5
    r2 = math.sqrt(2.0)
    # normalised k = [[1, 0], [1/√2, 1/√2]]; logits = q̂ k̂ᵀ / temperature = [[2, √2], [0, √2]]
    loss0 = -math.log(math.exp(2.0) / (math.exp(2.0) + math.exp(r2)))
    loss1 = -math.log(math.exp(r2) / (math.exp(0.0) + math.exp(r2)))
    expected = (loss0 + loss1) / 2
    assert info_nce(q, k, temperature).item() == pytest.approx(expected, rel=1e-6)
    assert torch.allclose(similarity(q, k, temperature), torch.tensor([[2.0, r2], [0.0, r2]]))


def test_info_nce_is_low_for_aligned_pairs_and_high_for_shuffled():
    g = torch.Generator().manual_seed(0)
    x = torch.randn(16, 8, generator=g)
    aligned = info_nce(x, x, 0.1)
    shuffled = info_nce(x, x.roll(1, dims=0), 0.1)
    assert aligned < math.log(16) < shuffled


def test_info_nce_rejects_mismatched_batches():
    with pytest.raises(ValueError, match="batch sizes differ"):
        info_nce(torch.randn(4, 3), torch.randn(5, 3))


def test_retrieval_accuracy_by_hand():
    x = torch.eye(4)
    assert retrieval_accuracy(x, x).item() == 1.0
    assert retrieval_accuracy(x, x.roll(1, dims=0)).item() == 0.0
    k = x.clone()
    k[[0, 1]] = k[[1, 0]]  # two of four swapped
    assert retrieval_accuracy(x, k).item() == 0.5


def _pairs(seed=0, b=6, d=5):
    g = torch.Generator().manual_seed(seed)
    return {t: (torch.randn(b, d, generator=g), torch.randn(b, d, generator=g)) for t in ("vv", "tt", "vt", "tv")}


def test_total_is_the_lambda_weighted_sum_of_terms():
    pairs = _pairs()
    lams = {"vv": 0.5, "tt": 2.0, "vt": 1.5, "tv": 0.25}
    crit = M2CURLLoss(M2CURLSettings(lambdas=lams, temperature=0.2))
    out = crit(pairs)
    assert set(out) == {"total", "vv", "tt", "vt", "tv"}
    for t in lams:
        assert out[t].item() == pytest.approx(info_nce(*pairs[t], temperature=0.2).item(), rel=1e-6)
    expected = sum(lams[t] * out[t] for t in lams)
    assert out["total"].item() == pytest.approx(expected.item(), rel=1e-6)


def test_zero_lambda_removes_the_term_and_its_gradient():
    pairs = {t: (q.requires_grad_(), k) for t, (q, k) in _pairs().items()}
    crit = M2CURLLoss(M2CURLSettings(lambdas={"vt": 0.0}))  # the others: 1
    out = crit(pairs)
    assert "vt" not in out and crit.active_terms == ("vv", "tt", "tv")
    out["total"].backward()
    assert pairs["vt"][0].grad is None
    assert pairs["vv"][0].grad is not None and pairs["vv"][0].grad.abs().sum() > 0


def test_loss_needs_every_active_pair_and_a_term():
    with pytest.raises(KeyError, match="tv"):
        M2CURLLoss()({t: p for t, p in _pairs().items() if t != "tv"})
    with pytest.raises(ValueError, match="no term"):
        M2CURLLoss(M2CURLSettings(lambdas=dict.fromkeys(TERMS, 0.0)))(_pairs())
    with pytest.raises(ValueError, match="temperature"):
        M2CURLSettings(temperature=0.0)
    with pytest.raises(ValueError, match="unknown term"):
        M2CURLSettings(lambdas={"xy": 1.0})
