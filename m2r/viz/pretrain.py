"""One ``m2r pretrain`` run folder at a glance: its loss terms and retrieval accuracy against steps, and
probe R² per state field of several encoders side by side.

The metrics are read by :func:`read_metrics` (every ``csv/version_*/metrics.csv``).
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from m2r.settings import TERMS

RETRIEVAL_KEYS = ("val/retrieval_v2t", "val/retrieval_t2v")


def read_metrics(run: Path) -> list[dict[str, float]]:
    """All rows of a pretrain run's CSV logs (every ``version_*``, in order), numbers only."""
    rows = []
    for path in sorted((run / "csv").glob("version_*/metrics.csv"), key=lambda p: int(p.parent.name[8:])):
        for row in csv.DictReader(path.open()):
            rows.append({k: float(v) for k, v in row.items() if v not in ("", None)})
    return rows


def metric_curves(run: str | os.PathLike) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """``{metric: (steps, values)}`` of a pretrain run, for every metric it logged (``train/loss_vv``,
    ``val/loss_vv``, ``val/retrieval_v2t``, ...). A step logged twice (a resumed run, or the step-0
    validation beside the first epoch's) keeps its last value."""
    series: dict[str, dict[int, float]] = {}
    for row in read_metrics(Path(run)):
        if "step" not in row:
            continue
        for key, value in row.items():
            if key not in ("step", "epoch"):
                series.setdefault(key, {})[int(row["step"])] = value
    return {k: (np.array(sorted(v)), np.array([v[s] for s in sorted(v)])) for k, v in sorted(series.items())}


def plot_pretrain_curves(run: str | os.PathLike, fig: Any = None) -> Any:
    """The four InfoNCE terms (training, thin; validation, dots) and the validation retrieval top-1
    accuracy (visual→tactile, tactile→visual, chance dashed) of a pretrain run; returns the figure."""
    import matplotlib.pyplot as plt

    curves = metric_curves(run)
    if not curves:
        raise ValueError(f"{run}: no metrics (expected csv/version_*/metrics.csv written by m2r pretrain)")
    if fig is None:
        fig = plt.figure(figsize=(3.0 * (len(TERMS) + 1), 2.8))
    axes = fig.subplots(1, len(TERMS) + 1)
    for ax, term in zip(axes, TERMS):
        for split, style in (("train", {"lw": 0.8, "alpha": 0.6}), ("val", {"marker": ".", "lw": 1.5})):
            key = f"{split}/loss_{term}"
            if key in curves:
                ax.plot(*curves[key], label=split, **style)
        ax.set_title(f"L_{term.upper()}", fontsize=9)
    ax = axes[-1]
    for key, name in zip(RETRIEVAL_KEYS, ("visual→tactile", "tactile→visual")):
        if key in curves:
            ax.plot(*curves[key], marker=".", label=name)
    if "val/retrieval_chance" in curves:
        ax.axhline(float(curves["val/retrieval_chance"][1][-1]), color="grey", ls="--", lw=0.8, label="chance")
    ax.set_title("retrieval top-1 (val)", fontsize=9)
    for ax in axes:
        ax.set_xlabel("step", fontsize=8)
        ax.tick_params(labelsize=7)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_probe(results: Mapping[str, Any], ax: Any = None) -> Any:
    """Grouped bars of R² per state field, one bar per :class:`m2r.probe.ProbeResult` in ``results``
    (``{label: result}``, all on the same fields); fields left out of the probe's mean are marked with
    ``*``, and R² below -1 is drawn at -1. Returns the axes."""
    import matplotlib.pyplot as plt

    if not results:
        raise ValueError("no probe results to plot")
    first = next(iter(results.values()))
    fields = list(first.fields)
    if ax is None:
        _, ax = plt.subplots(figsize=(max(6.0, 0.55 * len(fields) * len(results)), 3.2))
    width = 0.8 / len(results)
    x = np.arange(len(fields))
    for i, (label, result) in enumerate(results.items()):
        r2 = dict(zip(result.fields, result.r2))
        values = np.array([r2.get(f, math.nan) for f in fields], dtype=float)
        ax.bar(x + (i - (len(results) - 1) / 2) * width, np.clip(values, -1.0, None), width,
               label=f"{label} (mean {result.mean_r2:.2f})")  # fmt: skip
    ax.set_xticks(x, [f"{f}*" if f in first.unscored else f for f in fields], rotation=60, ha="right", fontsize=8)
    ax.axhline(0.0, color="black", lw=0.6)
    ax.set_ylim(-1.05, 1.05)
    ax.set_ylabel("held-out R²")
    ax.legend(fontsize=8)
    return ax
