"""InfoNCE and the M2CURL multimodal contrastive loss L_MM (the paper's method section).

Terms are named by (query modality, key modality) letters: ``vv`` and ``tt`` are intra-modal,
``vt`` and ``tv`` inter-modal. For term ``ab`` the query is ``H_ab(f_a(view 1 of a))`` (online) and
the key is ``H*_ba(m_b(view 2 of b))`` (momentum), so that

    L_VV = InfoNCE(H_vv(f_v(v1)), H*_vv(m_v(v2)))     L_TT = InfoNCE(H_tt(f_t(t1)), H*_tt(m_t(t2)))
    L_VT = InfoNCE(H_vt(f_v(v1)), H*_tv(m_t(t2)))     L_TV = InfoNCE(H_tv(f_t(t1)), H*_vt(m_v(v2)))
    L_MM = λ_VV L_VV + λ_TT L_TT + λ_VT L_VT + λ_TV L_TV
"""

from __future__ import annotations

from collections.abc import Mapping

import torch
import torch.nn.functional as F
from torch import nn

from m2r.settings import TERMS, M2CURLSettings

__all__ = ["TERMS", "M2CURLLoss", "info_nce", "key_head", "retrieval_accuracy", "similarity"]


def key_head(term: str) -> str:
    """The momentum head that makes the keys of ``term``: the term reversed (``vt`` → ``tv``)."""
    return term[::-1]


def similarity(query: torch.Tensor, key: torch.Tensor, temperature: float = 1.0) -> torch.Tensor:
    """Cosine-similarity logits ``normalize(q) · normalize(k)ᵀ / τ``, shape ``(B_q, B_k)``."""
    return F.normalize(query, dim=-1) @ F.normalize(key, dim=-1).T / temperature


def info_nce(query: torch.Tensor, key: torch.Tensor, temperature: float = 0.1) -> torch.Tensor:
    """InfoNCE with in-batch negatives: row ``i`` of ``query`` has its positive in row ``i`` of ``key``.

    ``cross_entropy(normalize(q) · normalize(k)ᵀ / τ, arange(B))``, averaged over the batch. The key is
    not detached here: the caller decides (M2CURL computes keys without gradient).
    """
    if query.shape[0] != key.shape[0]:
        raise ValueError(f"query and key batch sizes differ: {query.shape[0]} vs {key.shape[0]}")
    logits = similarity(query, key, temperature)
    return F.cross_entropy(logits, torch.arange(query.shape[0], device=query.device))


@torch.no_grad()
def retrieval_accuracy(query: torch.Tensor, key: torch.Tensor) -> torch.Tensor:
    """Top-1 retrieval: the fraction of queries whose most similar key is their own (chance 1/B)."""
    hits = similarity(query, key).argmax(dim=1) == torch.arange(query.shape[0], device=query.device)
    return hits.float().mean()


class M2CURLLoss(nn.Module):
    """L_MM from (query, key) pairs per term, with the λ of each term and the temperature τ of ``settings``.

    ``forward(pairs)`` takes ``{term: (query, key)}`` for every active term (λ ≠ 0) and returns
    ``{"total": L_MM, term: L_term, ...}``. A term with λ = 0 is inactive: it is not computed, has
    no entry in the result and contributes no gradient.
    """

    def __init__(self, settings: M2CURLSettings | None = None) -> None:
        super().__init__()
        settings = M2CURLSettings() if settings is None else settings
        self.lambdas = dict(settings.lambdas)
        self.temperature = settings.temperature

    @property
    def active_terms(self) -> tuple[str, ...]:
        return tuple(t for t, lam in self.lambdas.items() if lam != 0)

    def forward(self, pairs: Mapping[str, tuple[torch.Tensor, torch.Tensor]]) -> dict[str, torch.Tensor]:
        active = self.active_terms
        if not active:
            raise ValueError("every λ is 0: the M2CURL loss has no term")
        missing = [t for t in active if t not in pairs]
        if missing:
            raise KeyError(f"active loss term(s) {missing} have no (query, key) pair")
        out = {t: info_nce(*pairs[t], temperature=self.temperature) for t in active}
        out_total = sum(self.lambdas[t] * out[t] for t in active)
        return {"total": out_total, **out}

    def extra_repr(self) -> str:
        lams = ", ".join(f"λ_{t}={v:g}" for t, v in self.lambdas.items())
        return f"{lams}, temperature={self.temperature:g}"
