"""``m2r info PATH``: what a dataset holds (episodes, modalities, returns, size, problems)."""

from __future__ import annotations

import argparse
import json


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("path", nargs="+", help="a .h5 file, a folder of shards, or a glob")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def run(args: argparse.Namespace) -> int:
    from m2r.data.summary import format_summary, summarize

    spec = args.path[0] if len(args.path) == 1 else args.path
    s = summarize(spec)  # a DatasetError is one line from m2r.cli.main
    print(json.dumps(s, indent=2) if args.json else format_summary(s))
    return 0
