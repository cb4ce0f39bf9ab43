"""Encoder features of held-out frames, and 2-D projections of them (PCA; t-SNE or UMAP when installed).

    encoder = m2r.load_encoder(path)
    feats, states = heldout_features(encoder, "data/quickstart/dataset", split=pretraining_split(path))
    xy = pca(feats).coords   # or project(feats, "tsne") where scikit-learn is installed

The held-out episodes are those :func:`m2r.data.split_episodes` leaves out, as the probe scores them.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

# method -> the module it needs (None: numpy alone)
PROJECTIONS: dict[str, str | None] = {"pca": None, "tsne": "sklearn", "umap": "umap"}


@dataclass
class Projection:
    """A fitted PCA: ``coords = (x - mean) @ components.T``, components sorted by explained variance."""

    coords: np.ndarray  # (n, k)
    components: np.ndarray  # (k, d), unit rows
    mean: np.ndarray  # (d,)
    explained_variance_ratio: np.ndarray  # (k,), of the total variance of x

    def transform(self, x: np.ndarray) -> np.ndarray:
        """Project other points with the same mean and components."""
        return (np.asarray(x, dtype=np.float64) - self.mean) @ self.components.T


def pca(x: np.ndarray, k: int = 2) -> Projection:
    """Principal components of the rows of ``x`` (SVD of the centred data). Signs are fixed so that the
    largest loading of each component is positive, which makes the result deterministic."""
    x = np.asarray(x, dtype=np.float64)
    if x.ndim != 2 or len(x) < 2:
        raise ValueError(f"pca needs an (n >= 2, d) array, got shape {x.shape}")
    k = min(k, *x.shape)
    mean = x.mean(axis=0)
    _, s, vt = np.linalg.svd(x - mean, full_matrices=False)
    comps = vt[:k]
    signs = np.sign(comps[np.arange(k), np.abs(comps).argmax(axis=1)])
    comps = comps * np.where(signs == 0, 1.0, signs)[:, None]
    var = s**2
    total = var.sum()
    ratio = var[:k] / total if total > 0 else np.zeros(k)
    return Projection((x - mean) @ comps.T, comps, mean, ratio)


def projection_methods() -> list[str]:
    """The 2-D projections available here: ``pca`` always, ``tsne`` with scikit-learn, ``umap`` with umap-learn."""
    return [m for m, module in PROJECTIONS.items() if module is None or importlib.util.find_spec(module) is not None]


def standardize(x: np.ndarray) -> np.ndarray:
    """Each column to zero mean and unit std (constant columns to 0)."""
    x = np.asarray(x, dtype=np.float64)
    std = x.std(axis=0)
    return (x - x.mean(axis=0)) / np.where(std > 0, std, 1.0)


def project(x: np.ndarray, method: str = "pca", seed: int = 0, **kwargs: Any) -> np.ndarray:
    """``(n, 2)`` coordinates of the rows of ``x`` by ``method`` (see :func:`projection_methods`).

    ``pca`` projects the raw features; t-SNE and UMAP run on standardised features (``kwargs`` go to
    ``sklearn.manifold.TSNE`` or ``umap.UMAP``).
    """
    if method not in PROJECTIONS:
        raise ValueError(f"unknown projection {method!r}; expected one of {list(PROJECTIONS)}")
    if method not in projection_methods():
        raise ImportError(f"projection {method!r} needs the package {PROJECTIONS[method]!r}, which is not installed")
    if method == "pca":
        return pca(x, 2).coords
    z = standardize(x)
    if method == "tsne":
        from sklearn.manifold import TSNE

        perplexity = kwargs.pop("perplexity", min(30.0, max(1.0, (len(z) - 1) / 3)))
        tsne = TSNE(n_components=2, init="pca", random_state=seed, perplexity=perplexity, **kwargs)
        return tsne.fit_transform(z)
    import umap

    return umap.UMAP(n_components=2, random_state=seed, **kwargs).fit_transform(z)


def random_init_like(encoder: Any, seed: int = 0) -> Any:
    """A fresh encoder of ``encoder``'s config (architecture, image sizes, input normalisation), weights drawn
    with torch seed ``seed``, in eval mode without gradients: the baseline of ``m2r probe --random-init``."""
    import torch

    from m2r.nn import MultimodalEncoder

    with torch.random.fork_rng():
        torch.manual_seed(seed)
        fresh = MultimodalEncoder.from_config(encoder.config())
    return fresh.eval().requires_grad_(False)


def heldout_features(
    encoder: Any,
    data: Any,
    split: Mapping[str, Any] | None = None,
    max_frames: int | None = None,
    batch_size: int = 256,
    device: str = "cpu",
) -> tuple[np.ndarray, np.ndarray]:
    """``(features, states)`` of the frames of the held-out episodes of a dataset.

    ``split`` is ``{"val_fraction", "seed"}`` of :func:`m2r.data.split_episodes`, by default the probe's
    (which is ``m2r pretrain``'s default); pass :func:`m2r.checkpoint.pretraining_split` of the encoder's
    file to use the episodes it was not pretrained on. ``max_frames`` keeps that many evenly spaced frames.
    """
    from torch.utils.data import Subset

    from m2r.data import FrameDataset, read_info, split_episodes
    from m2r.probe import DEFAULT_SPLIT, extract_features, frame_stack_of

    info = read_info(data)
    split = dict(split or DEFAULT_SPLIT)
    _, held_out = split_episodes(info, val_fraction=float(split["val_fraction"]), seed=int(split["seed"]))
    if not held_out:
        raise ValueError(f"the split {split} holds out no episode of {len(info.episodes)}")
    modalities = list(encoder.modalities)
    base = {m: int(info.observation_space[m].shape[-1]) for m in modalities}
    dataset: Any = FrameDataset(
        data, keys=(*modalities, "state"), episodes=held_out, frame_stack=frame_stack_of(encoder, base)
    )
    if max_frames is not None and len(dataset) > max_frames:
        dataset = Subset(dataset, np.linspace(0, len(dataset) - 1, max_frames).round().astype(int).tolist())
    return extract_features(encoder, dataset, batch_size=batch_size, device=device)
