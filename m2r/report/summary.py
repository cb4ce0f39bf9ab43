"""The summary of a study: expert-normalised scores with bootstrap confidence intervals over seeds.

For each task and method (the run grouping of :mod:`m2r.report.runs`) and each budget, a run's score is
its evaluation at that budget (the last evaluation at or before it, or up to 1 % past it: PPO's rollouts
end past round numbers, at 100,352 for 100k); a run that stopped before a budget does not count there.
A cell is the mean over seeds with a 95 % percentile-bootstrap confidence interval over seeds (fixed
seed: the same runs give the same table), and the number of seeds. The
``final`` column is each run's fixed evaluation of ``eval_50_episodes.csv`` (``m2r eval RUN/model.zip
--episodes 50 --seed 12345``; the same fresh episodes for every run), where the run has one. The paper's
Table I (its returns put on m2r's score scale, :data:`PAPER_FILE`) stands beside the budgets it reports.
:func:`runs_markdown` lists the same runs one by one (seed, score at each budget, final score and the share of
its episodes at the goal, wall clock).

:func:`comparisons` aggregates over tasks: mean and IQM with stratified bootstrap CIs and the probability
of improvement of one method over another, as rliable computes them. Its figures are
:mod:`m2r.report.summary_plots`.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import warnings
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from m2r.report.methods import Method
from m2r.report.runs import Run, group_runs
from m2r.run_folder import EVAL_FILE, fresh_episodes_file, read_eval_csv
from m2r.scores import expert_score

PAPER_FILE = Path(__file__).with_name("paper_table.json")
FINAL_FILE = fresh_episodes_file(50)  # what m2r finetune --final-episodes 50 and m2r eval --csv write
CONFIDENCE = 0.95
REPS = 2000  # bootstrap resamples of a cell
COMPARE_REPS = 1000  # of a comparison (rliable resamples in Python: about 1 s per 100 here)
SEED = 0


@dataclass(frozen=True)
class Cell:
    """Mean score over seeds, its bootstrap CI and the number of seeds."""

    mean: float
    low: float
    high: float
    n: int

    def text(self, precision: int = 2) -> str:
        if self.n == 1:
            return f"{self.mean:.{precision}f} (1)"
        return f"{self.mean:.{precision}f} [{self.low:.{precision}f}, {self.high:.{precision}f}] ({self.n})"


def _interval(values: np.ndarray) -> tuple[float, float]:
    """95 % percentile-bootstrap interval of the mean of ``values`` (resampled with a fixed seed)."""
    if len(values) < 2:
        return float(values[0]), float(values[0])
    rng = np.random.default_rng(SEED)
    means = values[rng.integers(0, len(values), size=(REPS, len(values)))].mean(axis=1)
    tail = (1 - CONFIDENCE) / 2 * 100
    low, high = np.percentile(means, [tail, 100 - tail])
    return float(low), float(high)


def cell(values: Sequence[float]) -> Cell | None:
    """The summary of per-seed scores (None for none)."""
    x = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=np.float64)
    if x.size == 0:
        return None
    low, high = _interval(x)
    return Cell(float(x.mean()), low, high, int(x.size))


OVERSHOOT = 0.01  # an evaluation this far past a budget counts for it: PPO's rollouts end past round numbers


def reach(budget: int) -> int:
    """The last env step whose evaluation still counts for ``budget`` (100k: 101000, so PPO's 100352)."""
    return int(budget * (1 + OVERSHOOT))


def score_at(run: Run, budget: int) -> float | None:
    """The run's expert-normalised score at ``budget`` env steps: its last evaluation at or before the budget,
    or up to 1 % past it (:func:`reach`); None when it has not trained that far."""
    if run.trained_steps < budget:
        return None
    value = run.value_at(reach(budget))
    return None if value is None else expert_score(run.env, value)


def _final(run: Run) -> tuple[float | None, float | None]:
    """(score, share of episodes at the goal) of the run's fixed 50-episode evaluation, read once; Nones without one."""
    path = run.path / FINAL_FILE
    if not path.is_file():
        return None, None
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    returns = [float(row["return"]) for row in rows]
    flags = [float(row["success"]) for row in rows if row.get("success") not in (None, "")]
    score = None if not returns else expert_score(run.env, float(np.mean(returns)))
    return score, None if not flags else float(np.mean(flags))


def final_score(run: Run) -> float | None:
    """The run's score on its fixed 50-episode evaluation (``eval_50_episodes.csv``), if it has one."""
    return _final(run)[0]


def minutes_to(run: Run, budget: int) -> float | None:
    """Wall-clock minutes the run took to its last evaluation at or before ``budget``."""
    rows = [r for r in read_eval_csv(run.path / EVAL_FILE) if r["timesteps"] <= reach(budget)]
    if not rows or rows[-1].get("wall_clock") is None:
        return None
    return float(rows[-1]["wall_clock"]) / 60


def paper_table() -> dict[str, dict[str, dict[str, float]]]:
    """``{env: {"algo/obs_mode": {"100k": score, "500k": score}}}``: the paper's Table I on m2r's score scale."""
    raw = json.loads(PAPER_FILE.read_text())
    out: dict[str, dict[str, dict[str, float]]] = {}
    for env, methods in raw["returns"].items():
        out[env] = {key: {b: expert_score(env, r) for b, r in budgets.items()} for key, budgets in methods.items()}
    return out


def paper_key(method: Method) -> str | None:
    """The paper's row for a method: its algorithm and observation, trained as the paper does (no variant)."""
    from m2r.rl.algorithms import ALGORITHMS

    default_mode = "joint" if ALGORITHMS[method.algo].contrastive else "scratch"
    if method.mode != default_mode or method.lambdas is not None:
        return None
    return f"{method.algo}/{method.obs_mode}"


def _budget_text(steps: int) -> str:
    return f"{steps // 1000}k" if steps % 1000 == 0 else str(steps)


@dataclass
class SummaryRow:
    env: str
    method: Method
    runs: list[Run]
    cells: dict[int, Cell | None]
    final: Cell | None
    minutes: float | None
    paper: dict[str, float]


def summarise(runs: Sequence[Run], budgets: Sequence[int]) -> list[SummaryRow]:
    """One row per task and method, in the report's order."""
    paper = paper_table()
    rows = []
    for env, methods in group_runs(runs).items():
        for method, group in methods.items():
            cells = {b: cell([score_at(r, b) for r in group]) for b in budgets}
            reached = [b for b in budgets if cells[b] is not None]
            times = [m for m in (minutes_to(r, reached[-1]) for r in group) if m is not None] if reached else []
            key = paper_key(method)
            rows.append(SummaryRow(env, method, list(group), cells, cell([final_score(r) for r in group]),
                                   float(np.median(times)) if times else None,
                                   paper.get(env, {}).get(key, {}) if key else {}))  # fmt: skip
    return rows


def _paper_budgets(rows: Sequence[SummaryRow]) -> list[str]:
    return sorted({b for r in rows for b in r.paper}, key=lambda b: int(b.rstrip("k")))


def summary_markdown(rows: Sequence[SummaryRow], budgets: Sequence[int], precision: int = 2) -> str:
    """The summary table in Markdown."""
    papers = _paper_budgets(rows)
    header = ["task", "method", *(_budget_text(b) for b in budgets), "final (50 episodes)", "wall clock",
              *(f"paper {b}" for b in papers)]  # fmt: skip
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        cells = [c.text(precision) if c else "—" for c in (r.cells[b] for b in budgets)]
        final = r.final.text(precision) if r.final else "—"
        minutes = f"{r.minutes:.0f} min" if r.minutes is not None else "—"
        paper = [f"{r.paper[b]:.2f}" if b in r.paper else "" for b in papers]
        lines.append("| " + " | ".join([r.env.split("/")[-1], r.method.label, *cells, final, minutes, *paper]) + " |")
    return "\n".join(lines) + "\n"


def summary_csv(rows: Sequence[SummaryRow], budgets: Sequence[int]) -> str:
    """The summary table as CSV: mean, CI and seeds per budget, final, wall clock, paper."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    papers = _paper_budgets(rows)
    cols = ["task", "method"]
    for name in [*map(_budget_text, budgets), "final"]:
        cols += [f"{name}_mean", f"{name}_low", f"{name}_high", f"{name}_seeds"]
    writer.writerow([*cols, "wall_clock_min", *(f"paper_{b}" for b in papers)])
    for r in rows:
        values: list[str] = [r.env, r.method.label]
        for c in [*(r.cells[b] for b in budgets), r.final]:
            values += [f"{c.mean:.4f}", f"{c.low:.4f}", f"{c.high:.4f}", str(c.n)] if c else ["", "", "", "0"]
        values.append(f"{r.minutes:.1f}" if r.minutes is not None else "")
        values += [f"{r.paper[b]:.4f}" if b in r.paper else "" for b in papers]
        writer.writerow(values)
    return buf.getvalue()


def _per_run(rows: Sequence[SummaryRow], budgets: Sequence[int]) -> Iterator[tuple[SummaryRow, Run, list, tuple]]:
    """Each run of the rows, by seed: (row, run, its score at each budget, (final score, share at the goal,
    minutes to the last budget it reached))."""
    for r in rows:
        for run in sorted(r.runs, key=lambda x: (x.seed, x.path.name)):
            scores = [score_at(run, b) for b in budgets]
            reached = [b for b, v in zip(budgets, scores) if v is not None]
            minutes = minutes_to(run, reached[-1]) if reached else None
            yield r, run, scores, (*_final(run), minutes)


def runs_markdown(rows: Sequence[SummaryRow], budgets: Sequence[int], precision: int = 2) -> str:
    """Every run of the summary, one row per seed: its score at each budget, its final 50-episode score and the
    share of those episodes at the goal, and its wall clock to the last budget it reached."""
    header = ["task", "method", "seed", *(_budget_text(b) for b in budgets), "final (50 episodes)", "at the goal",
              "wall clock"]  # fmt: skip
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r, run, scores, (final, success, minutes) in _per_run(rows, budgets):
        cells = [
            *("—" if v is None else f"{v:.{precision}f}" for v in scores),
            "—" if final is None else f"{final:.{precision}f}",
            "—" if success is None else f"{100 * success:.0f} %",
            "—" if minutes is None else f"{minutes:.0f} min",
        ]
        lines.append("| " + " | ".join([r.env.split("/")[-1], r.method.label, str(run.seed), *cells]) + " |")
    return "\n".join(lines) + "\n"


def runs_csv(rows: Sequence[SummaryRow], budgets: Sequence[int]) -> str:
    """The per-run table as CSV, with each run's folder name."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["task", "method", "seed", "run", *(_budget_text(b) for b in budgets), "final", "final_success",
                     "wall_clock_min"])  # fmt: skip
    num = lambda v, digits=4: "" if v is None else f"{v:.{digits}f}"  # noqa: E731
    for r, run, scores, (final, success, minutes) in _per_run(rows, budgets):
        writer.writerow([r.env, r.method.label, run.seed, run.path.name, *map(num, scores), num(final), num(success),
                         num(minutes, 1)])  # fmt: skip
    return buf.getvalue()


@contextlib.contextmanager
def _global_numpy_seed(seed: int) -> Iterator[None]:
    """NumPy's global generator seeded within the block, as it was afterwards: rliable's stratified bootstrap
    draws its resamples from it (``np.random.choice``) whatever ``random_state`` it is given, so without this
    the same runs gave other confidence intervals on every call."""
    saved = np.random.get_state()
    np.random.seed(seed)
    try:
        yield
    finally:
        np.random.set_state(saved)


def comparisons(
    rows: Sequence[SummaryRow], pairs: Sequence[tuple[str, str]], budget: int | None = None
) -> list[dict[str, object]]:
    """For each ``(method, other)`` label pair: mean and IQM over the tasks where both have scores, with
    stratified bootstrap CIs, and the probability that ``method`` improves on ``other`` (rliable).

    Scores are the final 50-episode ones, or the evaluation at ``budget`` when given; a task where either
    method has none (no run there, none trained that far, no final evaluation) is left out, and a pair with
    no such task gives no result."""
    from rliable import library as rly
    from rliable import metrics

    def scores(label: str, env: str) -> list[float]:
        row = next((r for r in rows if r.env == env and r.method.label == label), None)
        vals = [] if row is None else [score_at(x, budget) if budget else final_score(x) for x in row.runs]
        return [v for v in vals if v is not None]

    def matrix(cols: Sequence[list[float]]) -> np.ndarray:
        n = min(len(c) for c in cols)
        return np.array([c[:n] for c in cols]).T  # (seeds, tasks)

    out = []
    for a, b in pairs:
        # the tasks where both methods have a score (at the budget, or a final evaluation)
        envs = [e for e in sorted({r.env for r in rows}) if scores(a, e) and scores(b, e)]
        if not envs:
            continue
        xa, xb = matrix([scores(a, e) for e in envs]), matrix([scores(b, e) for e in envs])
        state = np.random.RandomState(SEED)
        agg = lambda x: np.array([metrics.aggregate_mean(x), metrics.aggregate_iqm(x)])  # noqa: E731
        with warnings.catch_warnings(), _global_numpy_seed(SEED):
            warnings.simplefilter("ignore", FutureWarning)
            point, ci = rly.get_interval_estimates({a: xa, b: xb}, agg, reps=COMPARE_REPS, random_state=state)
            p_point, p_ci = rly.get_interval_estimates(
                {"p": (xa, xb)}, metrics.probability_of_improvement, reps=COMPARE_REPS, random_state=state
            )
        out.append({"method": a, "other": b, "budget": budget, "tasks": [e.split("/")[-1] for e in envs],
                    "mean": (point[a][0], *ci[a][:, 0]), "other_mean": (point[b][0], *ci[b][:, 0]),
                    "iqm": (point[a][1], *ci[a][:, 1]), "other_iqm": (point[b][1], *ci[b][:, 1]),
                    "p_improvement": (float(p_point["p"]), *p_ci["p"][:, 0])})  # fmt: skip
    return out


def comparisons_markdown(results: Sequence[Mapping[str, object]], precision: int = 2) -> str:
    """The comparisons as a Markdown table: which scores each compares (at a budget, or the final 50-episode
    evaluation), over which tasks, mean and IQM of each with their 95 % intervals, and P(method > against)."""

    def f(v: object) -> str:
        point, low, high = v  # type: ignore[misc]
        return f"{point:.{precision}f} [{low:.{precision}f}, {high:.{precision}f}]"

    lines = ["| method | against | scores | tasks | mean | its mean | IQM | its IQM | P(method > against) |",
             "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in results:
        tasks = ", ".join(r["tasks"])  # type: ignore[arg-type]
        budget = r.get("budget")
        scores = "final (50 episodes)" if budget is None else f"at {_budget_text(int(budget))}"
        cells = [f(r[k]) for k in ("mean", "other_mean", "iqm", "other_iqm", "p_improvement")]
        lines.append(f"| {r['method']} | {r['other']} | {scores} | {tasks} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
