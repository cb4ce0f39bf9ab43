"""What a collection may do with the dataset already at its output: overwrite it, or resume it."""

from __future__ import annotations

import warnings
from pathlib import Path

from m2r.data.format import CollectError, DatasetError
from m2r.data.journal import writer_pid
from m2r.data.reader import open_h5, read_meta
from m2r.data.structure import EPISODE_DEFINING_KEYS
from m2r.data.writer import DatasetMeta
from m2r.errors import M2RWarning

# collector attrs a resume must share with the dataset: what its episodes are, this machine's slice of
# them, and one compression (m2r info, sizes and read speed stay uniform)
RESUME_KEYS = (*EPISODE_DEFINING_KEYS, "num_shards", "shard_index", "compression")


def check_resumable(path: Path, meta: DatasetMeta) -> None:
    """Refuse to resume ``path`` with another env, spaces or collector settings than it was made with."""
    with open_h5(path) as f:
        old = read_meta(path, f)
    before = old.identity()
    for key, value in meta.identity().items():
        if before[key] != value:
            raise CollectError(f"cannot resume {path}: it has {key}={before[key]}, this run has {value}")
    for key in RESUME_KEYS:
        if old.collector.get(key) != meta.collector.get(key):
            raise CollectError(
                f"cannot resume {path}: it was collected with {key}={old.collector.get(key)!r}, "
                f"this run has {key}={meta.collector.get(key)!r}"
            )


def check_replaceable(paths: list[Path], action: str) -> None:
    """``--overwrite`` and ``--resume`` touch only m2r datasets that no live collector is writing."""
    for path in paths:
        if not path.is_file():
            raise CollectError(f"refusing to {action} {path}: it is not a file (expected an m2r dataset .h5)")
        try:
            with open_h5(path) as f:
                read_meta(path, f)
        except DatasetError as err:
            raise CollectError(f"refusing to {action} {path}: it is not an m2r dataset ({err})") from None
        pid = writer_pid(path)
        if pid is not None and action == "overwrite":
            raise CollectError(f"refusing to overwrite {path}: it is being written by another process (pid {pid})")


def resumed_episodes(episodes: int, done: set[int], out: Path) -> int:
    """The episode count of a resumed dataset: the one asked for, or more when it already holds more."""
    held = max(done) + 1 if done else 0
    if episodes >= held:
        return episodes
    warnings.warn(
        f"--episodes {episodes} is ignored: {out} already holds episodes up to index {held - 1} and a resume "
        f"never removes any; the dataset stays at {held} episodes",
        M2RWarning,
        stacklevel=3,
    )
    return held
