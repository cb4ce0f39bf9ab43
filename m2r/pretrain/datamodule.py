"""The LightningDataModule of ``m2r pretrain``: episode-split HDF5 rollouts as frame batches.

Training and validation frames come from disjoint episodes (:func:`m2r.data.split_episodes`).
Training batches are reshuffled each epoch by a sampler seeded with ``(seed, epoch)``; on a resume
mid-epoch the sampler skips the batches the checkpointed run had already trained on, so a resumed
run sees the same batches as an uninterrupted one (single process; under DDP Lightning's
distributed sampler takes over and the interrupted epoch restarts). Validation batches are a fixed
random mix of held-out frames, all of ``val_batch_size`` (so retrieval chance is fixed); when the
held-out episodes have fewer frames than that, it shrinks to one batch of all of them, with a warning.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterator, Sequence
from typing import Any

import lightning as L
import torch
from torch.utils.data import DataLoader, Dataset, Sampler, Subset

from m2r.errors import InputError, M2RWarning


class EpochShuffleSampler(Sampler[int]):
    """A permutation of ``range(n)`` that depends only on ``(seed, epoch)``; Lightning calls ``set_epoch``."""

    def __init__(self, n: int, seed: int = 0, skip: int = 0) -> None:
        self.n, self.seed, self.epoch = n, seed, 0
        self.skip = skip  # indices to leave out of the next pass only (resuming mid-epoch)

    def set_epoch(self, epoch: int) -> None:
        self.epoch = epoch

    def __iter__(self) -> Iterator[int]:
        g = torch.Generator().manual_seed(self.seed * 100_003 + self.epoch)
        skip, self.skip = self.skip, 0
        return iter(torch.randperm(self.n, generator=g)[skip:].tolist())

    def __len__(self) -> int:
        return self.n


def image_spec(dataset: Dataset, modalities: Sequence[str]) -> dict[str, dict[str, int]]:
    """``{modality: {"in_channels", "image_size"}}`` read off the first frame (uint8 HWC)."""
    frame = dataset[0]
    spec = {}
    for m in modalities:
        if m not in frame:
            raise InputError(f"--modalities {m}: the dataset has no '{m}' images; it has {sorted(frame)}")
        h, w, c = frame[m].shape
        if h != w:
            raise InputError(f"'{m}' images are {h}x{w}; m2r encoders take square images")
        spec[m] = {"in_channels": int(c), "image_size": int(h)}
    return spec


def channel_stats(
    dataset: Dataset, modalities: Sequence[str], max_frames: int = 2048, seed: int = 0
) -> dict[str, dict[str, list[float]]]:
    """Per-channel mean and std (of pixel/255) over up to ``max_frames`` random frames."""
    n = len(dataset)
    g = torch.Generator().manual_seed(seed)
    idx = torch.randperm(n, generator=g)[: min(n, max_frames)].tolist()
    sums: dict[str, torch.Tensor] = {}
    sq: dict[str, torch.Tensor] = {}
    count = 0
    for i in idx:
        frame = dataset[i]
        for m in modalities:
            x = torch.as_tensor(frame[m]).double().div(255.0).flatten(0, 1)  # (H*W, C)
            sums[m] = sums.get(m, 0) + x.sum(0)
            sq[m] = sq.get(m, 0) + (x * x).sum(0)
        count += frame[modalities[0]].shape[0] * frame[modalities[0]].shape[1]
    stats = {}
    for m in modalities:
        mean = sums[m] / count
        std = (sq[m] / count - mean * mean).clamp_min(0).sqrt().clamp_min(1e-3)
        stats[m] = {"mean": mean.float().tolist(), "std": std.float().tolist()}
    return stats


class RolloutDataModule(L.LightningDataModule):
    """Frames of an m2r HDF5 dataset (a file, a folder of shards, a glob, or a list of those), split by episode."""

    def __init__(
        self,
        data: str | Sequence[str],
        modalities: Sequence[str] = ("visual", "tactile"),
        frame_stack: int = 1,
        batch_size: int = 128,
        val_batch_size: int = 64,
        val_fraction: float = 0.1,
        seed: int = 0,
        num_workers: int = 0,
        cache: bool = False,
        state: bool = False,
    ) -> None:
        """``state``: batches also hold each frame's privileged ``state`` (the auxiliary state loss's target)."""
        super().__init__()
        self.save_hyperparameters()
        self.data = str(data) if isinstance(data, (str, os.PathLike)) else [str(d) for d in data]
        self.modalities = tuple(modalities)
        self.train_set: Dataset | None = None
        self.val_set: Dataset | None = None

    def setup(self, stage: str | None = None) -> None:
        if self.train_set is not None:
            return
        from m2r.data import FrameDataset, split_episodes

        hp = self.hparams
        train_refs, val_refs = split_episodes(self.data, val_fraction=hp.val_fraction, seed=hp.seed)
        keys = (*self.modalities, "state") if hp.state else self.modalities
        common = {"keys": keys, "frame_stack": hp.frame_stack, "cache": hp.cache}
        self.train_set = FrameDataset(self.data, episodes=train_refs, **common)
        val = FrameDataset(self.data, episodes=val_refs, **common) if len(val_refs) else None
        if val is not None and len(val) < hp.val_batch_size:
            warnings.warn(
                f"--val-batch-size {hp.val_batch_size} is more than the {len(val)} frames of the "
                f"{len(val_refs)} held-out episodes of {self.data}: validating on one batch of {len(val)} "
                f"(retrieval chance 1/{len(val)}); raise --val-fraction for more",
                M2RWarning,
                stacklevel=2,
            )
            hp.val_batch_size = len(val)
        if val is not None:  # a fixed random mix of held-out frames, the same at every evaluation
            order = torch.randperm(len(val), generator=torch.Generator().manual_seed(hp.seed)).tolist()
            val = Subset(val, order)
        self.val_set = val
        if len(self.train_set) < hp.batch_size:
            raise InputError(
                f"--batch-size {hp.batch_size}: expected at most the {len(self.train_set)} frames of the "
                f"{len(train_refs)} training episodes of {self.data}"
            )

    def image_spec(self) -> dict[str, dict[str, int]]:
        self.setup()
        return image_spec(self.train_set, self.modalities)

    def channel_stats(self, max_frames: int = 2048) -> dict[str, dict[str, list[float]]]:
        self.setup()
        return channel_stats(self.train_set, self.modalities, max_frames, seed=self.hparams.seed)

    def train_states(self) -> Any:
        """The ``state`` of every training frame, ``(N, D)`` (a data module made with ``state=True``)."""
        self.setup()
        return self.train_set.low_dim("state")

    def _loader(self, dataset: Dataset, batch_size: int, sampler: Sampler | None) -> DataLoader:
        workers = self.hparams.num_workers
        return DataLoader(
            dataset,
            batch_size=batch_size,
            sampler=sampler,
            shuffle=False,
            drop_last=True,
            num_workers=workers,
            persistent_workers=workers > 0,
            pin_memory=torch.cuda.is_available(),
        )

    def train_dataloader(self) -> DataLoader:
        bs = self.hparams.batch_size
        sampler = EpochShuffleSampler(len(self.train_set), self.hparams.seed, skip=self._resume_skip() * bs)
        return self._loader(self.train_set, bs, sampler)

    def _resume_skip(self) -> int:
        """Batches of the current epoch a restored (single-process) run has already trained on."""
        trainer = self.trainer
        if trainer is None or trainer.world_size > 1 or not trainer.fit_loop.restarting:
            return 0
        done = trainer.fit_loop.epoch_loop.batch_progress.current.processed
        return done % (len(self.train_set) // self.hparams.batch_size)

    def val_dataloader(self) -> Any:
        if self.val_set is None:
            return []
        return self._loader(self.val_set, self.hparams.val_batch_size, None)
