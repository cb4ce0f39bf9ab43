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

from m2r.checks import Number


def _positive_int(text: str) -> int:
    try:
        value = int(float(text))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of env steps") from None
    if value <= 0 or value != float(text):
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive whole number of env steps")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("runs", nargs="*", metavar="RUNS", help="run folders, or folders searched for them")
    parser.add_argument(
        "--out", type=str, default=None, help="output folder (default: <common parent of the runs>/report)"
    )
    parser.add_argument(
        "--milestones", type=_positive_int, nargs="+", default=[100_000, 500_000], metavar="STEPS",
        help="env steps at which to read the returns (default: 100000 500000, as in the paper)",
    )  # fmt: skip
    parser.add_argument(
        "--reference", default=None, metavar="LABEL",
        help='method every other method is compared with, e.g. "M2CURL-SAC (joint)" '
        "(default: the M2CURL method of each method's family)",
    )  # fmt: skip
    parser.add_argument("--precision", type=Number(int, 0, 12), default=1,
                        help="decimals of the returns in the Markdown table")  # fmt: skip
    parser.add_argument("--no-plots", action="store_true", help="skip the learning-curve PNGs")


def run(args: argparse.Namespace) -> int:
    from m2r.report import ReportError, build_report, default_out_dir, load_runs, to_markdown, write_report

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
