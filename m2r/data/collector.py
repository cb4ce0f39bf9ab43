"""Collecting rollouts (behind :func:`m2r.data.collect`): envs, policies, seeds, workers, resume.

Episode ``e`` (global index) gets its env and policy seeds from ``(seed, e)`` alone, so the data do
not depend on the number of workers or machines. Machine ``i`` of ``n`` (``shard_index``,
``num_shards``) collects the episodes ``e`` with ``e % n == i``; its worker ``w`` of ``W`` collects
every ``W``-th of those, into its own shard file.
"""

from __future__ import annotations

import contextlib
import errno
import importlib
import multiprocessing as mp
import os
import queue as queue_mod
import re
import signal
import socket
import sys
import time
import traceback
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from m2r.data.format import DEFAULT_COMPRESSION, STATE_KEY, DatasetError, compression_kwargs
from m2r.data.journal import JournalError, writer_pid
from m2r.data.reader import SHARD_SUFFIXES, open_h5, read_meta
from m2r.data.writer import DatasetMeta, EpisodeRecorder, ShardWriter, create_shard, remove_shard
from m2r.errors import M2RWarning, debug_enabled, env_error, is_disk_error, one_line

PolicySpec = str | Callable[[gym.Env], Any]
SHARD_NAME = re.compile(r"^shard-\d{3,}-w\d{2,}\.h5$")  # Layout.shard's names
SB3_ALGOS = ("PPO", "SAC", "TD3", "A2C", "DDPG", "DQN")


class CollectError(RuntimeError):
    """Collection cannot start or a worker failed."""


# --- seeds, envs, policies -------------------------------------------------------------------


def episode_seeds(seed: int, index: int) -> tuple[int, int]:
    """``(env seed, policy seed)`` of global episode ``index``: a function of ``(seed, index)`` only."""
    env_seed, policy_seed = np.random.SeedSequence(seed, spawn_key=(index,)).generate_state(2)
    return int(env_seed), int(policy_seed)


def env_spec(env_id: str) -> gym.envs.registration.EnvSpec:
    """The registered spec of ``env_id``; ``module:EnvId`` imports ``module``, ``m2r/...`` m2r.envs."""
    name = env_id
    if ":" in env_id:
        module, name = env_id.split(":", 1)
        try:
            importlib.import_module(module)
        except ImportError as err:
            raise CollectError(f"--env {env_id}: cannot import module {module!r}: {err}") from None
    elif env_id.startswith("m2r/"):
        try:
            importlib.import_module("m2r.envs")
        except ImportError as err:
            raise CollectError(f"--env {env_id}: m2r.envs is not available: {err}") from None
    try:
        return gym.spec(name)
    except gym.error.Error as err:
        raise CollectError(f"--env {env_id}: {err}") from None


def make_env(
    spec: gym.envs.registration.EnvSpec, env_kwargs: Mapping[str, Any], max_episode_steps: int | None = None
) -> gym.Env:
    kwargs = dict(env_kwargs)
    if max_episode_steps:
        kwargs["max_episode_steps"] = max_episode_steps
    try:
        return gym.make(spec, **kwargs)
    except (TypeError, ValueError, gym.error.Error) as err:  # an unknown kwarg, a bad value
        raise CollectError(env_error(spec.id, kwargs, err)) from None


def stored_spaces(env: gym.Env, obs: Mapping[str, Any], info: Mapping[str, Any]) -> tuple[spaces.Dict, str]:
    """The stored observation space (env keys + ``state``) and where ``state`` comes from."""
    obs_space = env.observation_space
    if not isinstance(obs_space, spaces.Dict):
        raise CollectError(
            f"env {env.spec.id if env.spec else env}: observation space must be a Dict, got {type(obs_space).__name__}"
        )
    for k, s in obs_space.spaces.items():
        if not isinstance(s, (spaces.Box, spaces.Discrete, spaces.MultiDiscrete, spaces.MultiBinary)):
            raise CollectError(f"observation key {k!r}: {type(s).__name__} subspaces cannot be stored (flat Dict only)")
    if STATE_KEY in obs_space.spaces:
        source, state = "observation", np.asarray(obs[STATE_KEY])
    elif STATE_KEY in info:
        source, state = "info", np.asarray(info[STATE_KEY])
    else:
        source, state = "none", np.zeros(0, np.float32)
    state_space = spaces.Box(-np.inf, np.inf, state.shape, np.float32)
    return spaces.Dict({**obs_space.spaces, STATE_KEY: state_space}), source


class RandomPolicy:
    """Uniform samples of the action space, from a per-episode seed."""

    def __init__(self, env: gym.Env):
        self.space = env.action_space

    def reset(self, seed: int) -> None:
        self.space.seed(seed)

    def __call__(self, obs: Any, info: Any) -> Any:
        return self.space.sample()


class ExpertPolicy:
    """The task's scripted expert, ``m2r.envs.expert_policy``, rebuilt with each episode's seed."""

    def __init__(self, env: gym.Env, noise: float = 0.0):
        try:
            from m2r.envs import expert_policy
        except ImportError as err:
            raise CollectError(f"--policy expert needs m2r.envs.expert_policy: {err}") from None
        self._make = lambda seed: expert_policy(env, noise=noise, seed=seed)
        try:
            self._act = self._make(None)
        except (TypeError, ValueError) as err:
            raise CollectError(f"--policy expert: {err}") from None

    def reset(self, seed: int) -> None:
        self._act = self._make(seed)

    def __call__(self, obs: Any, info: Any) -> Any:
        return self._act(obs, info)


class SB3Policy:
    """A Stable-Baselines3 model zip: an ``m2r finetune`` model, rebuilt from its run's ``config.yaml``
    and loaded as tensors only (:mod:`m2r.rl.sb3_zip`); with ``trust_pickle`` also any SB3 zip (PPO,
    SAC, TD3, A2C, DDPG or DQN), which SB3 unpickles -- running any code the file holds."""

    def __init__(self, path: str | os.PathLike, deterministic: bool = False, trust_pickle: bool = False):
        self.deterministic = deterministic
        path = Path(path)
        if (path.parent / "config.yaml").is_file():
            from m2r.checkpoint import CheckpointError

            try:
                self.model = _m2r_model(path)
                return
            except CheckpointError:
                if not trust_pickle:
                    raise
        if not trust_pickle:
            raise CollectError(
                f"--policy {path}: not an m2r finetune model (no config.yaml beside it); loading another SB3 zip "
                "unpickles it, which runs any code the file holds: pass --trust-pickle only for a file you trust "
                "as much as a program"
            )
        import stable_baselines3 as sb3

        errors = []
        for name in SB3_ALGOS:
            try:
                self.model = getattr(sb3, name).load(path, device="cpu")
                break
            except Exception as err:  # the wrong algorithm raises anything from KeyError to TypeError
                errors.append(f"{name}: {type(err).__name__}: {err}")
        else:
            raise CollectError(f"--policy {path}: not loadable as an SB3 model:\n  " + "\n  ".join(errors))

    def reset(self, seed: int) -> None:
        import torch

        torch.manual_seed(seed)

    def __call__(self, obs: Any, info: Any) -> Any:
        return self.model.predict(obs, deterministic=self.deterministic)[0]


def _m2r_model(path: Path) -> Any:
    """The model of an ``m2r finetune`` run (``config.yaml`` beside ``path``), without unpickling."""
    from m2r.rl.sb3_zip import run_config
    from m2r.rl.train import load_model, make_run_env

    cfg = run_config(path)
    env = make_run_env(cfg, path.parent, 1, 0, subproc=False, training=False)
    try:
        return load_model(path, env, cfg, device="cpu")
    finally:
        env.close()


def make_policy(
    policy: PolicySpec, env: gym.Env, expert_noise: float = 0.0, deterministic: bool = False, trust_pickle: bool = False
) -> Any:
    """A policy object (``__call__(obs, info) -> action``, optional ``reset(seed)``) from a spec."""
    if callable(policy):
        return policy(env)
    if policy == "random":
        return RandomPolicy(env)
    if policy == "expert":
        return ExpertPolicy(env, expert_noise)
    path = Path(policy)
    if path.suffix == ".zip" or path.exists():
        if not path.exists():
            raise CollectError(f"--policy {policy}: no such file")
        return SB3Policy(path, deterministic, trust_pickle)
    raise CollectError(f"--policy {policy!r}: expected expert, random or a path to an SB3 model .zip")


def policy_name(policy: PolicySpec) -> str:
    if callable(policy):
        return f"{getattr(policy, '__module__', '?')}:{getattr(policy, '__qualname__', repr(policy))}"
    return str(policy)


def run_episode(
    env: gym.Env,
    policy: Any,
    recorder: EpisodeRecorder,
    index: int,
    seed: int,
    on_step: Callable[[], None] | None = None,
):
    """Play global episode ``index`` to its end and return it as an :class:`~m2r.data.writer.Episode`."""
    env_seed, policy_seed = episode_seeds(seed, index)
    if hasattr(policy, "reset"):
        policy.reset(policy_seed)
    obs, info = env.reset(seed=env_seed)
    recorder.reset(obs, info)
    while True:
        action = policy(obs, info)
        obs, reward, terminated, truncated, info = env.step(action)
        recorder.step(action, obs, reward, terminated, truncated, info)
        if on_step is not None:
            on_step()
        if terminated or truncated:
            return recorder.finish(index, env_seed)


# --- layout ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Layout:
    """Where a collection writes: one file, or a folder with ``shard-<i>-w<w>.h5`` per worker."""

    out: Path
    shard_index: int = 0
    single_file: bool = False

    @classmethod
    def of(cls, out: str | os.PathLike, workers: int, shard_index: int, num_shards: int) -> Layout:
        out = Path(out)
        if out.suffix in SHARD_SUFFIXES:
            if workers != 1 or num_shards != 1:
                raise CollectError(
                    f"--out {out} is one file; with --workers {workers} / --num-shards {num_shards} "
                    f"give a folder (e.g. --out {out.with_suffix('')}) to hold one shard per worker"
                )
            return cls(out, 0, True)
        return cls(out, shard_index, False)

    def shard(self, worker: int) -> Path:
        return self.out if self.single_file else self.out / f"shard-{self.shard_index:03d}-w{worker:02d}.h5"

    def existing(self) -> list[Path]:
        """This machine's shard files already on disk."""
        if self.single_file:
            return [self.out] if self.out.exists() else []
        if not self.out.is_dir():
            return []
        return sorted(self.out.glob(f"shard-{self.shard_index:03d}-w*.h5"))

    def stale_temporaries(self) -> list[Path]:
        """Half-created shards (``create_shard``'s temporary files) of this machine."""
        folder = self.out.parent if self.single_file else self.out
        pattern = f".{self.out.name}.*.tmp" if self.single_file else f".shard-{self.shard_index:03d}-w*.h5.*.tmp"
        return sorted(folder.glob(pattern)) if folder.is_dir() else []

    def foreign_files(self) -> list[Path]:
        """``.h5`` files in a shard folder that no collection named: readers would take them as shards."""
        if self.single_file or not self.out.is_dir():
            return []
        return sorted(p for p in self.out.iterdir() if p.suffix in SHARD_SUFFIXES and not SHARD_NAME.match(p.name))

    def config_path(self) -> Path:
        if self.single_file:
            return self.out.with_suffix(".config.yaml")
        return self.out / ("config.yaml" if self.shard_index == 0 else f"config-shard-{self.shard_index:03d}.yaml")


# --- workers ---------------------------------------------------------------------------------


@dataclass
class Job:
    """What one worker does: play ``episodes`` and append them to ``path``."""

    worker: int
    path: Path
    episodes: list[int]
    env_spec: Any
    env_kwargs: dict[str, Any]
    max_episode_steps: int | None
    policy: PolicySpec
    expert_noise: float
    deterministic: bool
    seed: int
    compression: str
    fsync: bool
    meta: DatasetMeta
    trust_pickle: bool = False


def run_job(job: Job, report: Callable[[tuple], None], should_stop: Callable[[], bool] = lambda: False) -> None:
    """Run a worker's episodes in this process; ``report`` gets progress messages (tuples).

    A full disk is an ``OSError(ENOSPC)`` that names the shard (whatever HDF5 or the journal said).
    """
    try:
        _run_job(job, report, should_stop)
    except OSError as err:
        if not is_disk_error(err):
            raise
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(job.path)) from err


def _run_job(job: Job, report: Callable[[tuple], None], should_stop: Callable[[], bool]) -> None:
    env = make_env(job.env_spec, job.env_kwargs, job.max_episode_steps)
    try:
        policy = make_policy(job.policy, env, job.expert_noise, job.deterministic, job.trust_pickle)
        if not job.path.exists():
            create_shard(job.path, job.meta)
        with ShardWriter(job.path, job.compression, fsync=job.fsync) as writer:
            pending = [0]
            last = [time.monotonic()]

            def on_step() -> None:
                pending[0] += 1
                now = time.monotonic()
                if now - last[0] > 0.2:
                    report(("steps", job.worker, pending[0]))
                    pending[0], last[0] = 0, now

            for index in job.episodes:
                if should_stop():
                    break
                if index in writer.complete:
                    continue
                recorder = EpisodeRecorder(job.meta.observation_space, job.meta.action_space)
                ep = run_episode(env, policy, recorder, index, job.seed, on_step)
                writer.write(ep)
                report(("steps", job.worker, pending[0]))
                pending[0] = 0
                report(("episode", job.worker, index, ep.length, ep.episode_return, ep.attrs.get("success")))
    finally:
        env.close()


def _die_with_parent() -> None:
    """Linux: SIGKILL this worker when the collector dies, however it dies."""
    with contextlib.suppress(Exception):
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


def _worker_main(job: Job, q: Any, stop: Any) -> None:
    _die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides: finish the episode, or kill
    parent = mp.parent_process()
    if parent is not None and not parent.is_alive():
        return
    try:
        run_job(job, q.put, stop.is_set)
        q.put(("done", job.worker))
    except BaseException as err:
        summary = f"{type(err).__name__}: {one_line(err)}"
        q.put(("error", job.worker, summary, traceback.format_exc(), is_disk_error(err)))


# --- the collector ---------------------------------------------------------------------------


@dataclass
class CollectResult:
    """What :func:`collect` did."""

    out: Path
    shards: list[Path]
    requested: int  # episodes of this machine's slice
    skipped: int  # already present (resume)
    episodes: int = 0  # collected now
    steps: int = 0
    seconds: float = 0.0
    returns: list[float] = field(default_factory=list)
    lengths: list[int] = field(default_factory=list)
    successes: list[bool] = field(default_factory=list)
    interrupted: bool = False
    repaired: list[Path] = field(default_factory=list)

    @property
    def steps_per_second(self) -> float:
        return self.steps / self.seconds if self.seconds > 0 else 0.0


class _Progress:
    """The parent's tqdm bar: episodes, steps/s, ETA."""

    def __init__(self, total: int, initial: int, enabled: bool, result: CollectResult):
        from tqdm import tqdm

        self.result = result
        self.t0 = time.monotonic()
        self.bar = tqdm(
            total=total,
            initial=initial,
            unit="ep",
            desc="collect",
            disable=not enabled,
            dynamic_ncols=True,
            mininterval=0.5 if sys.stderr.isatty() else 15,
        )
        self._steps = 0

    def __call__(self, msg: tuple) -> None:
        kind = msg[0]
        if kind == "steps":
            self._steps += msg[2]
        elif kind == "episode":
            _, _, _index, length, ret, success = msg
            r = self.result
            r.episodes += 1
            r.returns.append(float(ret))
            r.lengths.append(int(length))
            if success is not None:
                r.successes.append(bool(success))
            self.bar.update(1)
        else:
            return
        dt = max(time.monotonic() - self.t0, 1e-9)
        self.bar.set_postfix_str(f"{self._steps} steps, {self._steps / dt:.1f} steps/s", refresh=False)

    def close(self) -> None:
        self.result.steps = self._steps
        self.result.seconds = time.monotonic() - self.t0
        self.bar.close()


def _check_resumable(path: Path, meta: DatasetMeta) -> None:
    with open_h5(path) as f:
        old = read_meta(path, f)
    for key, value in meta.identity().items():
        if old.identity()[key] != value:
            raise CollectError(f"cannot resume {path}: it has {key}={old.identity()[key]}, this run has {value}")
    for key in (
        "policy",
        "seed",
        "num_shards",
        "shard_index",
        "expert_noise",
        "deterministic",
        "max_episode_steps",
        "compression",  # one dataset, one compression (m2r info, sizes and read speed stay uniform)
    ):
        if old.collector.get(key) != meta.collector.get(key):
            raise CollectError(
                f"cannot resume {path}: it was collected with {key}={old.collector.get(key)!r}, "
                f"this run has {key}={meta.collector.get(key)!r}"
            )


def _check_replaceable(paths: list[Path], action: str) -> None:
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


def _check_out(layout: Layout) -> None:
    """An output that is what its name says and holds nothing a reader would mistake for this dataset."""
    if layout.single_file and layout.out.is_dir():
        raise CollectError(
            f"--out {layout.out} is a folder; a name ending in {'/'.join(SHARD_SUFFIXES)} is one dataset file"
        )
    if not layout.single_file and layout.out.exists() and not layout.out.is_dir():
        raise CollectError(f"--out {layout.out} exists and is not a folder")
    foreign = layout.foreign_files()
    if foreign:
        names = ", ".join(p.name for p in foreign[:5]) + (", ..." if len(foreign) > 5 else "")
        raise CollectError(
            f"--out {layout.out} holds .h5 files that are not shards of a collection ({names}); readers take "
            "every .h5 file of a folder as part of its dataset: collect into another folder"
        )


def _resumed_episodes(episodes: int, done: set[int], out: Path) -> int:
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


def _run(jobs: list[Job], progress: _Progress) -> bool:
    """Run the jobs (in-process for one, else one spawned process each); False when interrupted."""
    if len(jobs) == 1:
        try:
            run_job(jobs[0], progress)
        except KeyboardInterrupt:
            return False
        return True
    ctx = mp.get_context("spawn")
    q, stop = ctx.Queue(), ctx.Event()
    procs = {
        j.worker: ctx.Process(target=_worker_main, args=(j, q, stop), name=f"m2r-collect-{j.worker}") for j in jobs
    }
    for p in procs.values():
        p.start()
    running, interrupted, failure, disk_full = set(procs), False, None, None
    try:
        while running:
            try:
                try:
                    msg = q.get(timeout=0.5)
                except queue_mod.Empty:
                    for w in list(running):
                        if not procs[w].is_alive() and procs[w].exitcode != 0:
                            failure = failure or (
                                f"worker {w} died (exit code {procs[w].exitcode}); its finished episodes are saved"
                            )
                            running.discard(w)
                    if failure:
                        break
                    continue
                if msg[0] in ("done", "error"):
                    running.discard(msg[1])
                    if msg[0] == "error":
                        _, worker, summary, trace, disk = msg
                        failure = f"worker {worker} failed: {summary}"
                        disk_full = next(j.path for j in jobs if j.worker == worker) if disk else None
                        if debug_enabled():
                            print(f"worker {worker}:\n{trace}", file=sys.stderr)
                        break
                else:
                    progress(msg)
            except KeyboardInterrupt:
                if interrupted:
                    break  # a second Ctrl-C: stop now (the shards are crash-safe)
                interrupted = True
                stop.set()
                progress.bar.write("stopping after the current episodes (Ctrl-C again to stop now)", file=sys.stderr)
    finally:
        stop.set()
        for p in procs.values():
            p.join(timeout=0 if running else 5)
            if p.is_alive():
                p.terminate()
                p.join()
        with contextlib.suppress(Exception):  # messages sent before the end still count
            while True:
                msg = q.get_nowait()
                if msg[0] in ("steps", "episode"):
                    progress(msg)
    if disk_full is not None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(disk_full))
    if failure:
        raise CollectError(failure)
    return not interrupted


def collect(
    env_id: str,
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

    ``out`` ending in ``.h5``/``.hdf5`` is one file (one worker, one machine); anything else is a
    folder of shards, one per worker. An existing dataset is never replaced unless ``overwrite``
    (and only when it is an m2r dataset); ``resume`` continues it, collecting only the episodes it
    lacks and keeping every one it holds (a smaller ``episodes`` is raised to them, with a warning).
    With nothing there ``resume`` starts the dataset (``m2r collect --resume`` refuses that instead). ``policy`` is ``"random"``,
    ``"expert"``, a path to an SB3 zip, or a picklable ``factory(env) -> policy``; an SB3 zip that is
    not an ``m2r finetune`` model needs ``trust_pickle`` (SB3 unpickles it: it runs the file's code). ``config``
    (the CLI's effective options) is written beside the dataset before collection starts:
    ``<out stem>.config.yaml`` for a file, ``config.yaml`` (``config-shard-<i>.yaml``) in a folder.
    """
    env_kwargs = dict(env_kwargs or {})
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
    layout = Layout.of(out, workers, shard_index, num_shards)
    _check_out(layout)
    existing = layout.existing()
    if existing and not (resume or overwrite):
        raise CollectError(
            f"{existing[0] if layout.single_file else layout.out} already holds a dataset "
            f"({len(existing)} shard file(s)); pass --resume to continue it or --overwrite to replace it"
        )
    _check_replaceable(existing, "overwrite" if overwrite else "resume")

    spec = env_spec(env_id)
    env = make_env(spec, env_kwargs, max_episode_steps)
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
        )
        make_policy(policy, env, expert_noise, deterministic, trust_pickle)  # a bad policy fails here, not in a worker
    finally:
        env.close()
    meta.collector = {
        "policy": policy_name(policy),
        "seed": seed,
        "episodes": episodes,
        "num_shards": num_shards,
        "shard_index": shard_index,
        "expert_noise": expert_noise,
        "deterministic": deterministic,
        "max_episode_steps": max_episode_steps,
        "compression": compression,
        "state_source": state_source,
        "seeding": "numpy SeedSequence(seed, spawn_key=(episode,)) -> (env seed, policy seed)",
        "command": command,
        "host": socket.gethostname(),
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }

    done: set[int] = set()
    result = CollectResult(out=layout.out, shards=[], requested=0, skipped=0)
    if overwrite:
        for p in existing:
            remove_shard(p)
        existing = []
    for p in existing:  # resume: repair, check, and see what is there
        try:
            w = ShardWriter(p, compression, fsync=fsync)
        except JournalError as err:
            raise CollectError(f"cannot resume: {err}") from None
        with w:
            _check_resumable(p, meta)
            done |= w.complete
            if w.recovered:
                result.repaired.append(p)
    for tmp in layout.stale_temporaries():  # a shard being created when a collector was killed
        tmp.unlink(missing_ok=True)
    if existing:  # the dataset is what it holds: config.yaml and new shards record that
        episodes = meta.collector["episodes"] = _resumed_episodes(episodes, done, layout.out)
        config = None if config is None else {**config, "episodes": episodes}

    if config is not None:
        import yaml

        from m2r.config import atomic_write_text

        atomic_write_text(layout.config_path(), yaml.safe_dump(dict(config), sort_keys=True))

    mine = list(range(shard_index, episodes, num_shards))
    todo = [e for e in mine if e not in done]
    result.requested, result.skipped = len(mine), len(mine) - len(todo)
    n_jobs = min(workers, len(todo))
    jobs = [
        Job(
            w,
            layout.shard(w),
            todo[w::n_jobs],
            spec,
            env_kwargs,
            max_episode_steps,
            policy,
            expert_noise,
            deterministic,
            seed,
            compression,
            fsync,
            meta,
            trust_pickle=trust_pickle,
        )
        for w in range(n_jobs)
    ]
    bar = _Progress(len(mine), result.skipped, progress, result)
    try:
        result.interrupted = not _run(jobs, bar) if jobs else False
    finally:
        bar.close()
    result.shards = sorted(set(existing) | {j.path for j in jobs if j.path.exists()})
    return result


def summary(result: CollectResult) -> str:
    """The closing lines ``m2r collect`` prints."""
    from m2r.data.summary import human_bytes, human_seconds

    r = result
    lines = []
    head = "interrupted after" if r.interrupted else "collected"
    lines.append(
        f"{head} {r.episodes} episodes, {r.steps} steps in {human_seconds(r.seconds)} "
        f"({r.steps_per_second:.1f} steps/s)"
    )
    if r.skipped:
        lines.append(f"resumed: {r.skipped} of {r.requested} episodes were already there")
    if r.repaired:
        lines.append(f"repaired after a crash: {', '.join(map(str, r.repaired))}")
    if r.returns:
        a = np.asarray(r.returns)
        line = f"return {a.mean():.3f} ± {a.std():.3f} (min {a.min():.3f}, max {a.max():.3f})"
        line += f"; length {np.mean(r.lengths):.1f}"
        if r.successes:
            line += f"; success {100 * np.mean(r.successes):.0f}%"
        lines.append(line)
    size = sum(p.stat().st_size for p in r.shards if p.exists())
    lines.append(f"dataset {r.out}: {len(r.shards)} shard file(s), {human_bytes(size)}")
    if r.interrupted:
        lines.append("rerun the same command with --resume to finish it")
    else:
        lines.append(f"next: m2r info {r.out}")
    return "\n".join(lines)
