"""Reading datasets: resolve shards, validate them, list episodes, load episodes, split by episode."""

from __future__ import annotations

import glob
import hashlib
import json
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np
from gymnasium import spaces

from m2r.data.format import (
    EPISODE_RE,
    FORMAT,
    ROOT_ATTRS,
    STEP_KEYS,
    SUPPORTED_VERSIONS,
    DatasetError,
    fail,
    is_image,
    space_from_json,
)
from m2r.data.journal import JournalError, recover, writer_pid
from m2r.data.structure import (
    EpisodeRef,
    ShardInfo,
    check_compatible,
    check_episode,
    check_unique_episodes,
)
from m2r.data.writer import DatasetMeta
from m2r.errors import InputError

Spec = str | os.PathLike | Sequence[str | os.PathLike]
SHARD_SUFFIXES = (".h5", ".hdf5")


def _natural_key(p: Path) -> list[Any]:
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", str(p))]


def _candidates(spec: Spec) -> list[Path]:
    if isinstance(spec, (list, tuple)):
        out: list[Path] = []
        for s in spec:
            out += [p for p in _candidates(s) if p not in out]
        return out
    path = Path(spec)
    if path.is_dir():
        found = sorted((p for p in path.iterdir() if p.suffix in SHARD_SUFFIXES and p.is_file()), key=_natural_key)
        if not found:
            raise DatasetError(f"{path}: folder holds no .h5 shards")
        return found
    if path.is_file():
        return [path]
    if glob.has_magic(str(spec)):
        found = sorted((Path(p) for p in glob.glob(str(spec)) if Path(p).is_file()), key=_natural_key)
        if not found:
            raise DatasetError(f"{spec}: glob matches no files")
        return found
    raise DatasetError(f"{path}: no such file or folder")


def open_h5(path: str | os.PathLike, **h5py_kwargs: Any) -> h5py.File:
    """Open a shard read-only after repairing what a killed collector left; errors name the file.

    HDF5 file locking is off for readers (it fails on many cluster filesystems, and m2r's writer
    has its own lock, see :mod:`m2r.data.journal`).
    """
    path = Path(path)
    try:
        recover(path)
    except JournalError as err:
        raise DatasetError(str(err)) from None
    except FileNotFoundError:
        pass
    try:
        return h5py.File(path, "r", locking=False, **h5py_kwargs)
    except FileNotFoundError:
        raise DatasetError(f"{path}: no such file") from None
    except OSError as err:
        msg = str(err)
        m = re.search(r"truncated file: eof = (\d+).*stored_eof = (\d+)", msg)
        if m:
            raise DatasetError(
                f"{path}: truncated file ({m.group(1)} bytes on disk, its header says {m.group(2)}); "
                "an interrupted copy or download?"
            ) from None
        if "signature not found" in msg:
            size = path.stat().st_size if path.exists() else 0
            raise DatasetError(f"{path}: not an HDF5 file ({size} bytes, no HDF5 signature)") from None
        raise DatasetError(f"{path}: HDF5 cannot open it: {msg}") from None


def read_meta(path: Path, f: h5py.File) -> DatasetMeta:
    """Validate and parse a shard's root attrs."""
    attrs = f.attrs
    if "format" not in attrs:
        raise fail(path, "/", "not an m2r rollout file: no 'format' attr", f"format={FORMAT!r}", "none")
    if attrs["format"] != FORMAT:
        raise fail(path, "format", "not an m2r rollout file", repr(FORMAT), repr(attrs["format"]))
    version = int(attrs.get("format_version", -1))
    if version not in SUPPORTED_VERSIONS:
        raise fail(
            path,
            "format_version",
            "unknown format version (written by a newer m2r? upgrade m2r)",
            " or ".join(map(str, SUPPORTED_VERSIONS)),
            version,
        )
    for key in ROOT_ATTRS:
        if key not in attrs:
            raise fail(path, key, "missing root attr")

    def js(key: str) -> Any:
        try:
            return json.loads(attrs[key])
        except (TypeError, ValueError) as err:
            raise fail(path, key, f"root attr is not valid JSON: {err}") from None

    try:
        obs_space = space_from_json(js("observation_space"))
        action_space = space_from_json(js("action_space"))
    except (KeyError, TypeError, ValueError) as err:
        raise fail(path, "observation_space/action_space", f"cannot parse the space: {err}") from None
    if not isinstance(obs_space, spaces.Dict):
        raise fail(path, "observation_space", "must be a Dict space", "Dict", type(obs_space).__name__)
    return DatasetMeta(
        env_id=str(attrs["env_id"]),
        env_kwargs=js("env_kwargs"),
        observation_space=obs_space,
        action_space=action_space,
        env_observation_keys=js("env_observation_keys"),
        state_names=js("state_names") if "state_names" in attrs else None,
        collector=js("collector"),
        m2r_version=str(attrs["m2r_version"]),
        format_version=version,
    )


def scan_shard(path: str | os.PathLike, validate: bool = True) -> ShardInfo:
    """Read one shard's meta and episode list (only ``complete`` episodes count)."""
    path = Path(path)
    try:
        repaired = recover(path)
    except (JournalError, FileNotFoundError):
        repaired = False  # open_h5 says why
    with open_h5(path) as f:
        meta = read_meta(path, f)
        episodes, incomplete = [], []
        try:
            for name in f:
                m = EPISODE_RE.match(name)
                if m is None:
                    continue
                g = f[name]
                if not bool(g.attrs.get("complete", False)):
                    incomplete.append(name)
                    continue
                n = check_episode(path, name, g, meta) if validate else int(g.attrs["length"])
                seed, ret = int(g.attrs.get("seed", -1)), float(g.attrs.get("return", 0.0))
                episodes.append(EpisodeRef(path, int(m.group(1)), n, seed, ret))
        except (OSError, KeyError, RuntimeError) as err:  # HDF5's own structures do not read back
            raise DatasetError(f"{path}: HDF5 cannot read it ({' '.join(str(err).split())}): a damaged file?") from None
    episodes.sort(key=lambda e: e.index)
    return ShardInfo(path, meta, episodes, incomplete, repaired, writer_pid(path))


def resolve_shards(spec: Spec) -> list[Path]:
    """The shard files of a dataset spec (a file, a folder of ``*.h5``, a glob, or a list of those).

    Every file is checked to be an m2r rollout file; errors name the file.
    """
    paths = _candidates(spec)
    metas = []
    for p in paths:
        with open_h5(p) as f:
            metas.append((p, read_meta(p, f)))
    check_compatible(metas)
    return paths


@dataclass
class DatasetInfo:
    """A validated dataset: its shards, what they hold, and every complete episode."""

    shards: list[ShardInfo]
    meta: DatasetMeta = field(init=False)

    def __post_init__(self) -> None:
        if not self.shards:
            raise DatasetError("a dataset needs at least one shard")
        check_compatible((s.path, s.meta) for s in self.shards)
        check_unique_episodes(self.shards)
        self.meta = self.shards[0].meta

    @classmethod
    def open(cls, spec: Spec, validate: bool = True) -> DatasetInfo:
        return cls([scan_shard(p, validate=validate) for p in _candidates(spec)])

    @property
    def paths(self) -> list[Path]:
        return [s.path for s in self.shards]

    @property
    def env_id(self) -> str:
        return self.meta.env_id

    @property
    def env_kwargs(self) -> dict[str, Any]:
        return self.meta.env_kwargs

    @property
    def observation_space(self) -> spaces.Dict:
        """The stored observations (env keys plus ``state``)."""
        return self.meta.observation_space

    @property
    def env_observation_space(self) -> spaces.Dict:
        """The env's own observation space."""
        return spaces.Dict({k: self.meta.observation_space[k] for k in self.meta.env_observation_keys})

    @property
    def action_space(self) -> spaces.Space:
        return self.meta.action_space

    @property
    def state_names(self) -> list[str] | None:
        return self.meta.state_names

    @property
    def image_keys(self) -> list[str]:
        return [k for k, s in self.observation_space.spaces.items() if is_image(s.shape, s.dtype)]

    @property
    def episodes(self) -> list[EpisodeRef]:
        return [e for s in self.shards for e in s.episodes]

    @property
    def incomplete(self) -> list[tuple[Path, str]]:
        return [(s.path, name) for s in self.shards for name in s.incomplete]

    @property
    def num_steps(self) -> int:
        return sum(e.length for e in self.episodes)

    @property
    def num_frames(self) -> int:
        return sum(e.num_frames for e in self.episodes)


def read_info(spec: Spec, validate: bool = True) -> DatasetInfo:
    """Open and validate a dataset (see :class:`DatasetInfo`)."""
    return DatasetInfo.open(spec, validate=validate)


def load_episode(ref: EpisodeRef, keys: Sequence[str] | None = None) -> dict[str, Any]:
    """All of one episode in memory: ``observations`` (dict), ``actions``, ``rewards``, ... and ``attrs``."""
    with open_h5(ref.path) as f:
        g = f.get(ref.name)
        if g is None:
            raise fail(ref.path, ref.name, "missing episode")
        obs_group = g["observations"]
        names = list(obs_group) if keys is None else list(keys)
        obs = {}
        for k in names:
            if k not in obs_group:
                raise fail(
                    ref.path,
                    f"{ref.name}/observations/{k}",
                    "missing dataset",
                    f"one of {sorted(obs_group)}",
                    k,
                )
            obs[k] = obs_group[k][()]
        out: dict[str, Any] = {"observations": obs}
        for k in STEP_KEYS:
            out[k] = g[k][()]
        out["attrs"] = {k: (v.item() if isinstance(v, np.generic) else v) for k, v in g.attrs.items()}
        return out


def _split_key(seed: int, e: EpisodeRef) -> bytes:
    return hashlib.blake2b(f"{seed}:{e.index}:{e.seed}".encode(), digest_size=8).digest()


def split_episodes(
    spec: Spec | DatasetInfo, val_fraction: float = 0.1, seed: int = 0
) -> tuple[list[EpisodeRef], list[EpisodeRef]]:
    """Split the complete episodes into (train, validation), never cutting an episode.

    Deterministic and independent of how episodes are spread over shards: episodes are ranked by
    a hash of (seed, episode index, episode seed) and the first ``round(n * val_fraction)`` (at
    least one when ``val_fraction > 0`` and there are two or more episodes) go to validation.
    Both lists come back in dataset order.
    """
    if not 0.0 <= val_fraction < 1.0:
        raise InputError(f"val_fraction must be in [0, 1), got {val_fraction}")
    info = spec if isinstance(spec, DatasetInfo) else DatasetInfo.open(spec)
    episodes = info.episodes
    if not episodes:
        raise DatasetError(f"{', '.join(map(str, info.paths))}: no complete episodes")
    n_val = round(len(episodes) * val_fraction)
    if val_fraction > 0 and len(episodes) >= 2:
        n_val = min(max(n_val, 1), len(episodes) - 1)
    ranked = sorted(range(len(episodes)), key=lambda i: _split_key(seed, episodes[i]))
    val_ids = set(ranked[:n_val])
    train = [e for i, e in enumerate(episodes) if i not in val_ids]
    val = [e for i, e in enumerate(episodes) if i in val_ids]
    return train, val
