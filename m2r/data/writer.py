"""Writing shards: one episode at a time, each in one crash-safe transaction (see :mod:`.journal`)."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np
from gymnasium import spaces

from m2r.data.chunks import write_deflated
from m2r.data.format import (
    DEFAULT_COMPRESSION,
    EPISODE_RE,
    FORMAT,
    FORMAT_VERSION,
    LIBVER,
    STATE_KEY,
    compression_kwargs,
    deflate_level,
    dumps,
    episode_name,
    fail,
    is_image,
    space_to_json,
)
from m2r.data.journal import Journal, journal_path


@dataclass
class DatasetMeta:
    """What a shard's root attrs say: the env, the stored spaces, who collected it."""

    env_id: str
    env_kwargs: dict[str, Any]
    observation_space: spaces.Dict  # the stored keys (env keys + "state")
    action_space: spaces.Space
    env_observation_keys: list[str]
    state_names: list[str] | None = None
    collector: dict[str, Any] = field(default_factory=dict)
    m2r_version: str = ""
    format_version: int = FORMAT_VERSION

    def root_attrs(self) -> dict[str, Any]:
        from m2r import __version__

        attrs: dict[str, Any] = {
            "format": FORMAT,
            "format_version": self.format_version,
            "env_id": self.env_id,
            "env_kwargs": dumps(self.env_kwargs),
            "observation_space": dumps(space_to_json(self.observation_space)),
            "action_space": dumps(space_to_json(self.action_space)),
            "env_observation_keys": dumps(list(self.env_observation_keys)),
            "m2r_version": self.m2r_version or __version__,
            "collector": dumps(self.collector),
        }
        if self.state_names is not None:
            attrs["state_names"] = dumps(list(self.state_names))
        return attrs

    def identity(self) -> dict[str, str]:
        """The attrs that must agree between shards of one dataset (and on resume); the env kwargs with the
        env's defaults filled in, so a shard collected without ``--image-size`` matches one with the default."""
        from m2r.envs import effective_kwargs

        attrs = {**self.root_attrs(), "env_kwargs": dumps(effective_kwargs(self.env_id, self.env_kwargs))}
        return {k: attrs[k] for k in ("env_id", "env_kwargs", "observation_space", "action_space")}


@dataclass
class Episode:
    """One finished episode in memory: N+1 observations per key, N of everything else."""

    index: int
    seed: int | None
    observations: dict[str, np.ndarray]
    actions: np.ndarray
    rewards: np.ndarray
    terminations: np.ndarray
    truncations: np.ndarray
    attrs: dict[str, Any] = field(default_factory=dict)

    @property
    def length(self) -> int:
        return len(self.actions)

    @property
    def episode_return(self) -> float:
        return float(np.sum(self.rewards, dtype=np.float64))


_NO_STATE = np.zeros(0, np.float32)


class EpisodeRecorder:
    """Accumulates ``reset``/``step`` results into an :class:`Episode`.

    ``observations/state`` is the observation's ``state`` when the env observes it, else
    ``info["state"]`` (m2r tasks always provide it), else an empty ``(0,)`` float32 row.
    """

    def __init__(self, observation_space: spaces.Dict, action_space: spaces.Space):
        self._obs_space = observation_space
        self._action_dtype = np.dtype(action_space.dtype)
        self._obs: dict[str, list[np.ndarray]] = {}
        self._actions: list[np.ndarray] = []
        self._rewards: list[float] = []
        self._terms: list[bool] = []
        self._truncs: list[bool] = []
        self._ret = 0.0
        self._last_info: Mapping[str, Any] = {}

    def _add_obs(self, obs: Mapping[str, Any], info: Mapping[str, Any]) -> None:
        row = {}
        for key in self._obs_space.spaces:
            if key == STATE_KEY:
                value = obs[STATE_KEY] if STATE_KEY in obs else info.get(STATE_KEY, _NO_STATE)
            else:
                value = obs[key]
            row[key] = np.array(value, dtype=self._obs_space[key].dtype)  # a copy: envs may reuse buffers
        for key, value in row.items():
            self._obs.setdefault(key, []).append(value)
        self._last_info = info

    def reset(self, obs: Mapping[str, Any], info: Mapping[str, Any]) -> None:
        self._add_obs(obs, info)

    def step(
        self,
        action: Any,
        obs: Mapping[str, Any],
        reward: float,
        terminated: bool,
        truncated: bool,
        info: Mapping[str, Any],
    ) -> None:
        self._actions.append(np.array(action, dtype=self._action_dtype))
        self._rewards.append(float(reward))
        self._ret += float(reward)
        self._terms.append(bool(terminated))
        self._truncs.append(bool(truncated))
        self._add_obs(obs, info)

    @property
    def length(self) -> int:
        return len(self._actions)

    def finish(self, index: int, seed: int | None) -> Episode:
        """The episode so far; the recorder is not reused after this."""
        attrs: dict[str, Any] = {
            "terminated": bool(self._terms[-1]) if self._terms else False,
            "truncated": bool(self._truncs[-1]) if self._truncs else False,
        }
        for key in ("is_success", "success"):
            if key in self._last_info:
                attrs["success"] = bool(self._last_info[key])
                break
        return Episode(
            index=index,
            seed=seed,
            observations={k: np.stack(v) for k, v in self._obs.items()},
            actions=np.stack(self._actions) if self._actions else np.zeros((0, 0), self._action_dtype),
            rewards=np.asarray(self._rewards, dtype=np.float32),
            terminations=np.asarray(self._terms, dtype=bool),
            truncations=np.asarray(self._truncs, dtype=bool),
            attrs=attrs | {"return": self._ret},
        )


def write_episode_group(f: h5py.File, ep: Episode, compression: str) -> None:
    """Write ``ep`` as ``/episode_<index>`` with the ``complete`` attr last."""
    comp = compression_kwargs(compression)
    level = deflate_level(compression)
    g = f.create_group(episode_name(ep.index))
    obs = g.create_group("observations")
    for key, arr in ep.observations.items():
        if not is_image(arr.shape[1:], arr.dtype):
            obs.create_dataset(key, data=arr)
        elif level is not None:  # gzip: m2r deflates the frames itself (see .chunks)
            write_deflated(obs, key, arr, level)
        else:
            obs.create_dataset(key, data=arr, chunks=(1, *arr.shape[1:]), **comp)
    g.create_dataset("actions", data=ep.actions)
    g.create_dataset("rewards", data=ep.rewards.astype(np.float32))
    g.create_dataset("terminations", data=ep.terminations.astype(bool))
    g.create_dataset("truncations", data=ep.truncations.astype(bool))
    g.attrs["index"] = ep.index
    g.attrs["seed"] = -1 if ep.seed is None else int(ep.seed)
    g.attrs["length"] = ep.length
    for k, v in {"return": ep.episode_return, **ep.attrs}.items():
        g.attrs[k] = v
    g.attrs["complete"] = True


def create_shard(path: str | os.PathLike, meta: DatasetMeta) -> None:
    """Create an empty shard (root attrs only) atomically: it either exists whole or not at all."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        with h5py.File(tmp, "w", libver=LIBVER) as f:
            for k, v in meta.root_attrs().items():
                f.attrs[k] = v
        try:
            os.link(tmp, path)  # unlike a rename, never replaces an existing file
        except FileExistsError:
            raise
        except OSError:  # a filesystem without hard links
            if path.exists():
                raise FileExistsError(f"{path} already exists") from None
            os.replace(tmp, path)
    finally:
        Path(tmp).unlink(missing_ok=True)


def remove_shard(path: str | os.PathLike) -> None:
    """Delete a shard and its journal (for ``--overwrite``)."""
    Path(path).unlink(missing_ok=True)
    journal_path(path).unlink(missing_ok=True)


class ShardWriter:
    """Appends complete episodes to one existing shard file; one transaction per episode.

    Opening takes the shard's journal lock (one writer per shard), repairs what a killed writer
    left, and deletes episode groups whose ``complete`` attr is not true.
    """

    def __init__(self, path: str | os.PathLike, compression: str = DEFAULT_COMPRESSION, fsync: bool = True):
        self.path = Path(path)
        self.compression = compression
        compression_kwargs(compression)  # validate early
        self._journal = Journal(self.path, fsync=fsync)
        self.recovered = self._journal.recovered
        try:
            self.complete, self.dropped = self._scan()
        except BaseException:
            self._journal.close()
            raise

    def _scan(self) -> tuple[set[int], list[str]]:
        complete, broken = set(), []
        with h5py.File(self.path, "r", locking=False) as f:
            for name in f:
                m = EPISODE_RE.match(name)
                if m is None:
                    continue
                if bool(f[name].attrs.get("complete", False)):
                    complete.add(int(m.group(1)))
                else:
                    broken.append(name)
        if broken:
            with self._transaction() as f:
                for name in broken:
                    del f[name]
        return complete, broken

    @contextlib.contextmanager
    def _transaction(self):
        jf = self._journal.begin()
        try:
            with h5py.File(jf, "a", libver=LIBVER) as f:
                yield f
            jf.commit()
        except BaseException:
            jf.abort()
            raise
        finally:
            jf.close()

    def write(self, ep: Episode) -> None:
        """Append ``ep``; when this returns, the episode survives any crash."""
        if ep.index in self.complete:
            raise fail(self.path, episode_name(ep.index), "episode already exists")
        with self._transaction() as f:
            write_episode_group(f, ep, self.compression)
        self.complete.add(ep.index)

    def close(self) -> None:
        self._journal.close()

    def __enter__(self) -> ShardWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
