"""A study's plan and progress: the table of its jobs (state, work done, estimated cost) and the line each
finished job prints (its rate, and the study's estimated time left).

Costs are estimated from rates measured in the study itself (each finished job records its seconds and
work in ``jobs/<job>.timing.json``, whether or not ``--only`` selects it): per algorithm, mode and observations
for runs, falling back to the algorithm family's, per encoder architecture for pretraining, falling back to any
encoder's, then to :data:`DEFAULT_RATES` (a run: its family's ``typical_steps_per_second``).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path

from m2r.study.jobs import CONFLICT, DONE, Job, State

# Work per second when the study has measured none (rough CPU figures at 64 px, one thread per job):
# collect in episodes/s, pretrain in steps/s, probe in probes/s of a 100-episode dataset (a run's is its
# algorithm family's, in the registry).
DEFAULT_RATES = {"collect": 0.5, "pretrain": 2.0, "probe": 0.05}


def rate_keys(job: Job) -> list[str]:
    """The keys a job's rate is looked up by, most specific first."""
    if job.stage == "pretrain" and job.options.get("architecture"):  # a CURL encoder is ~5x a NatureCNN's cost
        return [f"pretrain/{job.options['architecture']}", "pretrain"]
    if job.stage != "finetune":
        return [job.stage]
    from m2r.rl.algorithms import family

    o = job.options
    fam = family(o["algo"])
    return [f"{o['algo']}/{o['mode']}/{o['obs_mode']}", fam]


def measured_rates(jobs: Sequence[Job], root: Path) -> dict[str, float]:
    """Work per second measured by the study's finished jobs, by each of their :func:`rate_keys`."""
    sums: dict[str, list[float]] = {}
    for job in jobs:
        try:
            timing = json.loads((root / job.timing_file).read_text())
            work, seconds = float(timing["work"]), float(timing["seconds"])
        except (OSError, ValueError, KeyError, TypeError):
            continue
        if work <= 0 or seconds <= 0:
            continue
        for key in rate_keys(job):
            total = sums.setdefault(key, [0.0, 0.0])
            total[0] += work
            total[1] += seconds
    return {key: work / seconds for key, (work, seconds) in sums.items()}


def rate_of(job: Job, rates: Mapping[str, float]) -> tuple[float, bool]:
    """(work per second, measured?) of ``job``."""
    keys = rate_keys(job)
    for key in keys:
        if key in rates:
            return rates[key], True
    if job.stage != "finetune":
        return DEFAULT_RATES[job.stage], False
    from m2r.rl.algorithms import FAMILIES

    return FAMILIES[keys[-1]].typical_steps_per_second, False


def seconds_left(job: Job, state: State, rates: Mapping[str, float]) -> float:
    """Estimated seconds of work left in ``job``."""
    if state.state in (DONE, CONFLICT):
        return 0.0
    return max(0, state.total - state.done) / rate_of(job, rates)[0]


def fmt_duration(seconds: float) -> str:
    """``0:42``, ``12:05``, ``3:02:10``."""
    s = round(seconds)
    h, rest = divmod(s, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


def fmt_rate(rate: float) -> str:
    return f"{rate:.3g}" if rate < 100 else f"{rate:.0f}"


def plan_table(jobs: Sequence[Job], states: Mapping[str, State], rates: Mapping[str, float], workers: int) -> str:
    """The study's jobs, one line each: stage, state, progress, estimated time left; then the totals."""
    rows = [("job", "stage", "state", "progress", "estimate")]
    total_left = 0.0
    counts: dict[str, int] = {}
    for job in jobs:
        state = states[job.folder]
        counts[state.label] = counts.get(state.label, 0) + 1
        left = seconds_left(job, state, rates)
        total_left += left
        if state.state in (DONE, CONFLICT):
            estimate = "-"
        else:
            rate, measured = rate_of(job, rates)
            unit = job.unit.split()[-1]
            estimate = f"{fmt_duration(left)} at {fmt_rate(rate)} {unit}/s ({'measured' if measured else 'default'})"
        progress = f"{min(state.done, state.total)}/{state.total} {job.unit}"
        rows.append((job.folder, job.stage, state.label, progress, estimate))
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)) + "  " + r[4] for r in rows]
    order = ("done", "running", "partial", "missing", "conflict")
    summary = ", ".join(f"{counts[k]} {k}" for k in order if k in counts)
    left = ""
    if any(states[job.folder].state != DONE for job in jobs):
        on = f"{fmt_duration(total_left / max(1, workers))} on {workers} worker{'s' * (workers != 1)}"
        left = f"; work left: about {fmt_duration(total_left)} ({on})"
    lines.append(f"{len(jobs)} jobs: {summary}{left}")
    return "\n".join(line.rstrip() for line in lines)


def completion_line(
    index: int, count: int, job: Job, seconds: float, work: int, left: float, workers: int, ran: bool = True
) -> str:
    """``[3/6] done runs/...: 300 env steps in 0:12 (25 env steps/s); 3 jobs left, ETA 0:30``."""
    rate = f" ({fmt_rate(work / seconds)} {job.unit}/s)" if seconds > 0 and work > 0 else ""
    jobs_left = count - index
    eta = f"ETA {fmt_duration(left / max(1, workers))}" if jobs_left else "study done"
    unit = job.unit.removesuffix("s") if work == 1 else job.unit  # 1 probe, 2 probes
    what = f"{work} {unit} in {fmt_duration(seconds)}{rate}" if ran else "found done (another study finished it)"
    return f"[{index}/{count}] done {job.folder}: {what}; {jobs_left} job{'s' * (jobs_left != 1)} left, {eta}"
