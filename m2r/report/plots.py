"""Learning curves: one PNG per task, each method's mean over seeds with a ±std band (matplotlib, Agg)."""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from pathlib import Path

from m2r.atomic import atomic_file
from m2r.report.render import fmt_steps
from m2r.report.table import TaskResult
from m2r.rl.algorithms import FAMILIES
from m2r.scores import normalized_score


def curves_filename(task: TaskResult, tasks: Sequence[TaskResult] = ()) -> str:
    """``curves_EdgeFollow-v0.png``; the whole env id (``curves_m2r_EdgeFollow-v0.png``) if two tasks share a name."""
    clash = sum(t.name == task.name for t in tasks) > 1
    name = task.env if clash else task.name
    return f"curves_{re.sub(r'[^A-Za-z0-9._-]+', '_', name)}.png"


def plot_task(task: TaskResult, path: str | os.PathLike, milestones: Sequence[int] = ()) -> Path:
    """Write ``task``'s learning curves to ``path`` (PNG, atomically) and return the path."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import FuncFormatter

    fig = Figure(figsize=(8, 5), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    cmap = matplotlib.colormaps["tab10" if len(task.methods) <= 10 else "tab20"]
    for i, result in enumerate(task.methods):
        curve = result.curve
        if not len(curve.timesteps):
            continue
        color = cmap(i % cmap.N)
        style = FAMILIES[result.method.family].line_style
        n, k = len(result.runs), result.n_in_progress
        label = f"{result.label}  ({n} seed{'s' if n != 1 else ''}{f', {k} running' if k else ''})"
        marker = "o" if len(curve.timesteps) < 2 else None
        ax.plot(curve.timesteps, curve.mean, style, color=color, label=label, linewidth=1.8, marker=marker)
        ax.fill_between(curve.timesteps, curve.mean - curve.std, curve.mean + curve.std, color=color, alpha=0.2,
                        linewidth=0)  # fmt: skip
    lo, hi = ax.get_xlim()
    for ms in milestones:
        if lo <= ms <= hi:
            ax.axvline(ms, color="0.5", linestyle=":", linewidth=1)
    if task.reference_returns is not None:  # the score is a linear map of the return: a second axis
        zero, expert = task.reference_returns
        for level, name in ((zero, "zero action"), (expert, "expert")):
            ax.axhline(level, color="0.35", linestyle="-.", linewidth=0.9)
            ax.annotate(name, (0.005, level), xycoords=("axes fraction", "data"), fontsize="x-small",
                        color="0.35", va="bottom")  # fmt: skip
        score = ax.secondary_yaxis(
            "right", functions=(lambda r: normalized_score(r, (zero, expert)), lambda s: zero + s * (expert - zero))
        )
        score.set_ylabel("expert-normalised score")
    ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: fmt_steps(round(float(x)))))
    ax.set_xlabel("env steps")
    ax.set_ylabel("evaluation return")
    ax.set_title(f"{task.name}: evaluation return (mean ± std over seeds)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", loc="best")
    fig.tight_layout()
    path = Path(path)
    with atomic_file(path) as fh:
        fig.savefig(fh, format="png")
    return path
