"""The figures of a summary report: ``summary.png`` (each method's mean curve with a 95 % bootstrap band) and
``runs.png`` (every run's own curve, one panel per task and method family, one colour per variant)."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from m2r.report.methods import Method
from m2r.report.summary import SummaryRow, cell, score_at
from m2r.scores import expert_score

NO_VARIANT = "as the preset"  # the legend entry of a method run without --variant
MAX_COLUMNS = 4  # panels in a row of runs.png; a task with more takes several rows


def plot_summary(rows: Sequence[SummaryRow], path: str | Path) -> Path:
    """Learning curves of every row, one panel per task (env steps on a log scale, as the budgets span
    10k to 500k): mean score over seeds with a 95 % bootstrap band; one legend for all panels."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    envs = list(dict.fromkeys(r.env for r in rows))
    labels = list(dict.fromkeys(r.method.label for r in rows))  # one colour per method across the panels
    cmap = matplotlib.colormaps["tab10" if len(labels) <= 10 else "tab20"]
    # the legend: as many columns as the figure's width holds of the longest label (at most 4), and the figure
    # taller by a line for each legend row past 4
    width = 4.6 * len(envs)
    ncol = max(1, min(4, len(labels), int(width // (0.4 + 0.055 * max(map(len, labels))))))
    rows_of_legend = -(-len(labels) // ncol)
    height = 3.4 + 0.17 * max(0, rows_of_legend - 4)
    fig, axes = plt.subplots(1, len(envs), figsize=(width, height), squeeze=False, sharey=True)
    handles: dict[str, Any] = {}
    for ax, env in zip(axes[0], envs):
        for r in (r for r in rows if r.env == env):
            steps = sorted({int(t) for run in r.runs for t in run.timesteps if t > 0})
            stats = [(t, cell([score_at(run, t) for run in r.runs])) for t in steps]
            stats = [(t, c) for t, c in stats if c is not None]
            if not stats:
                continue
            t = np.array([s for s, _ in stats]) / 1000
            color = cmap(labels.index(r.method.label) % cmap.N)
            (line,) = ax.plot(t, [c.mean for _, c in stats], color=color, lw=1.5)
            ax.fill_between(t, [c.low for _, c in stats], [c.high for _, c in stats], color=color, alpha=0.18, lw=0)
            handles.setdefault(r.method.label, line)
        ax.axhline(1.0, color="0.5", lw=0.8, ls="--")
        ax.axhline(0.0, color="0.5", lw=0.8, ls=":")
        ax.set_xscale("log")
        ax.set_title(env.split("/")[-1])
        ax.set_xlabel("env steps (thousands, log scale)")
        ax.set_ylim(-1.5, 1.2)
    axes[0][0].set_ylabel("expert-normalised score")
    fig.legend(list(handles.values()), list(handles), loc="lower center", ncol=min(ncol, len(handles)), fontsize=7,
               frameon=False)  # fmt: skip
    fig.tight_layout(rect=(0, (0.045 * rows_of_legend + 0.02) * 3.4 / height, 1, 1))
    path = Path(path)
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)
    return path


def family(method: Method) -> Method:
    """The method without its ``--variant``: what one panel of ``runs.png`` holds."""
    return dataclasses.replace(method, variant=None)


def run_panels(rows: Sequence[SummaryRow]) -> list[tuple[str, list[tuple[Method, list[SummaryRow]]]]]:
    """``runs.png``'s layout: per task (a figure row), its method families in the report's order (the panels),
    each with the summary rows it draws (one colour each)."""
    layout: dict[str, dict[Method, list[SummaryRow]]] = {}
    for r in rows:
        layout.setdefault(r.env, {}).setdefault(family(r.method), []).append(r)
    return [(env, list(panels.items())) for env, panels in layout.items()]


def plot_runs(rows: Sequence[SummaryRow], path: str | Path) -> Path:
    """Every run's learning curve: a row of panels per task (several past four), a panel per method family (its
    label the title), in it one colour per variant and one line per seed (each evaluation a dot); env steps on a
    linear scale, scores below -2 off the panel."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    layout = [(env, panels[i : i + MAX_COLUMNS]) for env, panels in run_panels(rows)  # a task's panels wrap
              for i in range(0, len(panels), MAX_COLUMNS)]  # fmt: skip
    ncols = max(len(panels) for _, panels in layout)
    fig, axes = plt.subplots(len(layout), ncols, figsize=(4.6 * ncols, 3.6 * len(layout)), squeeze=False,
                             sharey="row")  # fmt: skip
    variants = list(dict.fromkeys(r.method.variant for r in rows))  # one colour per variant across the panels
    cmap = matplotlib.colormaps["tab10" if len(variants) <= 10 else "tab20"]
    for axes_row, (env, panels) in zip(axes, layout):
        lowest = 0.0
        for ax, (method, group) in zip(axes_row, panels):
            last = 0
            for r in group:
                color = cmap(variants.index(r.method.variant) % cmap.N)
                runs = sorted(r.runs, key=lambda x: (x.seed, x.path.name))
                seeds = ", ".join(str(run.seed) for run in runs)
                for j, run in enumerate(runs):
                    score = np.asarray(expert_score(run.env, run.returns), dtype=np.float64)
                    lowest, last = min(lowest, float(score.min())), max(last, int(run.timesteps[-1]))
                    ax.plot(run.timesteps / 1000, score, "o-", ms=2.5, lw=1, color=color, alpha=0.8,
                            label=f"{r.method.variant or NO_VARIANT} (seed{'s' if len(runs) > 1 else ''} {seeds})"
                            if j == 0 else None)  # fmt: skip
            ax.axhline(1.0, color="0.5", lw=0.8, ls="--")
            ax.axhline(0.0, color="0.5", lw=0.8, ls=":")
            ax.set_xlim(0, last / 1000 * 1.02)
            ax.set_title(f"{env.split('/')[-1]}: {method.label}", fontsize=9)
            ax.set_xlabel("env steps (thousands)")
            ax.legend(fontsize=6.5, loc="best")
            ax.grid(alpha=0.3)
        for ax in axes_row[len(panels) :]:
            ax.set_visible(False)
        axes_row[0].set_ylim(max(lowest - 0.1, -2.0), 1.2)
        axes_row[0].set_ylabel("expert-normalised score, each seed")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=100, metadata={"Software": None})
    plt.close(fig)
    return path
