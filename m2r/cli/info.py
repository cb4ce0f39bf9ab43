"""``m2r info PATH``: what a dataset holds (episodes, modalities, returns, size, problems), every frame read back."""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass

from m2r.cli.flags import add_settings_flags
from m2r.settings import StageSettings, option


@dataclass(kw_only=True)
class InfoSettings(StageSettings):
    """Everything ``m2r info`` takes (see its ``--help``)."""

    STAGE = "info"

    path: list[str] = option(positional=True, nargs="+", help="a .h5 file, a folder of shards, or a glob")
    json: bool = option(False, action="store_true", help="print the summary as JSON")
    no_verify: bool = option(
        False,
        action="store_true",
        help="do not read back every frame (by default a damaged frame or a non-finite state, action or reward is "
        "an error naming its file, episode and frame)",
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """One flag per field of :class:`InfoSettings`."""
    add_settings_flags(parser, InfoSettings)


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
