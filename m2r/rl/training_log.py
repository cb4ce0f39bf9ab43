"""A run's training log in ``tb/``: TensorBoard events and ``progress.csv``, continued on a resume.

SB3's CSV writer opens ``progress.csv`` with ``w+``, so a resumed run would lose the training metrics of
everything before its checkpoint; :func:`training_logger` keeps them and drops only the rows logged after
the checkpoint (the resumed run logs those steps again).
"""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

from stable_baselines3.common.logger import CSVOutputFormat, Logger, make_output_format

from m2r.atomic import atomic_write_text

PROGRESS_FILE = "progress.csv"
STEP_COLUMN = "time/total_timesteps"  # SB3's env-step count of a row


class ContinuedCSVOutputFormat(CSVOutputFormat):
    """SB3's CSV output appended to an existing file, whose rows after ``timesteps`` are dropped first."""

    def __init__(self, filename: str | os.PathLike, timesteps: int) -> None:
        path = Path(filename)
        with path.open(newline="") as f:
            rows = list(csv.reader(f))
        header, kept = (rows[0], rows[1:]) if rows else ([], [])
        if STEP_COLUMN in header:
            at = header.index(STEP_COLUMN)
            kept = [r for r in kept if not _after(r, at, timesteps)]
        text = io.StringIO()
        csv.writer(text, lineterminator="\n").writerows([header, *kept] if header else [])
        atomic_write_text(path, text.getvalue())
        self.file = path.open("r+")  # SB3 rewrites from the start when new keys appear: r+, not a+
        self.file.seek(0, os.SEEK_END)
        self.keys = list(header)
        self.separator = ","
        self.quotechar = '"'


def _after(row: list[str], at: int, timesteps: int) -> bool:
    try:
        return float(row[at]) > timesteps
    except (IndexError, ValueError):  # a row without a step count stays
        return False


def training_logger(folder: str | os.PathLike, resumed_at: int | None = None) -> Logger:
    """SB3's logger writing TensorBoard events and ``progress.csv`` into ``folder``; ``resumed_at``: the
    checkpoint's env steps of a resumed run, whose earlier ``progress.csv`` rows are kept."""
    folder = str(folder)
    os.makedirs(folder, exist_ok=True)
    progress = Path(folder) / PROGRESS_FILE
    if resumed_at is not None and progress.exists():
        csv_format: CSVOutputFormat = ContinuedCSVOutputFormat(progress, resumed_at)
    else:
        csv_format = CSVOutputFormat(str(progress))
    return Logger(folder=folder, output_formats=[make_output_format("tensorboard", folder), csv_format])
