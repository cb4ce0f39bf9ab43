"""HDF5 rollout datasets: format, crash-safe writer, reader, torch datasets, collection.

- :func:`collect` plays a policy in a Gymnasium env and writes shards (``m2r collect`` wraps it).
- :func:`resolve_shards`, :func:`read_info` / :class:`DatasetInfo`, :func:`load_episode` read.
- :func:`split_episodes` splits by episode; :class:`FrameDataset` serves frames to torch.

``FrameDataset`` imports torch on first use, so collection workers and ``m2r info`` stay light.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from m2r.data.collector import collect
from m2r.data.episodes import episode_seeds
from m2r.data.format import COMPRESSIONS, FORMAT, FORMAT_VERSION, CollectError, DatasetError
from m2r.data.journal import JournalError, recover
from m2r.data.progress import CollectResult
from m2r.data.reader import (
    DatasetInfo,
    EpisodeRef,
    load_episode,
    read_info,
    resolve_shards,
    split_episodes,
)
from m2r.data.summary import summarize
from m2r.data.writer import DatasetMeta, Episode, EpisodeRecorder, ShardWriter, create_shard

if TYPE_CHECKING:
    from m2r.data.dataset import FrameDataset

__all__ = [
    "COMPRESSIONS",
    "FORMAT",
    "FORMAT_VERSION",
    "CollectError",
    "CollectResult",
    "DatasetError",
    "DatasetInfo",
    "DatasetMeta",
    "Episode",
    "EpisodeRecorder",
    "EpisodeRef",
    "FrameDataset",
    "JournalError",
    "ShardWriter",
    "collect",
    "create_shard",
    "episode_seeds",
    "load_episode",
    "read_info",
    "recover",
    "resolve_shards",
    "split_episodes",
    "summarize",
]


def __getattr__(name: str) -> Any:
    if name == "FrameDataset":
        from m2r.data.dataset import FrameDataset

        return FrameDataset
    raise AttributeError(f"module 'm2r.data' has no attribute {name!r}")
