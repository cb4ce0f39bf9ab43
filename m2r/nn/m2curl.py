"""The M2CURL model: online encoders and heads, their momentum copies, and L_MM (see :mod:`m2r.losses`).

This is the core both stages call. Pretraining (:mod:`m2r.pretrain`) and joint RL (``m2r.rl``) do

    out = m2curl.loss(view1, view2)      # {"total", "vv", "tt", "vt", "tv"} for the active terms
    (out["total"] * weight).backward(); optimizer.step()
    m2curl.momentum_update()             # after each optimizer step

where the views are two independent augmentations of the same batch (e.g. :class:`m2r.augment.RandomCrop`).
The online encoder (``m2curl.encoder``) is the features extractor of the RL policy.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Iterator, Mapping

import torch
from torch import nn

from m2r.losses import TERMS, M2CURLLoss, key_head, retrieval_accuracy
from m2r.nn.encoders import MultimodalEncoder
from m2r.nn.heads import ProjectionHead
from m2r.settings import M2CURLSettings


class M2CURL(nn.Module):
    """Momentum multimodal contrastive learning over a :class:`MultimodalEncoder`, as ``settings`` say
    (:class:`~m2r.settings.M2CURLSettings`: λ per term, temperature, momentum α, head sizes; default: the paper's).

    Terms whose modalities the encoder lacks are dropped (one modality alone is single-modality
    CURL: only L_VV or L_TT). Heads are built for the active terms and for the heads their keys
    need: with λ_VT ≠ 0 but λ_TV = 0, the online H_tv still exists (it gets no gradient, so it is
    frozen) because the momentum H*_tv that makes L_VT's keys is its EMA copy.

    The momentum side (``momentum_encoder``, ``momentum_heads``) is an exact copy at construction,
    never receives gradients, and follows ``θ_m ← α θ_m + (1 − α) θ`` on :meth:`momentum_update`.
    """

    def __init__(self, encoder: MultimodalEncoder, settings: M2CURLSettings | None = None) -> None:
        super().__init__()
        settings = M2CURLSettings() if settings is None else settings
        self.settings = settings
        self.momentum = settings.momentum
        self.encoder = encoder
        available = set(encoder.modalities)
        lams = {t: (lam if set(TERMS[t]) <= available else 0.0) for t, lam in settings.lambdas.items()}
        self.criterion = M2CURLLoss(dataclasses.replace(settings, lambdas=lams))
        active = self.criterion.active_terms
        if not active:
            raise ValueError(
                f"no M2CURL term is active for modalities {sorted(available)} and λ={lams}: "
                "the loss needs 'visual' and/or 'tactile' with a non-zero λ"
            )
        needed = sorted(set(active) | {key_head(t) for t in active}, key=list(TERMS).index)
        self.heads = nn.ModuleDict(
            {
                h: ProjectionHead(encoder.encoders[TERMS[h][0]].features_dim, settings.hidden_dim, settings.proj_dim)
                for h in needed
            }
        )
        for h in needed:
            if h not in active:
                self.heads[h].requires_grad_(False)
        self.momentum_encoder = copy.deepcopy(encoder).requires_grad_(False)
        self.momentum_heads = copy.deepcopy(self.heads).requires_grad_(False)

    @property
    def active_terms(self) -> tuple[str, ...]:
        return self.criterion.active_terms

    def online_parameters(self) -> Iterator[nn.Parameter]:
        """The trainable parameters (online encoders and heads); the optimizer takes these."""
        for p in [*self.encoder.parameters(), *self.heads.parameters()]:
            if p.requires_grad:
                yield p

    def _pairs(
        self,
        view1: Mapping[str, torch.Tensor],
        view2: Mapping[str, torch.Tensor],
        online_features: Mapping[str, torch.Tensor] | None = None,
    ) -> dict[str, tuple[torch.Tensor, torch.Tensor]]:
        terms = self.active_terms
        queries = {TERMS[t][0] for t in terms}
        keys = {TERMS[t][1] for t in terms}
        if online_features is not None:
            z = {m: online_features[m] for m in queries}
        else:
            z = {m: self.encoder.encode(m, view1[m]) for m in queries}
        with torch.no_grad():
            zk = {m: self.momentum_encoder.encode(m, view2[m]) for m in keys}
            k = {t: self.momentum_heads[key_head(t)](zk[TERMS[t][1]]) for t in terms}
        return {t: (self.heads[t](z[TERMS[t][0]]), k[t]) for t in terms}

    def loss(
        self,
        view1: Mapping[str, torch.Tensor] | None,
        view2: Mapping[str, torch.Tensor],
        online_features: Mapping[str, torch.Tensor] | None = None,
    ) -> dict[str, torch.Tensor]:
        """L_MM and its active terms: view 1 → online queries, view 2 → momentum keys (no gradient).

        ``online_features`` (``{modality: f(view1)}``) lets a caller that has already encoded view 1
        with the online encoder, as the RL update has, skip encoding it again (``view1`` may be None).
        """
        return self.criterion(self._pairs(view1, view2, online_features))

    forward = loss

    @torch.no_grad()
    def retrieval(
        self,
        view1: Mapping[str, torch.Tensor],
        view2: Mapping[str, torch.Tensor],
        online_features: Mapping[str, torch.Tensor] | None = None,
    ) -> dict[str, torch.Tensor]:
        """Top-1 cross-modal retrieval within the batch for the inter-modal terms present.

        ``v2t``: each visual query (H_vt ∘ f_v) against all tactile keys (H*_tv ∘ m_t), the pairing L_VT
        trains; ``t2v`` likewise for L_TV. Chance is 1 / batch size. ``online_features``: as in :meth:`loss`.
        """
        out = {}
        for term, name in (("vt", "v2t"), ("tv", "t2v")):
            if term in self.heads and key_head(term) in self.momentum_heads:  # both modalities present
                q_mod, k_mod = TERMS[term]
                z = online_features[q_mod] if online_features is not None else self.encoder.encode(q_mod, view1[q_mod])
                q = self.heads[term](z)
                k = self.momentum_heads[key_head(term)](self.momentum_encoder.encode(k_mod, view2[k_mod]))
                out[name] = retrieval_accuracy(q, k)
        return out

    @torch.no_grad()
    def momentum_update(self, momentum: float | None = None) -> None:
        """EMA of the online encoders and heads into the momentum copies (call after each optimizer step)."""
        a = self.momentum if momentum is None else float(momentum)
        for online, target in ((self.encoder, self.momentum_encoder), (self.heads, self.momentum_heads)):
            src = [p.detach() for p in online.parameters()]
            dst = [p.detach() for p in target.parameters()]
            torch._foreach_mul_(dst, a)
            torch._foreach_add_(dst, src, alpha=1.0 - a)
            for b_dst, b_src in zip(target.buffers(), online.buffers()):
                b_dst.copy_(b_src)
