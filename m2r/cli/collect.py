"""``m2r collect``: play a policy in an env and write the rollouts to an HDF5 dataset."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from m2r.checks import COUNT, NON_NEGATIVE, POSITIVE_INT, SEED, Number, env_kwargs_of
from m2r.choices import COMPRESSIONS, DEFAULT_COMPRESSION, OBS_MODES
from m2r.errors import InputError

MAX_EPISODES = 10_000_000  # far beyond any dataset; a guard against a typo that would list 1e12 episodes
EPISODES = Number(int, 0, MAX_EPISODES)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--env", type=str, required=True, help="Gymnasium id: m2r/EdgeFollow-v0, or module:EnvId for any env"
    )
    parser.add_argument("--policy", type=str, default="expert", help="expert | random | PATH to an SB3 model .zip")
    parser.add_argument(
        "--trust-pickle",
        action="store_true",
        help="--policy: also load an SB3 zip that is not an m2r finetune model by unpickling it: this RUNS ANY "
        "CODE the file holds, so only for a file you trust as much as a program (m2r's models never need it)",
    )
    parser.add_argument("--episodes", type=EPISODES, default=10, help="episodes in the whole dataset (all shards)")
    parser.add_argument(
        "--out", type=str, required=True, help="a .h5 file (one worker), or a folder that gets one shard per worker"
    )
    parser.add_argument("--workers", type=POSITIVE_INT, default=1, help="parallel processes, one shard file each")
    parser.add_argument("--seed", type=SEED, default=0, help="episode e is seeded from (seed, e) alone")
    parser.add_argument("--env-kwargs", default=None, help='env constructor kwargs: JSON or "key=value,key=value"')
    parser.add_argument("--obs-mode", choices=OBS_MODES, default=None, help="shortcut for env kwarg obs_mode")
    parser.add_argument("--image-size", type=POSITIVE_INT, default=None, help="shortcut for env kwarg image_size")
    parser.add_argument("--max-episode-steps", type=POSITIVE_INT, default=None, help="override the env's step limit")
    parser.add_argument("--expert-noise", type=NON_NEGATIVE, default=0.0, help="action noise of --policy expert")
    parser.add_argument("--deterministic", action="store_true", help="SB3 policies: deterministic actions")
    parser.add_argument("--shard-index", type=COUNT, default=0, help="this machine's slice: episodes e %% n == i")
    parser.add_argument("--num-shards", type=POSITIVE_INT, default=1, help="number of machines collecting slices")
    parser.add_argument(
        "--compression",
        choices=COMPRESSIONS,
        default=DEFAULT_COMPRESSION,
        help="image compression (lossless); gzip is readable by every HDF5 tool",
    )
    parser.add_argument("--resume", action="store_true", help="continue an existing dataset (same options)")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing dataset")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def outputs(args: argparse.Namespace) -> list[Path]:
    """What a collection writes: the dataset file and the files beside it, or the shard folder."""
    from m2r.data.journal import journal_path
    from m2r.data.layout import Layout

    layout = Layout.of(args.out, args.workers, args.shard_index, args.num_shards)
    if not layout.single_file:
        return [layout.out]
    return [layout.out, layout.config_path(), journal_path(layout.out)]


def check_resumable(args: argparse.Namespace) -> None:
    """``--resume`` needs a collection to continue: its shards, or the config it saved when it started."""
    from m2r.data.layout import Layout

    layout = Layout.of(args.out, args.workers, args.shard_index, args.num_shards)
    if layout.existing() or layout.config_path().is_file():
        return
    where = layout.out.absolute()
    relative = "" if Path(args.out).is_absolute() else f" (--out {args.out} taken from the current folder {Path.cwd()})"
    raise InputError(
        f"--resume: nothing to resume at {where}{relative}: no shards and no {layout.config_path().name}; "
        "start it without --resume"
    )


def check_workers(workers: int) -> None:
    """Each worker is a process with its own env: more than 4 per usable CPU is a typo, not a plan."""
    import os

    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    if workers > 4 * cpus:
        raise InputError(f"--workers {workers}: expected at most 4 x the {cpus} usable CPUs ({4 * cpus})")


def run(args: argparse.Namespace) -> int:
    from m2r.config import effective_config
    from m2r.data.collector import collect
    from m2r.data.progress import summary

    check_workers(args.workers)
    if args.resume and not args.overwrite:
        check_resumable(args)
    # None means "the default" and a preset cannot say None to a choices option: leave them out;
    # --resume and --overwrite say how this command treated what was there, not what the dataset is
    config = {k: v for k, v in effective_config(args).items() if v is not None and k not in ("resume", "overwrite")}
    result = collect(
        args.env,
        env_kwargs_of(args),
        policy=args.policy,
        episodes=args.episodes,
        out=args.out,
        workers=args.workers,
        seed=args.seed,
        shard_index=args.shard_index,
        num_shards=args.num_shards,
        compression=args.compression,
        resume=args.resume,
        overwrite=args.overwrite,
        max_episode_steps=args.max_episode_steps,
        expert_noise=args.expert_noise,
        deterministic=args.deterministic,
        progress=not args.no_progress,
        command=shlex.join(["m2r", *sys.argv[1:]]),
        config=config,
        trust_pickle=args.trust_pickle,
    )
    print(summary(result))
    return 130 if result.interrupted else 0
