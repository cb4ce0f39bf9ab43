"""``m2r bench data``: what the dataset costs, at collection and at training time.

    m2r bench data --env m2r/EdgeFollow-v0 --episodes 20 --out bench-data.md

1. Collection: steps/s of bare env stepping (same seeds, same policy) vs the real collection path
   (record + compress + write + commit per episode); the difference is the writing overhead.
2. Compression: bytes per frame of each image key, write and random-read time, per choice.
3. Reading: random-frame batches/s through a DataLoader from HDF5 vs from RAM (``cache=True``),
   for each DataLoader worker count and each of ``--read-compressions``.

Each episode is played bare and then collected, back to back; each arm keeps, per episode, its best of
``--repeats``. The reading sources are timed in turn ``--repeats`` times, after a warm-up of about
one epoch per worker, and each keeps its best rate.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from m2r.bench.common import machine, markdown_table
from m2r.data.format import COMPRESSIONS, DEFAULT_COMPRESSION, is_image
from m2r.settings import StageSettings, option


def _ints(value: str) -> list[int]:
    return [int(v) for v in value.split(",") if v]


@dataclass(kw_only=True)
class DataBenchSettings(StageSettings):
    """Everything ``m2r bench data`` takes (see its ``--help``)."""

    STAGE = "bench data"

    env: str = option("m2r/EdgeFollow-v0", help="Gymnasium id (module:EnvId works)")
    env_kwargs: str | None = option(None, help='JSON or "key=value,key=value"')
    obs_mode: str = option("visuotactile")
    image_size: int = option(64)
    policy: str = option("random", help="expert | random | PATH.zip")
    episodes: int = option(10, help="episodes per collection arm")
    max_episode_steps: int | None = option(None)
    repeats: int = option(2, help="interleaved repetitions of each collection arm and reading source")
    compressions: list[str] = option(list(COMPRESSIONS), choices=COMPRESSIONS)
    read_compressions: list[str] = option(
        [DEFAULT_COMPRESSION, "none"], choices=COMPRESSIONS,
        help="compressions of the files the reading table reads (each must be in --compressions)",
    )  # fmt: skip
    batch_size: int = option(256)
    batches: int = option(20, help="timed batches per reading row")
    workers: list[int] = option([0, 2], type=_ints, help="DataLoader worker counts, e.g. 0,2")
    frame_stack: int = option(1)
    dir: str | None = option(None, help="where the benchmark's files go (default: a temp folder)")
    out: str | None = option(None, help="also write the tables as Markdown to this file")


SETTINGS = DataBenchSettings  # m2r bench data's flags: one per field (m2r.cli.bench)


class _Discard:
    """A recorder that keeps nothing: the bare-stepping arm."""

    def reset(self, *args: Any) -> None:
        pass

    step = reset

    def finish(self, *args: Any) -> None:
        return None


def _play(env: Any, policy: Any, recorder: Any, index: int) -> tuple[Any, int]:
    """Play global episode ``index`` the way the collector does; its Episode (or None) and step count."""
    from m2r.data.episodes import run_episode

    steps = [0]

    def count() -> None:
        steps[0] += 1

    return run_episode(env, policy, recorder, index, 0, count), steps[0]


def collection(args: argparse.Namespace, env_kwargs: dict, folder: Path) -> tuple[list[list], list, Any]:
    """Rows of the collection table, the recorded episodes and the meta.

    Each episode is played bare and then recorded + written, back to back, ``--repeats`` times;
    each arm's time is the sum over episodes of its best repeat (robust to a noisy machine).
    """
    from m2r.data.episodes import stored_spaces
    from m2r.data.policies import make_policy
    from m2r.data.writer import DatasetMeta, EpisodeRecorder, ShardWriter, create_shard
    from m2r.tasks import make_env

    env = make_env(args.env, env_kwargs, args.max_episode_steps)
    obs, info = env.reset(seed=0)
    obs_space, _ = stored_spaces(env, obs, info)
    meta = DatasetMeta(args.env, env_kwargs, obs_space, env.action_space, list(env.observation_space.spaces))
    policy = make_policy(args.policy, env)
    bare = np.full((args.repeats, args.episodes), np.inf)
    written = np.full((args.repeats, args.episodes), np.inf)
    episodes, path, steps = [], folder / "collect.h5", 0
    for r in range(args.repeats):
        path.unlink(missing_ok=True)
        create_shard(path, meta)
        with ShardWriter(path, DEFAULT_COMPRESSION) as w:
            for index in range(args.episodes):
                t0 = time.perf_counter()
                _, n = _play(env, policy, _Discard(), index)
                t1 = time.perf_counter()
                ep, _ = _play(env, policy, EpisodeRecorder(meta.observation_space, meta.action_space), index)
                w.write(ep)
                t2 = time.perf_counter()
                bare[r, index], written[r, index] = t1 - t0, t2 - t1
                if r == 0:
                    episodes.append(ep)
                    steps += n
    env.close()
    t_bare, t_write = bare.min(axis=0).sum(), written.min(axis=0).sum()
    rows = [
        ["bare env stepping", steps, steps / t_bare, 1000 * t_bare / steps, "-"],
        [f"collect + write ({DEFAULT_COMPRESSION})", steps, steps / t_write, 1000 * t_write / steps,
         f"{100 * (t_write - t_bare) / t_bare:+.1f}%"],
    ]  # fmt: skip
    return rows, episodes, meta


def compression(episodes: list, meta: Any, choices: list[str], folder: Path) -> list[list]:
    """Bytes per frame per image key, write ms per frame and random single-frame read us, per choice."""
    from m2r.data.dataset import FrameDataset
    from m2r.data.reader import read_info
    from m2r.data.writer import ShardWriter, create_shard

    image_keys = [k for k, s in meta.observation_space.spaces.items() if is_image(s.shape, s.dtype)]
    frames = sum(ep.length + 1 for ep in episodes)
    rows = []
    for choice in choices:
        path = folder / f"comp-{choice}.h5"
        path.unlink(missing_ok=True)
        create_shard(path, meta)
        t0 = time.perf_counter()
        with ShardWriter(path, choice) as w:
            for ep in episodes:
                w.write(ep)
        write_ms = 1000 * (time.perf_counter() - t0) / frames
        per_key = dict.fromkeys(image_keys, 0)
        with h5py.File(path, "r") as f:
            for ep in episodes:
                for k in image_keys:
                    per_key[k] += f[f"episode_{ep.index}/observations/{k}"].id.get_storage_size()
        read_us = _read_us(FrameDataset(path, keys=image_keys))
        raw = sum(int(np.prod(meta.observation_space[k].shape)) for k in image_keys)
        stored = sum(per_key.values()) / frames
        assert len(read_info(path).episodes) == len(episodes)
        rows.append(
            [choice, *(f"{per_key[k] / frames:.0f}" for k in image_keys), f"{stored:.0f}", f"{raw / stored:.2f}x",
             path.stat().st_size / frames, f"{write_ms:.3f}", f"{read_us:.0f}"]
        )  # fmt: skip
    ram_us = _read_us(FrameDataset(path, keys=image_keys, cache=True))
    rows.append(["RAM (cache=True)", *(["-"] * (len(image_keys) + 4)), f"{ram_us:.0f}"])
    return rows


def _read_us(ds: Any, n: int = 2000) -> float:
    """Microseconds per random frame through ``ds[i]``, warm (the same ``n`` frames read once before)."""
    idx = np.random.default_rng(0).integers(0, len(ds), n).tolist()
    for i in idx:  # opens every file and reader, and faults the mapped pages in
        ds[i]
    t0 = time.perf_counter()
    for i in idx:
        ds[i]
    return 1e6 * (time.perf_counter() - t0) / n


def reading(paths: dict[str, Path], args: argparse.Namespace) -> list[list]:
    """Random-frame batches/s from HDF5 files (one per compression) and from RAM, per DataLoader worker count."""
    import torch
    from torch.utils.data import DataLoader, RandomSampler

    from m2r.data.dataset import FrameDataset
    from m2r.data.reader import read_info

    first = next(iter(paths.values()))
    keys = tuple(read_info(first).observation_space.spaces)
    sources = {f"HDF5 {c}": FrameDataset(p, keys=keys, frame_stack=args.frame_stack) for c, p in paths.items()}
    sources["RAM"] = FrameDataset(first, keys=keys, frame_stack=args.frame_stack, cache=True)
    epoch = -(-len(sources["RAM"]) // args.batch_size)  # batches per epoch
    rows = []
    for workers in args.workers:
        # warm-up: workers started, and each worker has read about one epoch (steady state: files
        # open, readers built, mapped pages faulted in, as after the first epoch of a training run)
        warmup = 1 + 2 * workers + epoch * max(1, workers)
        refill = 2 * workers  # batches the workers prefetched while another source was being timed
        n = (warmup + args.repeats * (refill + args.batches)) * args.batch_size
        loaders = {}
        for name, ds in sources.items():
            sampler = RandomSampler(ds, replacement=True, num_samples=n, generator=torch.Generator().manual_seed(0))
            loaders[name] = iter(DataLoader(ds, batch_size=args.batch_size, sampler=sampler, num_workers=workers))
            for _ in range(warmup):
                next(loaders[name])
        rates = dict.fromkeys(sources, 0.0)
        for _ in range(args.repeats):  # sources interleaved, best of repeats each: robust to a noisy machine
            for name, it in loaders.items():
                for _ in range(refill):
                    next(it)
                t0 = time.perf_counter()
                for _ in range(args.batches):
                    next(it)
                rates[name] = max(rates[name], args.batches / (time.perf_counter() - t0))
        del loaders
        for c in paths:
            hdf5 = rates[f"HDF5 {c}"]
            rows.append([workers, c, hdf5, rates["RAM"], f"{hdf5 / rates['RAM']:.2f}x", hdf5 * args.batch_size])
    return rows


def run(args: argparse.Namespace) -> int:
    from m2r.checks import env_kwargs_of

    args = DataBenchSettings.from_args(args)  # the benchmark's settings, by the names of its flags
    env_kwargs = env_kwargs_of(args)
    unwritten = [c for c in args.read_compressions if c not in args.compressions]
    if unwritten:
        written = " ".join(args.compressions)
        raise SystemExit(f"--read-compressions {' '.join(unwritten)}: not among --compressions {written}")
    with tempfile.TemporaryDirectory(prefix="m2r-bench-data-") as tmp:
        folder = Path(args.dir or tmp)
        folder.mkdir(parents=True, exist_ok=True)
        coll, episodes, meta = collection(args, env_kwargs, folder)
        comp = compression(episodes, meta, args.compressions, folder)
        read = reading({c: folder / f"comp-{c}.h5" for c in args.read_compressions}, args)
    image_keys = [k for k, s in meta.observation_space.spaces.items() if is_image(s.shape, s.dtype)]
    kwargs = ", ".join(f"{k}={v}" for k, v in env_kwargs.items())
    text = "\n\n".join(
        [
            f"Machine: {machine()}  \nEnv: {args.env} ({kwargs}), policy {args.policy}, {args.episodes} episodes "
            f"x {args.repeats} repeats (best of), batch {args.batch_size}, frame_stack {args.frame_stack}",
            "Collection (target: writing costs < 10% of the step time):",
            markdown_table(["arm", "steps", "steps/s", "ms/step", "overhead"], coll),
            "Compression (bytes per frame; read = one random frame of the image keys through FrameDataset):",
            markdown_table(
                ["compression", *(f"{k} B/frame" for k in image_keys), "images B/frame", "ratio", "file B/frame",
                 "write ms/frame", "read us/frame"], comp,
            ),
            "Reading random-frame batches (target: HDF5 >= 0.9x RAM with DataLoader workers):",
            markdown_table(
                ["DataLoader workers", "HDF5 compression", "HDF5 batches/s", "RAM batches/s", "HDF5/RAM",
                 "HDF5 frames/s"], read,
            ),
        ]
    )  # fmt: skip
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")
    return 0
