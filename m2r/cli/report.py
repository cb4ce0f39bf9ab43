"""``m2r report RUNS...``: the paper's table and learning curves from ``m2r finetune`` run folders.

    m2r report data/finetune                                   # every run folder under data/finetune
    m2r report data/finetune/edge_* --milestones 50000 100000 --out data/report
    m2r report data/finetune --reference "M2CURL-SAC (frozen)"

Groups runs by task and method (seeds are the replicates); prints the Markdown table (mean ± std over seeds
at each milestone, then the sample-efficiency metric) and writes ``report.md``, ``report.csv`` and one
``curves_<task>.png`` per task into ``--out`` (default: ``<common parent of the runs>/report``).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass

from m2r.checks import Number
from m2r.cli.flags import add_settings_flags
from m2r.settings import StageSettings, option


def _positive_int(text: str) -> int:
    try:
        value = int(float(text))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of env steps") from None
    if value <= 0 or value != float(text):
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive whole number of env steps")
    return value


@dataclass(kw_only=True)
class ReportSettings(StageSettings):
    """Everything ``m2r report`` takes (see its ``--help``)."""

    STAGE = "report"

    runs: list[str] = option([], positional=True, nargs="*", metavar="RUNS",
                             help="run folders, or folders searched for them")  # fmt: skip
    out: str | None = option(None, help="output folder (default: <common parent of the runs>/report)")
    milestones: list[int] = option(
        [100_000, 500_000], type=_positive_int, nargs="+", metavar="STEPS",
        help="env steps at which to read the returns (default: 100000 500000, as in the paper)",
    )  # fmt: skip
    reference: str | None = option(
        None, metavar="LABEL",
        help='method every other method is compared with, e.g. "M2CURL-SAC (joint)" '
        "(default: the M2CURL method of each method's family)",
    )  # fmt: skip
    precision: int = option(1, type=Number(int, 0, 12), help="decimals of the returns in the Markdown table")
    no_plots: bool = option(False, action="store_true", help="skip the learning-curve PNGs")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """One flag per field of :class:`ReportSettings`."""
    add_settings_flags(parser, ReportSettings)


def run(args: argparse.Namespace) -> int:
    from m2r.report import ReportError, build_report, default_out_dir, load_runs, to_markdown, write_report

    args = ReportSettings.from_args(args)  # the command's settings, by the names of its flags
    try:
        if not args.runs:
            raise ReportError("give run folders (or folders containing them): m2r report RUNS...")
        loaded = load_runs(args.runs)
        for note in loaded.notes:
            print(f"m2r report: note: {note}", file=sys.stderr)
        report = build_report(loaded.runs, args.milestones, reference=args.reference, skipped=loaded.skipped)
        out = args.out if args.out is not None else default_out_dir(loaded.runs)
        print(to_markdown(report, args.precision))
        paths = write_report(report, out, precision=args.precision, plots=not args.no_plots)
    except ReportError as err:
        print(f"m2r report: error: {err}", file=sys.stderr)
        return 2
    print("wrote:")
    for path in paths:
        print(f"  {path}")
    return 0
