"""``m2r report``: the paper's table and learning curves from ``m2r finetune`` run folders.

    from m2r.report import load_runs, build_report, write_report
    loaded = load_runs(["data/finetune"])
    report = build_report(loaded.runs, milestones=(100_000, 500_000), skipped=loaded.skipped)
    paths = write_report(report, "data/finetune/report")

Modules: :mod:`~m2r.report.runs` (discovery, loading, labels), :mod:`~m2r.report.table` (aggregation and
the sample-efficiency metric), :mod:`~m2r.report.render` (Markdown, CSV), :mod:`~m2r.report.plots` (PNGs).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from m2r.report.errors import ReportError
from m2r.report.methods import Method, method_label
from m2r.report.render import fmt_steps, to_csv, to_markdown
from m2r.report.runs import LoadedRuns, Run, find_run_dirs, load_run, load_runs
from m2r.report.table import DEFAULT_MILESTONES, Report, build_report, mean_curve, milestone_value, steps_to_reach

__all__ = [
    "DEFAULT_MILESTONES",
    "LoadedRuns",
    "Method",
    "Report",
    "ReportError",
    "Run",
    "build_report",
    "default_out_dir",
    "find_run_dirs",
    "fmt_steps",
    "load_run",
    "load_runs",
    "mean_curve",
    "method_label",
    "milestone_value",
    "steps_to_reach",
    "to_csv",
    "to_markdown",
    "write_report",
]


def default_out_dir(runs: Sequence[Run]) -> Path:
    """``<common parent of the run folders>/report`` (a single run's parent when there is one run)."""
    paths = [r.path.resolve() for r in runs]
    common = Path(os.path.commonpath(paths))
    if len(set(paths)) == 1 or common in paths:
        common = common.parent
    return common / "report"


def write_report(report: Report, out_dir: str | os.PathLike, precision: int = 1, plots: bool = True) -> list[Path]:
    """Write ``curves_<task>.png`` (one per task), ``report.md`` and ``report.csv`` atomically; return their paths."""
    from m2r.atomic import atomic_write_text

    out = Path(out_dir)
    written: list[Path] = []
    images: dict[str, str] = {}
    if plots:
        from m2r.report.plots import curves_filename, plot_task

        for task in report.tasks:
            name = curves_filename(task, report.tasks)
            written.append(plot_task(task, out / name, report.milestones))
            images[task.env] = name
    md, csv_path = out / "report.md", out / "report.csv"
    atomic_write_text(md, to_markdown(report, precision, images) + "\n")
    atomic_write_text(csv_path, to_csv(report))
    return [md, csv_path, *written]
