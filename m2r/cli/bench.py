"""``m2r bench TARGET``: benchmarks that print a table (env | data | pretrain | rl).

Each target is a module ``m2r.bench.<target>`` with ``add_arguments(parser)`` and ``run(args)``.
"""

from __future__ import annotations

import argparse
import importlib

TARGETS = {
    "env": "env steps/s per task x obs mode x image size, single process and SubprocVecEnv",
    "data": "collection overhead of writing, HDF5 vs RAM batch reads, bytes per frame",
    "pretrain": "pretraining samples/s and the data/forward/backward split",
    "rl": "env steps/s and updates/s per algorithm and mode",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="target", metavar="TARGET", required=True)
    for name, helptext in TARGETS.items():
        module = f"m2r.bench.{name}"
        if importlib.util.find_spec(module) is None:
            continue
        p = sub.add_parser(name, help=helptext, description=helptext)
        p.set_defaults(_bench_module=module)
        importlib.import_module(module).add_arguments(p)


def run(args: argparse.Namespace) -> int:
    return int(importlib.import_module(args._bench_module).run(args) or 0)
