"""Collecting rollouts: :func:`collect` (behind :func:`m2r.data.collect` and ``m2r collect``).

The parts, one job each: :mod:`~m2r.data.episodes` (the env, seeds, one episode),
:mod:`~m2r.data.policies`, :mod:`~m2r.data.layout` (where the shards go), :mod:`~m2r.data.resume`
(what may be overwritten or resumed), :mod:`~m2r.data.workers` (processes) and
:mod:`~m2r.data.progress` (the bar and the result). This module puts them in order.
"""

from __future__ import annotations

import os
import socket
from collections.abc import Mapping
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import gymnasium as gym
import yaml

from m2r.atomic import atomic_write_text
from m2r.data.episodes import collection_env, collection_env_spec, episode_seeds, stored_spaces
from m2r.data.format import DEFAULT_COMPRESSION, CollectError, compression_kwargs
from m2r.data.journal import JournalError
from m2r.data.layout import Layout, check_out
from m2r.data.policies import PolicySpec, make_policy, policy_name
from m2r.data.progress import CollectResult, Progress
from m2r.data.resume import check_replaceable, check_resumable, resumed_episodes
from m2r.data.settings import CollectSettings
from m2r.data.workers import Job, run_jobs
from m2r.data.writer import DatasetMeta, ShardWriter, remove_shard
from m2r.tasks import trusts_env_argument

__all__ = ["CollectError", "CollectResult", "collect"]


def _check_arguments(
    workers: int, num_shards: int, shard_index: int, episodes: int, resume: bool, overwrite: bool, compression: str
) -> None:
    """The arguments of :func:`collect` that need no file or env to check."""
    if workers < 1 or num_shards < 1 or not 0 <= shard_index < num_shards or episodes < 0:
        raise CollectError(
            f"need workers >= 1, num_shards >= 1, 0 <= shard_index < num_shards, episodes >= 0; got "
            f"workers={workers}, num_shards={num_shards}, shard_index={shard_index}, episodes={episodes}"
        )
    if resume and overwrite:
        raise CollectError("--resume and --overwrite exclude each other")
    try:
        compression_kwargs(compression)
    except ValueError as err:
        raise CollectError(str(err)) from None


def _dataset_meta(
    spec: gym.envs.registration.EnvSpec,
    env_id: str,
    env_kwargs: dict[str, Any],
    seed: int,
    max_episode_steps: int | None,
    policy: PolicySpec,
    expert_noise: float,
    deterministic: bool,
    trust_pickle: bool,
) -> DatasetMeta:
    """The dataset's env and spaces, from one env reset with episode 0's seed; ``collector`` holds the
    state's source. The policy is built once too, so that a bad one fails here, not in a worker."""
    env = collection_env(spec, env_kwargs, max_episode_steps)
    try:
        obs, info = env.reset(seed=episode_seeds(seed, 0)[0])
        obs_space, state_source = stored_spaces(env, obs, info)
        state_names = getattr(env.unwrapped, "state_names", None)
        meta = DatasetMeta(
            env_id=env_id,
            env_kwargs=env_kwargs,
            observation_space=obs_space,
            action_space=env.action_space,
            env_observation_keys=list(env.observation_space.spaces),
            state_names=[str(s) for s in state_names] if state_names is not None else None,
            collector={"state_source": state_source},
        )
        make_policy(policy, env, expert_noise, deterministic, trust_pickle)
    finally:
        env.close()
    return meta


def _repair_and_check(
    existing: list[Path], meta: DatasetMeta, compression: str, fsync: bool, result: CollectResult
) -> set[int]:
    """Resume: repair each shard a killed collector left, check it matches, and return its finished episodes."""
    done: set[int] = set()
    for p in existing:
        try:
            w = ShardWriter(p, compression, fsync=fsync)
        except JournalError as err:
            raise CollectError(f"cannot resume: {err}") from None
        with w:
            check_resumable(p, meta)
            done |= w.complete
            if w.recovered:
                result.repaired.append(p)
    return done


@trusts_env_argument  # named by the caller (m2r collect: on the command line, or a preset it checked)
def collect(
    env_id: str | CollectSettings,
    env_kwargs: Mapping[str, Any] | None = None,
    policy: PolicySpec = "random",
    episodes: int = 10,
    out: str | os.PathLike = "data/rollouts.h5",
    workers: int = 1,
    seed: int = 0,
    *,
    shard_index: int = 0,
    num_shards: int = 1,
    compression: str = DEFAULT_COMPRESSION,
    resume: bool = False,
    overwrite: bool = False,
    max_episode_steps: int | None = None,
    expert_noise: float = 0.0,
    deterministic: bool = False,
    progress: bool = True,
    fsync: bool = True,
    command: str | None = None,
    config: Mapping[str, Any] | None = None,
    trust_pickle: bool = False,
) -> CollectResult:
    """Collect ``episodes`` episodes (this machine's slice of them) into ``out``.

    ``collect(settings)`` takes a :class:`~m2r.data.settings.CollectSettings` (what ``m2r collect`` passes)
    and writes its :meth:`~m2r.data.settings.CollectSettings.dataset_config` beside the dataset; the other
    collection arguments are then not used. ``collect(env_id, env_kwargs, policy, ...)`` is the same with the
    settings as arguments (``progress``: the inverse of ``no_progress``); ``config``, when given, is written
    instead (:func:`collect` called with arguments writes none by default).

    ``out`` ending in ``.h5``/``.hdf5`` is one file (one worker, one machine); anything else is a
    folder of shards, one per worker. An existing dataset is never replaced unless ``overwrite``
    (and only when it is an m2r dataset); ``resume`` continues it, collecting only the episodes it
    lacks and keeping every one it holds (a smaller ``episodes`` is raised to them, with a warning).
    With nothing there ``resume`` starts the dataset (``m2r collect --resume`` refuses that instead).
    ``policy`` is ``"random"``, ``"expert"``, a path to an SB3 zip, or a picklable ``factory(env) ->
    policy``; an SB3 zip that is not an ``m2r finetune`` model needs ``trust_pickle`` (SB3 unpickles it:
    it runs the file's code). The config is written beside the dataset before collection starts:
    ``<out stem>.config.yaml`` for a file, ``config.yaml`` (``config-shard-<i>.yaml``) in a folder.
    The module of a ``module:EnvId`` ``env_id`` is imported (the caller names it: see
    :func:`m2r.tasks.check_env_module` for ids read from files).
    """
    if isinstance(env_id, CollectSettings):
        s = env_id
        config = s.dataset_config() if config is None else config
    else:
        s = CollectSettings(
            env=env_id, env_kwargs=dict(env_kwargs or {}), policy=policy, episodes=episodes, out=os.fspath(out),
            workers=workers, seed=seed, shard_index=shard_index, num_shards=num_shards, compression=compression,
            resume=resume, overwrite=overwrite, max_episode_steps=max_episode_steps, expert_noise=expert_noise,
            deterministic=deterministic, no_progress=not progress, trust_pickle=trust_pickle,
        )  # fmt: skip
    return _collect(s, fsync, command, config)


def _collect(s: CollectSettings, fsync: bool, command: str | None, config: Mapping[str, Any] | None) -> CollectResult:
    """:func:`collect` of settings ``s``."""
    _check_arguments(s.workers, s.num_shards, s.shard_index, s.episodes, s.resume, s.overwrite, s.compression)
    s.validate()
    env_kwargs, policy, seed, episodes = s.env_options(), s.policy, s.seed, s.episodes
    layout = Layout.of(s.out, s.workers, s.shard_index, s.num_shards)
    check_out(layout)
    existing = layout.existing()
    if existing and not (s.resume or s.overwrite):
        raise CollectError(
            f"{existing[0] if layout.single_file else layout.out} already holds a dataset "
            f"({len(existing)} shard file(s)); pass --resume to continue it or --overwrite to replace it"
        )
    check_replaceable(existing, "overwrite" if s.overwrite else "resume")

    spec = collection_env_spec(s.env)
    meta = _dataset_meta(spec, s.env, env_kwargs, seed, s.max_episode_steps, policy, s.expert_noise, s.deterministic,
                         s.trust_pickle)  # fmt: skip
    meta.collector = {
        "policy": policy_name(policy),
        "seed": seed,
        "episodes": episodes,
        "num_shards": s.num_shards,
        "shard_index": s.shard_index,
        "expert_noise": s.expert_noise,
        "deterministic": s.deterministic,
        "max_episode_steps": s.max_episode_steps,
        "compression": s.compression,
        **meta.collector,  # state_source
        "seeding": "numpy SeedSequence(seed, spawn_key=(episode,)) -> (env seed, policy seed)",
        "command": command,
        "host": socket.gethostname(),
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }

    result = CollectResult(out=layout.out, shards=[], requested=0, skipped=0)
    if s.overwrite:
        for p in existing:
            remove_shard(p)
        existing = []
    done = _repair_and_check(existing, meta, s.compression, fsync, result)
    for tmp in layout.stale_temporaries():  # a shard being created when a collector was killed
        tmp.unlink(missing_ok=True)
    if existing:  # the dataset is what it holds: config.yaml and new shards record that
        episodes = meta.collector["episodes"] = resumed_episodes(episodes, done, layout.out)
        config = None if config is None else {**config, "episodes": episodes}
    if config is not None:
        atomic_write_text(layout.config_path(), yaml.safe_dump(dict(config), sort_keys=True))

    mine = list(range(s.shard_index, episodes, s.num_shards))
    todo = [e for e in mine if e not in done]
    result.requested, result.skipped = len(mine), len(mine) - len(todo)
    n_jobs = min(s.workers, len(todo))
    jobs = [
        Job(w, layout.shard(w), todo[w::n_jobs], spec, env_kwargs, s.max_episode_steps, policy, s.expert_noise,
            s.deterministic, seed, s.compression, fsync, meta, trust_pickle=s.trust_pickle)
        for w in range(n_jobs)
    ]  # fmt: skip
    bar = Progress(len(mine), result.skipped, not s.no_progress, result)
    try:
        result.interrupted = not run_jobs(jobs, bar) if jobs else False
    finally:
        bar.close()
    result.shards = sorted(set(existing) | {j.path for j in jobs if j.path.exists()})
    return result
