"""What the shards of a dataset must be: each episode's keys, shapes and dtypes as its shard's spaces say,
shards of one dataset from one env and spaces, and each episode index once per collection."""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from m2r.data.format import DatasetError, fail
from m2r.data.writer import DatasetMeta


@dataclass(frozen=True, order=True)
class EpisodeRef:
    """One complete episode: where it is and how long (``length`` steps, ``length + 1`` frames)."""

    path: Path
    index: int
    length: int
    seed: int = -1
    episode_return: float = 0.0

    @property
    def name(self) -> str:
        return f"episode_{self.index}"

    @property
    def num_frames(self) -> int:
        return self.length + 1


@dataclass
class ShardInfo:
    path: Path
    meta: DatasetMeta
    episodes: list[EpisodeRef]
    incomplete: list[str]
    repaired: bool = False  # a killed writer's transaction was rolled back on open
    live_writer: int | None = None  # pid of a collector still writing it


def check_episode(path: Path, name: str, g: h5py.Group, meta: DatasetMeta) -> int:
    """Validate one complete episode group against the shard's spaces; returns its length N."""
    if "length" not in g.attrs:
        raise fail(path, f"{name}.attrs", "missing attr 'length'")
    n = int(g.attrs["length"])
    expected: dict[str, tuple[tuple[int, ...], np.dtype]] = {}
    for key, space in meta.observation_space.spaces.items():
        expected[f"observations/{key}"] = ((n + 1, *space.shape), np.dtype(space.dtype))
    expected["actions"] = ((n, *meta.action_space.shape), np.dtype(meta.action_space.dtype))
    expected["rewards"] = ((n,), np.dtype(np.float32))
    expected["terminations"] = ((n,), np.dtype(bool))
    expected["truncations"] = ((n,), np.dtype(bool))
    for key, (shape, dtype) in expected.items():
        obj = g.get(key)
        if obj is None:
            raise fail(path, f"{name}/{key}", "missing dataset")
        if not isinstance(obj, h5py.Dataset):
            raise fail(path, f"{name}/{key}", "not a dataset", "dataset", type(obj).__name__)
        if obj.dtype != dtype:
            raise fail(path, f"{name}/{key}", "wrong dtype", dtype, obj.dtype)
        if obj.shape != shape:
            raise fail(path, f"{name}/{key}", "wrong shape", shape, obj.shape)
    return n


def check_compatible(shards: Iterable[tuple[Path, DatasetMeta]]) -> None:
    """Raise when shards of one dataset come from different envs or spaces."""
    shards = list(shards)
    first_path, first = shards[0]
    ref = first.identity()
    for path, meta in shards[1:]:
        other = meta.identity()
        for key, value in ref.items():
            if other[key] != value:
                raise DatasetError(
                    f"shards from different datasets mixed: {first_path} has {key}={value}, "
                    f"but {path} has {key}={other[key]}"
                )


# The collector settings that decide what episode i of a collection holds (its env and policy seeds are
# a function of seed and i). Two collections that differ in one of them hold different episodes under
# the same indices (expert and random rollouts, two seeds), so they may share a dataset.
EPISODE_DEFINING_KEYS = ("policy", "seed", "expert_noise", "deterministic", "max_episode_steps")


def collection_of(meta: DatasetMeta) -> str:
    """What defines a shard's episodes (:data:`EPISODE_DEFINING_KEYS`), as one comparable string."""
    return json.dumps([meta.collector.get(k) for k in EPISODE_DEFINING_KEYS])


def check_unique_episodes(shards: Iterable[ShardInfo]) -> None:
    """Raise when two shards (or one shard twice) of the same collection hold the same episode index:
    one collection never reuses an index, so it is the same episode twice (a shard copied or given
    twice), which could land in both the training and the validation split. Shards of different
    collections (another policy, seed, expert noise, ...) may hold the same indices."""
    seen: dict[tuple[str, int], tuple[Path, EpisodeRef]] = {}
    for shard in shards:
        collection = collection_of(shard.meta)
        for e in shard.episodes:
            key = (collection, e.index)
            if key not in seen:
                seen[key] = (shard.path, e)
                continue
            first, other = seen[key]
            same = "the same file twice" if first.resolve() == shard.path.resolve() else "two files"
            what = (
                f"the same episode (seed {e.seed}) in {same}: a shard copied or given twice?"
                if other.seed == e.seed
                else f"different episodes (seeds {other.seed} and {e.seed}) with the same collector settings?"
            )
            raise DatasetError(
                f"episode {e.index} is in both {first} and {shard.path}: {what} Each episode index must occur "
                "once per collection in a dataset; remove one of the files"
            )
