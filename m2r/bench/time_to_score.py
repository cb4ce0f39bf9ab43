"""Time to a score: env steps and wall clock until a run's evaluation first reaches an expert-normalised score.

Read from run folders (``eval.csv`` carries ``score`` and ``wall_clock`` per evaluation), so that the
numbers are those of real training runs; ``m2r bench rl --time-to-score 0.8 --runs DIR`` prints them
per task and method, with the best pixel method of each task marked.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass
class SeedTime:
    seed: int
    steps: int | None  # env steps of the first evaluation with score >= target (None: not reached)
    wall_clock: float | None  # seconds since the run started, at that evaluation
    searched_to: int  # the last evaluated step


def seed_time(run_dir: Path, seed: int, target: float) -> SeedTime | None:
    """When one run first reached ``target``; ``None`` if its eval.csv has no score column."""
    from m2r.run_folder import EVAL_FILE, read_eval_csv

    rows = read_eval_csv(Path(run_dir) / EVAL_FILE)
    if not rows or "score" not in rows[0]:
        return None
    hit = next((r for r in rows if math.isfinite(r["score"]) and r["score"] >= target), None)
    clock = None if hit is None else hit.get("wall_clock")
    return SeedTime(
        seed=seed,
        steps=None if hit is None else int(hit["timesteps"]),
        wall_clock=None if clock is None or not math.isfinite(clock) else float(clock),
        searched_to=int(rows[-1]["timesteps"]),
    )


def _mean(values: Sequence[float | None]) -> float | None:
    got = [v for v in values if v is not None]
    return float(np.mean(got)) if got and len(got) == len(values) else None


def time_to_score_table(paths: Sequence[str | Path], target: float) -> tuple[list[str], list[list[str]]]:
    """Header and rows: per task and method, seeds reaching ``target``, mean env steps and wall clock."""
    from m2r.report import fmt_steps, load_runs
    from m2r.report.runs import group_runs

    header = ["task", "method", "seeds reaching", f"env steps to {target:g}", f"wall clock to {target:g}",
              "per seed (steps @ min)"]  # fmt: skip
    rows = []
    for env, methods in group_runs(load_runs(list(paths)).runs).items():
        task_rows, best = [], None
        for method, runs in methods.items():
            times = [t for t in (seed_time(r.path, r.seed, target) for r in runs) if t is not None]
            if not times:
                continue
            steps = _mean([t.steps for t in times])
            clock = _mean([t.wall_clock for t in times])
            per_seed = ", ".join(
                f"s{t.seed}: " + (f"{fmt_steps(t.steps)}" + (f" @ {t.wall_clock / 60:.1f}" if t.wall_clock else "")
                                  if t.steps is not None else f"not by {fmt_steps(t.searched_to)}")
                for t in times
            )  # fmt: skip
            reached = sum(t.steps is not None for t in times)
            row = [env.rsplit("/", 1)[-1], method.label, f"{reached}/{len(times)}",
                   "—" if steps is None else fmt_steps(round(steps)),
                   "—" if clock is None else f"{clock / 60:.1f} min", per_seed]  # fmt: skip
            task_rows.append(row)
            key = (math.inf if clock is None else clock, steps)  # fastest by wall clock, then by env steps
            if method.obs_mode != "state" and steps is not None and (best is None or key < best[1]):
                best = (row, key)
        if best is not None:
            best[0][1] = f"**{best[0][1]}** (best pixel)"
        rows += task_rows
    return header, rows
