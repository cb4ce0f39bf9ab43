"""``m2r collect``: play a policy in an env and write the rollouts to an HDF5 dataset."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from m2r.cli.flags import add_settings_flags
from m2r.data.settings import CollectSettings
from m2r.errors import InputError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """One flag per field of :class:`~m2r.data.settings.CollectSettings`."""
    add_settings_flags(parser, CollectSettings)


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
    from m2r.data.collector import collect
    from m2r.data.progress import summary

    settings = CollectSettings.from_args(args)
    check_workers(settings.workers)
    if settings.resume and not settings.overwrite:
        check_resumable(args)
    result = collect(settings, command=shlex.join(["m2r", *sys.argv[1:]]))
    print(summary(result))
    return 130 if result.interrupted else 0
