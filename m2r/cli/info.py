"""``m2r info PATH``: what a dataset holds (episodes, modalities, returns, size, problems), every frame read back."""

from __future__ import annotations

import argparse
import json


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("path", nargs="+", help="a .h5 file, a folder of shards, or a glob")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.add_argument(
        "--no-verify",
        action="store_true",
        help="do not read back every frame (by default a damaged frame or a non-finite state, action or reward is "
        "an error naming its file, episode and frame)",
    )


def run(args: argparse.Namespace) -> int:
    from m2r.data.reader import DatasetInfo
    from m2r.data.summary import format_summary, summarize
    from m2r.data.verify import check_data

    spec = args.path[0] if len(args.path) == 1 else args.path
    info = DatasetInfo.open(spec)  # a DatasetError is one line from m2r.cli.main
    if not args.no_verify:
        check_data(info)
    s = summarize(info)
    print(json.dumps(s, indent=2) if args.json else format_summary(s))
    return 0
