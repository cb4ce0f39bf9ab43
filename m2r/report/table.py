"""Aggregation over seeds: values at milestones, mean learning curves and the paper's sample-efficiency metric.

Definitions (the same in the table, the CSV and the plots):

- The value of a run at step ``t`` is its evaluation at the largest evaluation timesteps ``<= t``.
- A method's value at a milestone is the mean ± std (``ddof=0``) over seeds of those values. When some
  seed has not trained up to the milestone yet, the milestone is *clipped* to the last evaluation step that
  every such seed has (``at``), and every seed is read there.
- A method's mean curve is, on every evaluation step of any seed between the latest first evaluation and
  the earliest last evaluation of its seeds, the mean ± std over seeds of their values at that step.
- Sample efficiency of a method at a milestone: the first step of its mean curve at which the mean reaches
  (``>=``) the reference's mean at that milestone; ``None`` (not reached) when it never does within the curve.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from m2r.report.errors import ReportError
from m2r.report.methods import Method
from m2r.report.runs import Run, config_differences, group_runs
from m2r.rl.algorithms import FAMILIES, find
from m2r.scores import normalized_score, reference_returns

DEFAULT_MILESTONES = (100_000, 500_000)
REFERENCE_MODES = ("joint", "finetune", "frozen", "scratch")  # preference order of the default reference


@dataclass
class Curve:
    """A method's mean ± std over seeds at each evaluation step where every seed has data."""

    timesteps: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    n_seeds: int

    @property
    def last(self) -> int | None:
        return int(self.timesteps[-1]) if len(self.timesteps) else None


def mean_curve(runs: Sequence[Run]) -> Curve:
    """Mean ± std over ``runs`` on the union of their evaluation steps within the range all of them cover."""
    lo = max(int(r.timesteps[0]) for r in runs)
    hi = min(r.last_eval for r in runs)
    grid = np.unique(np.concatenate([r.timesteps for r in runs]))
    grid = grid[(grid >= lo) & (grid <= hi)]
    if not len(grid):
        empty = np.zeros(0)
        return Curve(grid, empty, empty, len(runs))
    values = np.stack([r.returns[np.searchsorted(r.timesteps, grid, side="right") - 1] for r in runs])
    return Curve(grid, values.mean(axis=0), values.std(axis=0), len(runs))


@dataclass
class MilestoneValue:
    """A method's evaluation return at one milestone, over its seeds."""

    milestone: int
    at: int  # the step the seeds are read at: the milestone, or less when clipped
    values: list[float]  # one per seed with an evaluation <= at
    seeds: list[int]
    n_runs: int
    provisional: bool  # a run in progress has not evaluated up to the milestone yet: the value may change

    @property
    def clipped(self) -> bool:
        return self.at < self.milestone

    @property
    def mean(self) -> float:
        return float(np.mean(self.values)) if self.values else math.nan

    @property
    def std(self) -> float:
        return float(np.std(self.values)) if self.values else math.nan


def milestone_value(runs: Sequence[Run], milestone: int) -> MilestoneValue:
    """The value of ``runs`` at ``milestone``, clipped to what every seed has evaluated when some fall short."""
    short = [r.last_eval for r in runs if r.trained_steps < milestone]
    at = min([milestone, *short])
    values, seeds = [], []
    for run in runs:
        v = run.value_at(at)
        if v is not None:
            values.append(v)
            seeds.append(run.seed)
    provisional = any(r.in_progress and r.last_eval < milestone for r in runs)
    return MilestoneValue(milestone, at, values, seeds, len(runs), provisional)


def steps_to_reach(curve: Curve, target: float) -> int | None:
    """The first step of ``curve`` whose mean is ``>= target`` (returns: higher is better), else ``None``."""
    tol = 1e-9 * max(1.0, abs(target))
    hits = np.flatnonzero(curve.mean >= target - tol)
    return int(curve.timesteps[hits[0]]) if len(hits) else None


@dataclass
class MethodResult:
    """One method on one task: its runs (seeds), mean curve and values at the milestones."""

    env: str
    method: Method
    runs: list[Run]
    curve: Curve
    values: dict[int, MilestoneValue]

    @property
    def label(self) -> str:
        return self.method.label

    @property
    def n_in_progress(self) -> int:
        return sum(r.in_progress for r in self.runs)

    @property
    def in_progress(self) -> bool:
        return self.n_in_progress > 0


@dataclass
class Efficiency:
    """Env steps a method needs to reach the reference's mean return at a milestone."""

    reference: MethodResult
    milestone: int
    target: float  # the reference's mean return at the milestone
    target_at: int  # where the reference was read (< milestone when clipped)
    steps: int | None  # None: not reached
    searched_to: int | None  # the last step of the method's mean curve
    provisional: bool  # may change: the target may move, or a method in progress may still reach it

    @property
    def reached(self) -> bool:
        return self.steps is not None


@dataclass
class TaskResult:
    """Every method on one task, with each method's reference for the sample-efficiency metric."""

    env: str
    methods: list[MethodResult]
    references: dict[Method, MethodResult | None]  # method -> its reference (None: no reference or itself)
    efficiency: dict[tuple[Method, int], Efficiency]
    reference_methods: set[Method] = field(default_factory=set)
    reference_returns: tuple[float, float] | None = None  # (R_zero, R_expert) of the env, for the score

    def score(self, value: float) -> float | None:
        """The expert-normalised score of a return, ``None`` without reference returns (or a non-finite return)."""
        if self.reference_returns is None or not math.isfinite(value):
            return None
        return normalized_score(value, self.reference_returns)

    def score_scale(self) -> float | None:
        """``1 / (R_expert - R_zero)``: what a std of returns is in score units."""
        if self.reference_returns is None:
            return None
        zero, expert = self.reference_returns
        return 1.0 / abs(expert - zero)

    @property
    def name(self) -> str:
        """The env id without its namespace: ``EdgeFollow-v0``."""
        return self.env.rsplit("/", 1)[-1]

    def is_reference(self, result: MethodResult) -> bool:
        return result.method in self.reference_methods


@dataclass
class Report:
    """Everything ``m2r report`` prints, writes and plots."""

    milestones: tuple[int, ...]
    tasks: list[TaskResult]
    skipped: list[Path] = field(default_factory=list)  # runs in progress with no evaluation yet
    notes: list[str] = field(default_factory=list)
    reference_label: str | None = None  # --reference, or None for the default (M2CURL of the same family)

    @property
    def runs(self) -> list[Run]:
        return [r for t in self.tasks for m in t.methods for r in m.runs]


def default_reference(methods: Iterable[MethodResult], family: str, variant: str | None = None) -> MethodResult | None:
    """The family's M2CURL method with the paper's settings (visuotactile, all λ = 1) to compare a method with.

    Preference: the same ``--variant`` as the method (so that e.g. runs at ``--variant "batch 64"`` are
    compared with M2CURL at batch 64), then no variant, then any; within that, joint training first (see
    ``REFERENCE_MODES``), then the most seeds, then the label. ``variant=None`` gives the family's main
    reference, which is also the one for an M2CURL method that would otherwise be its own.
    """
    candidates = [
        m
        for m in methods
        if m.method.is_m2curl and m.method.family == family and m.method.obs_mode == "visuotactile"
        and m.method.lambdas is None
    ]  # fmt: skip

    def preference(m: MethodResult) -> tuple:
        match = 0 if m.method.variant == variant else 1 if m.method.variant is None else 2
        return match, REFERENCE_MODES.index(m.method.mode), -len(m.runs), m.label

    return min(candidates, key=preference, default=None)


def _efficiency(result: MethodResult, ref: MethodResult, milestone: int) -> Efficiency | None:
    target = ref.values[milestone]
    if not target.values:
        return None
    steps = steps_to_reach(result.curve, target.mean)
    return Efficiency(
        reference=ref,
        milestone=milestone,
        target=target.mean,
        target_at=target.at,
        steps=steps,
        searched_to=result.curve.last,
        provisional=target.provisional or (steps is None and result.in_progress),
    )


def build_report(
    runs: Sequence[Run],
    milestones: Sequence[int] = DEFAULT_MILESTONES,
    reference: str | None = None,
    skipped: Sequence[Path] = (),
) -> Report:
    """Group ``runs`` by task and method and compute the table, the curves and the sample-efficiency metric.

    ``reference``: a method label used as every method's reference on each task that has it; by default
    each method is compared with the M2CURL method of its own family (see :func:`default_reference`).
    """
    milestones = tuple(sorted(set(int(m) for m in milestones)))
    if not milestones or milestones[0] <= 0:
        raise ReportError(f"milestones must be positive env steps, got {list(milestones)}")
    if not runs:
        raise ReportError("no runs to report")
    notes: list[str] = []
    tasks: list[TaskResult] = []
    for env, by_method in group_runs(runs).items():
        methods = [
            MethodResult(env, m, rs, mean_curve(rs), {ms: milestone_value(rs, ms) for ms in milestones})
            for m, rs in by_method.items()
        ]
        for result in methods:
            diff = config_differences(result.runs)
            if diff:
                text = "; ".join(f"{k} = {', '.join(map(repr, v))}" for k, v in diff.items())
                notes.append(f"{result.label} on {env}: its seeds differ in config ({text})")
        references: dict[Method, MethodResult | None] = {m.method: None for m in methods}
        chosen: set[Method] = set()
        if reference is not None:
            ref = next((m for m in methods if m.label == reference), None)
            if ref is None:
                notes.append(f"{env}: no runs of the reference {reference}; no sample-efficiency numbers")
            else:
                chosen.add(ref.method)
            for m in methods:
                references[m.method] = None if m is ref else ref
        else:
            for family in sorted({m.method.family for m in methods}):
                main = default_reference(methods, family)
                if main is None:
                    notes.append(
                        f"{env}: no {find(family, augment=True, contrastive=True).display} run (visuotactile, all "
                        f"λ=1) to compare the {FAMILIES[family].display} family with; no sample-efficiency numbers "
                        "for it"
                    )
                    continue
                chosen.add(main.method)
                for m in (m for m in methods if m.method.family == family):
                    ref = default_reference(methods, family, m.method.variant)
                    if ref is m:  # the M2CURL run of its own variant: compared with the family's main one
                        ref = main
                    references[m.method] = None if ref is m else ref
                    chosen.add(ref.method)
            for m in chosen:  # a reference's row gives the targets, not its own efficiency
                references[m] = None
        efficiency = {}
        for m in methods:
            ref = references[m.method]
            if ref is None:
                continue
            for ms in milestones:
                eff = _efficiency(m, ref, ms)
                if eff is not None:
                    efficiency[(m.method, ms)] = eff
        tasks.append(TaskResult(env, methods, references, efficiency, chosen, reference_returns(env)))
    if reference is not None and not any(t.is_reference(m) for t in tasks for m in t.methods):
        labels = sorted({m.label for t in tasks for m in t.methods})
        raise ReportError(f"--reference {reference!r} matches no method; the methods are: {', '.join(labels)}")
    if skipped:
        notes.append(
            f"{len(skipped)} run(s) in progress with no evaluation yet were left out: "
            + ", ".join(str(p) for p in skipped)
        )
    return Report(milestones, tasks, list(skipped), notes, reference)
