"""``m2r study report``: the study's tables (Markdown, CSV) and learning curves (PNG) from its run folders,
made by :mod:`m2r.report` (the same as ``m2r report``) for each report the study file declares.

The report is read from the study folder, with paths relative to it, so that what it writes does not depend
on where the study lives: the same run folders give byte-identical files.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterator
from pathlib import Path

from m2r.config import CONFIG_FILE
from m2r.study.spec import ReportSpec, Study, StudyError


@contextlib.contextmanager
def _inside(folder: Path) -> Iterator[None]:
    before = Path.cwd()
    os.chdir(folder)
    try:
        yield
    finally:
        os.chdir(before)


def run_folders(study: Study, spec: ReportSpec) -> list[str]:
    """The folders of the report's runs that exist (study-relative), in the study file's order."""
    root = study.out
    return [
        j.folder
        for j in study.jobs
        if j.stage == "finetune" and j.group in spec.grids and (root / j.folder / CONFIG_FILE).is_file()
    ]


def write_study_report(study: Study, note: Callable[[str], None] = print) -> list[Path]:
    """Write every report of ``study`` under ``<study folder>/report``; returns the files written (study-relative
    paths joined to the study folder). Raises :class:`StudyError` when a report has no run to read yet."""
    from m2r.report import ReportError, build_report, load_runs, write_report

    root = study.out
    if not root.is_dir():
        raise StudyError(f"{study.file}: no study folder {root} yet: run `m2r study run {study.file}` first")
    written: list[Path] = []
    for spec in study.reports:
        folders = run_folders(study, spec)
        what = f"{study.file}: report" + (f" {spec.name!r}" if spec.name else "")
        if not folders:
            raise StudyError(f"{what}: none of its runs ({', '.join(spec.grids)}) has started yet")
        try:
            with _inside(root.absolute()):
                loaded = load_runs(folders)
                report = build_report(loaded.runs, spec.milestones, reference=spec.reference, skipped=loaded.skipped)
                paths = write_report(report, spec.folder, precision=spec.precision, plots=spec.plots)
        except ReportError as err:
            raise StudyError(f"{what}: {err}") from None
        for text in loaded.notes:
            note(f"m2r study: note: {text}")
        written += [root / p for p in paths]
    return written
