"""``m2r study report``: the study's tables (Markdown, CSV) and learning curves (PNG) from its run folders,
made by :mod:`m2r.report` (the same as ``m2r report``) for each report the study file declares, and the
tables of its linear probes (:mod:`m2r.report.probes`) from its probe folders.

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
    if not root.is_dir() and study.jobs:
        raise StudyError(f"{study.file}: no study folder {root} yet: run `m2r study run {study.file}` first")
    written: list[Path] = []
    for spec in study.reports:
        if spec.kind in ("summary", "probes"):
            found = _write_summary(study, spec) if spec.kind == "summary" else _write_probes(study, spec, note)
            written += [root / p for p in found]
            continue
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


def _summary_runs(study: Study, spec: ReportSpec) -> list:
    """The runs a summary reads: its own grids' and every run of the study files it names."""
    from m2r.report import load_runs
    from m2r.study.spec import load_study

    folders = [study.out / f for f in run_folders(study, spec)]
    for file in spec.studies:
        other = load_study(file, study.parsers)  # the parsers of the CLI, which this layer does not import
        folders += [other.out / j.folder for j in other.jobs if j.stage == "finetune" and
                    (other.out / j.folder / CONFIG_FILE).is_file()]  # fmt: skip
    return load_runs(folders).runs if folders else []


def _write_summary(study: Study, spec: ReportSpec) -> list[Path]:
    """summary.md, summary.csv, runs.md, runs.csv (one row per run), summary.png, runs.png (each run's curve)
    and comparisons.md (with ``compare:``) of a ``kind: summary`` report."""
    from m2r.atomic import atomic_write_text
    from m2r.report.summary import (
        comparisons,
        comparisons_markdown,
        runs_csv,
        runs_markdown,
        summarise,
        summary_csv,
        summary_markdown,
    )
    from m2r.report.summary_plots import plot_runs, plot_summary

    where = f"{study.file}: report" + (f" {spec.name!r}" if spec.name else "")
    rows = summarise(_summary_runs(study, spec), spec.milestones)
    if spec.methods:
        unknown = [m for m in spec.methods if not any(r.method.label == m for r in rows)]
        if unknown:
            raise StudyError(f"{where}: methods: no run of {unknown[0]!r}; the runs have "
                             f"{', '.join(sorted({r.method.label for r in rows}))}")  # fmt: skip
        order = {m: i for i, m in enumerate(spec.methods)}
        envs = list(dict.fromkeys(r.env for r in rows))
        rows = sorted((r for r in rows if r.method.label in order),
                      key=lambda r: (envs.index(r.env), order[r.method.label]))  # fmt: skip
    if not rows:
        raise StudyError(f"{where}: no run to summarise yet")
    folder = study.out / spec.folder
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write_text(folder / "summary.md", summary_markdown(rows, spec.milestones, spec.precision))
    atomic_write_text(folder / "summary.csv", summary_csv(rows, spec.milestones))
    atomic_write_text(folder / "runs.md", runs_markdown(rows, spec.milestones, spec.precision))
    atomic_write_text(folder / "runs.csv", runs_csv(rows, spec.milestones))
    paths = [Path(spec.folder) / name for name in ("summary.md", "summary.csv", "runs.md", "runs.csv")]
    if spec.plots:
        plot_summary(rows, folder / "summary.png")
        plot_runs(rows, folder / "runs.png")
        paths += [Path(spec.folder) / "summary.png", Path(spec.folder) / "runs.png"]
    results = []
    labels = {r.method.label for r in rows}
    for c in spec.compare:
        missing = [m for m in (c.method, c.other) if m not in labels]
        if missing:
            raise StudyError(f"{where}: compare: no row of {missing[0]!r} in the summary (its methods: "
                             f"{', '.join(sorted(labels))})")  # fmt: skip
        found = comparisons(rows, [(c.method, c.other)], budget=c.budget)
        if not found:
            at = "a final 50-episode evaluation" if c.budget is None else f"a score at {c.budget} env steps"
            raise StudyError(f"{where}: compare: {c.method!r} and {c.other!r} have no task where both have {at}")
        results += found
    if results:
        atomic_write_text(folder / "comparisons.md", comparisons_markdown(results, spec.precision))
        paths.append(Path(spec.folder) / "comparisons.md")
    return paths


def _name(folder: str, parent: bool = False) -> str:
    """A study job's name from its folder (``datasets/<name>-<digest>``), or from a file in it."""
    path = Path(folder)
    return (path.parent if parent else path).name.rsplit("-", 1)[0]


def study_probes(study: Study, spec: ReportSpec) -> list:
    """The probes of the report's grids that are done: grid by grid in the report's order, each in the study file's."""
    import json

    from m2r.probe_settings import PROBE_FILE, stack_label
    from m2r.report.probes import Probe

    probes = []
    for job in study.jobs:
        path = study.out / job.folder / PROBE_FILE
        grid = next((g for g in spec.grids if g in job.groups), None)
        if job.stage == "probe" and grid is not None and path.is_file():
            try:
                result = json.loads(path.read_text())
            except (OSError, ValueError) as err:
                raise StudyError(
                    f"{path}: not readable as a probe result ({err}); rerun the study to redo it"
                ) from None
            encoder = _name(job.options["encoder"], parent=True)  # encoders/<name>-<digest>/encoder.pt
            encoder += stack_label(int(result.get("feature_stack", 1)))
            if job.options.get("test_data"):  # fitted on one dataset, scored on another
                encoder += f", fit on {_name(job.options['data'])}, scored on {_name(job.options['test_data'])}"
            probes.append(Probe(grid, encoder, result))
    return sorted(probes, key=lambda p: spec.grids.index(p.grid))  # the report's grids in its order


def _write_probes(study: Study, spec: ReportSpec, note: Callable[[str], None]) -> list[Path]:
    """probes.md, probes.csv and probes.png of a ``kind: probes`` report; nothing (and a note) before any of its
    encoders is probed, so that a study run in parts reports the parts it has."""
    from m2r.atomic import atomic_write_text
    from m2r.report.probes import plot_probes, probe_rows, probes_csv, probes_markdown

    where = f"{study.file}: report" + (f" {spec.name!r}" if spec.name else "")
    rows = probe_rows(study_probes(study, spec))
    if not rows:
        note(
            f"m2r study: note: {where}: left out: none of its encoders is probed yet (m2r study run {study.file} "
            f"--only {' '.join(spec.grids)})"
        )
        return []
    folder = study.out / spec.folder
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write_text(folder / "probes.md", probes_markdown(rows, spec.precision))
    atomic_write_text(folder / "probes.csv", probes_csv(rows))
    paths = [Path(spec.folder) / "probes.md", Path(spec.folder) / "probes.csv"]
    if spec.plots:
        plot_probes(rows, folder / "probes.png")
        paths.append(Path(spec.folder) / "probes.png")
    return paths
