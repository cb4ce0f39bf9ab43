"""The ``report:`` section of a study file: which tables and plots ``m2r study report`` writes.

A report is either the per-method tables of :mod:`m2r.report` (``kind: table``, the default) of some of
the study's run grids, or a summary (``kind: summary``, :mod:`m2r.report.summary`): scores at budgets with
bootstrap confidence intervals, the fixed 50-episode evaluation, wall clock, the paper's numbers and one
figure, over the study's grids and the run grids of other study files it names (``studies:``), for the
methods it lists (``methods:``, by their report label), with ``compare:`` pairs aggregated over tasks, or the
linear probes of some of the study's probe grids (``kind: probes``, :mod:`m2r.report.probes`): each encoder's
probe R² against the random-init encoders probed on its held-out split.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from m2r.study.errors import StudyError, check_name

REPORT_KEYS = ("name", "kind", "grids", "milestones", "reference", "precision", "plots", "studies", "methods",
               "compare")  # fmt: skip
KINDS = ("table", "summary", "probes")


@dataclass(frozen=True)
class Comparison:
    """Aggregate ``method`` against ``other`` over the tasks both ran: at ``budget`` env steps, or on the
    final 50-episode evaluation when ``budget`` is None."""

    method: str
    other: str
    budget: int | None = None


@dataclass(frozen=True)
class ReportSpec:
    """One report of the study: which run grids, read at which milestones, against which reference."""

    name: str | None
    grids: tuple[str, ...]
    milestones: tuple[int, ...]
    reference: str | None = None
    precision: int = 1
    plots: bool = True
    kind: str = "table"
    studies: tuple[Path, ...] = ()  # summary: other study files whose runs it reads
    methods: tuple[str, ...] = ()  # summary: the rows, by report label (empty: every method)
    compare: tuple[Comparison, ...] = ()

    @property
    def folder(self) -> str:
        return "report" if self.name is None else f"report/{self.name}"


def parse_reports(
    value: Any, grid_steps: Mapping[str, list[int]], file: Path, probe_grids: Sequence[str] = ()
) -> list[ReportSpec]:
    """The report section: one mapping (one report of every grid by default), or a list of them with names (one
    may go without, the main report in report/).
    A ``kind: probes`` report's ``grids`` are probe grids (``probe_grids``), the others' run grids."""
    if value is None:
        if not grid_steps:
            return []
        value = {}
    several = isinstance(value, list)
    entries = value if several else [value]
    reports, names = [], set()
    for i, entry in enumerate(entries):
        where = f"{file}: report" + (f"[{i}]" if several else "")
        if not isinstance(entry, dict):
            raise StudyError(f"{where}: expected a mapping of {', '.join(REPORT_KEYS)}")
        unknown = sorted(set(map(str, entry)) - set(REPORT_KEYS))
        if unknown:
            raise StudyError(f"{where}: unknown key(s) {', '.join(unknown)}; a report has {', '.join(REPORT_KEYS)}")
        name = entry.get("name")
        if several and name is None:  # the study's main report (report/); the others are report/<name>/
            if None in names:
                raise StudyError(f"{where}: one report of several may go without a name (it writes to report/); "
                                 "the others need a name each (their folder under report/)")  # fmt: skip
            names.add(None)
        elif several:
            check_name(str(name), where)
            if name in names:
                raise StudyError(f"{where}: two reports are named {name!r}")
            names.add(name)
        kind = entry.get("kind", "table")
        if kind not in KINDS:
            raise StudyError(f"{where}: kind must be one of {', '.join(KINDS)}, got {kind!r}")
        known, what = (list(probe_grids), "probe grids") if kind == "probes" else (list(grid_steps), "run grids")
        grids = entry.get("grids", known)
        grids = [grids] if isinstance(grids, str) else grids
        bad = [g for g in grids if g not in known] if isinstance(grids, list) else grids
        if bad or not isinstance(grids, list):
            raise StudyError(f"{where}: grids: {bad} not among the study's {what} ({', '.join(known) or 'none'})")
        if kind == "probes" and not grids:
            raise StudyError(f"{where}: a report of kind: probes needs the study's probes (it has none)")
        default = sorted({s for g in grids for s in grid_steps.get(g, [])})
        milestones = entry.get("milestones", default)
        milestones = [milestones] if isinstance(milestones, int) else milestones
        if not isinstance(milestones, list) or not all(
            isinstance(m, int) and not isinstance(m, bool) and m > 0 for m in milestones
        ):
            raise StudyError(f"{where}: milestones must be positive whole numbers of env steps, got {milestones!r}")
        precision = entry.get("precision", 3 if kind == "probes" else 1)
        if isinstance(precision, bool) or not isinstance(precision, int) or not 0 <= precision <= 12:
            raise StudyError(f"{where}: precision must be a whole number of decimals 0-12, got {precision!r}")
        plots = entry.get("plots", True)
        if not isinstance(plots, bool):
            raise StudyError(f"{where}: plots must be true or false, got {plots!r}")
        reference = entry.get("reference")
        studies, methods, compare = _summary_options(entry, kind, where, file)
        reports.append(
            ReportSpec(
                None if name is None or not several else str(name),
                tuple(grids),
                tuple(sorted(set(milestones))),
                None if reference is None else str(reference),
                precision,
                plots,
                kind,
                studies,
                methods,
                compare,
            )
        )
    return reports


def _summary_options(
    entry: Mapping[str, Any], kind: str, where: str, file: Path
) -> tuple[tuple[Path, ...], tuple[str, ...], tuple[Comparison, ...]]:
    """``studies``, ``methods`` and ``compare`` of a summary (an error in a table report)."""
    given = [k for k in ("studies", "methods", "compare") if k in entry]
    if kind != "summary":
        if given:
            raise StudyError(f"{where}: {', '.join(given)} belong to a report of kind: summary")
        return (), (), ()
    studies = entry.get("studies", [])
    if not isinstance(studies, list) or not all(isinstance(s, str) for s in studies):
        raise StudyError(f"{where}: studies must be a list of study files (relative to {file.parent}), got {studies!r}")
    paths = tuple(file.parent / s for s in studies)
    missing = [str(p) for p in paths if not p.is_file()]
    if missing:
        raise StudyError(f"{where}: studies: no such study file {missing[0]}")
    methods = entry.get("methods", [])
    if not isinstance(methods, list) or not all(isinstance(m, str) for m in methods):
        raise StudyError(f"{where}: methods must be a list of method labels as the report names them, got {methods!r}")
    pairs = []
    for item in entry.get("compare", []):
        if (
            not isinstance(item, dict)
            or not {"method", "other"} <= set(item)
            or set(item) - {"method", "other", "budget"}
        ):
            raise StudyError(f"{where}: compare: expected entries {{method: LABEL, other: LABEL, budget: STEPS}}, "
                             f"got {item!r}")  # fmt: skip
        budget = item.get("budget")
        if budget is not None and (isinstance(budget, bool) or not isinstance(budget, int) or budget <= 0):
            raise StudyError(f"{where}: compare: budget must be a positive whole number of env steps, got {budget!r}")
        pairs.append(Comparison(str(item["method"]), str(item["other"]), budget))
    return paths, tuple(methods), tuple(pairs)
