"""HDF5 rollout datasets: format, crash-safe writer, reader, torch datasets, collection.

- :func:`collect` plays a policy in a Gymnasium env and writes shards (``m2r collect`` wraps it).
- :func:`resolve_shards`, :func:`read_info` / :class:`DatasetInfo`, :func:`load_episode` read.
- :func:`split_episodes` splits by episode; :class:`FrameDataset` serves frames to torch.

Attributes are imported on first use (``FrameDataset`` imports torch), so collection workers, ``m2r info``
and the CLI's parsers (:class:`CollectSettings`) stay light.
"""

from __future__ import annotations

import importlib
from typing import Any

# name -> module; imported on first use, so that m2r.data.settings stays light for the CLI's parsers
_LAZY = {
    "collect": "m2r.data.collector",
    "CollectSettings": "m2r.data.settings",
    "episode_seeds": "m2r.data.episodes",
    "COMPRESSIONS": "m2r.data.format",
    "FORMAT": "m2r.data.format",
    "FORMAT_VERSION": "m2r.data.format",
    "CollectError": "m2r.data.format",
    "DatasetError": "m2r.data.format",
    "JournalError": "m2r.data.journal",
    "recover": "m2r.data.journal",
    "CollectResult": "m2r.data.progress",
    "DatasetInfo": "m2r.data.reader",
    "EpisodeRef": "m2r.data.reader",
    "load_episode": "m2r.data.reader",
    "read_info": "m2r.data.reader",
    "resolve_shards": "m2r.data.reader",
    "split_episodes": "m2r.data.reader",
    "summarize": "m2r.data.summary",
    "DatasetMeta": "m2r.data.writer",
    "Episode": "m2r.data.writer",
    "EpisodeRecorder": "m2r.data.writer",
    "ShardWriter": "m2r.data.writer",
    "create_shard": "m2r.data.writer",
    "FrameDataset": "m2r.data.dataset",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'm2r.data' has no attribute {name!r}")
