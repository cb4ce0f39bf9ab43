"""Reading a run's eval.csv strictly: torn or partly written rows, bad numbers, the order of timesteps."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from m2r.report.errors import ReportError
from m2r.run_folder import EVAL_FILE, REQUIRED_EVAL_COLUMNS


def _short(row: list[str], header: list[str]) -> str | None:
    """Why a data row does not have the header's columns (a torn or partly written line), or None."""
    return None if len(row) == len(header) else f"{len(row)} of the header's {len(header)} columns"


def _unfinished(row: list[str], header: list[str], ended: bool) -> str | None:
    """Why a live run's last row may still be being written, or None."""
    problem = _short(row, header)
    for column in ("timesteps", "mean_return"):
        if problem is None and column in header:
            try:
                float(row[header.index(column)])
            except ValueError:
                problem = f"{column} {row[header.index(column)].strip()!r} is not a number"
    return problem or (None if ended else "no line end")


def _data_rows(file: Path, text: str, live: bool, notes: list[str]) -> tuple[list[str], list[tuple[int, list[str]]]]:
    """The header and the ``(line number, cells)`` of each data row of eval.csv.

    A row that is not whole is an error naming the line, except the last row of a live run
    (status.json ``running``): it may be being written, and is left out with a note in ``notes``.
    """
    lines = text.splitlines(keepends=True)
    header = [h.strip() for h in next(csv.reader(lines[:1]), [])]
    rows = []
    for lineno, line in enumerate(lines[1:], start=2):
        row = next(csv.reader([line]), [])
        if not row or not any(cell.strip() for cell in row):
            continue
        unfinished = live and lineno == len(lines) and _unfinished(row, header, line.endswith(("\n", "\r")))
        if unfinished:
            notes.append(f"{file} line {lineno}: left out {line.strip()!r} ({unfinished}): the run is still running "
                         "and may be writing it")  # fmt: skip
            continue
        problem = _short(row, header)
        if problem:
            raise ReportError(f"{file} line {lineno}: expected numbers for all {len(header)} columns "
                              f"({','.join(header)}), got {line.strip()!r}: {problem} (a torn or partly "
                              "written row?)")  # fmt: skip
        rows.append((lineno, row))
    return header, rows


def load_eval(
    path: Path, running: bool, live: bool = False, notes: list[str] | None = None
) -> tuple[np.ndarray, np.ndarray] | None:
    """``(timesteps, mean_return)`` from eval.csv; ``None`` for a running run with no evaluation yet.

    ``live``: status.json says ``running``; only then may a torn last row be left out (see :func:`_data_rows`).
    """
    file = path / EVAL_FILE
    expected = f"a header `{','.join(REQUIRED_EVAL_COLUMNS)}` and one row per evaluation"
    if not file.exists():
        if running:
            return None
        raise ReportError(f"{file} is missing: expected {expected}")
    text = file.read_text()
    if not text.strip():
        if running:
            return None
        raise ReportError(f"{file} is empty: expected {expected}")
    header, rows = _data_rows(file, text, live, [] if notes is None else notes)
    missing = [c for c in REQUIRED_EVAL_COLUMNS if c not in header]
    if missing:
        raise ReportError(f"{file} has header {','.join(header)!r}, missing column(s) {', '.join(missing)}: "
                          f"expected {expected}")  # fmt: skip
    it, ir = header.index("timesteps"), header.index("mean_return")
    steps, returns = [], []
    for lineno, row in rows:
        try:
            t_text, r_text = row[it].strip(), row[ir].strip()
            t, r = float(t_text), float(r_text)
        except (IndexError, ValueError):
            raise ReportError(f"{file} line {lineno}: expected numbers for timesteps and mean_return, "
                              f"got {','.join(row)!r}") from None  # fmt: skip
        if not (math.isfinite(t) and t == int(t) and t >= 0) or not math.isfinite(r):
            raise ReportError(f"{file} line {lineno}: timesteps must be a non-negative integer and "
                              f"mean_return finite, got {t_text!r}, {r_text!r}")  # fmt: skip
        if steps and int(t) <= steps[-1]:
            raise ReportError(f"{file} line {lineno}: timesteps {int(t)} after {steps[-1]}: "
                              "timesteps must increase from row to row")  # fmt: skip
        steps.append(int(t))
        returns.append(r)
    if not steps:
        if running:
            return None
        raise ReportError(f"{file} has no evaluation rows: expected {expected}")
    return np.asarray(steps, dtype=np.int64), np.asarray(returns, dtype=np.float64)
