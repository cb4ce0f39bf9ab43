"""``m2r bench TARGET``: benchmarks that print a table (env | data | pretrain | rl).

Each target is a module ``m2r.bench.<target>`` with ``SETTINGS`` (the settings dataclass its flags are
generated from; or ``add_arguments(parser)``) and ``run(args)``; it is
imported only when run (they import torch, h5py or pybullet), so ``m2r --help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib

TARGETS = {
    "env": "env steps/s per task x obs mode x image size, single process and SubprocVecEnv",
    "data": "collection overhead of writing, HDF5 vs RAM batch reads, bytes per frame",
    "pretrain": "pretraining samples/s and the data/forward/backward split",
    "rl": "env steps/s and updates/s per algorithm and mode; --time-to-score from run folders",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.description = "benchmarks: " + "; ".join(f"{k}: {v}" for k, v in TARGETS.items())
    parser.add_argument("target", choices=list(TARGETS), help="what to measure (`m2r bench TARGET --help`)")
    parser.add_argument("target_args", nargs=argparse.REMAINDER, help="the target's options")


def target_parser(target: str) -> tuple[argparse.ArgumentParser, object]:
    """The parser of one target and its module."""
    from m2r.cli.flags import add_settings_flags

    module = importlib.import_module(f"m2r.bench.{target}")
    parser = argparse.ArgumentParser(prog=f"m2r bench {target}", description=TARGETS[target])
    if hasattr(module, "add_arguments"):
        module.add_arguments(parser)
    else:
        add_settings_flags(parser, module.SETTINGS)
    return parser, module


def run(args: argparse.Namespace) -> int:
    parser, module = target_parser(args.target)
    return int(module.run(parser.parse_args(args.target_args)) or 0)
