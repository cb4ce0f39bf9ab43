"""``m2r study run`` and ``status``: the plan of a study, then its jobs that are not done, in dependency order.

Each job's state is read from its folder first (:func:`m2r.study.jobs.job_state`): a finished job is
skipped, an interrupted one continued, and a folder that holds other settings stops the study before
anything runs. The jobs left go to a backend (:mod:`m2r.study.backends`), and each one that ends prints
a line with its rate and the study's estimated time left.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import as_completed
from pathlib import Path

from m2r.run_folder import MODEL_FILE
from m2r.study.jobs import CONFLICT, DONE, Job, State, is_running, job_state
from m2r.study.progress import completion_line, fmt_duration, measured_rates, plan_table, seconds_left
from m2r.study.spec import Study, StudyError

Print = Callable[[str], None]


def _print(text: str) -> None:
    print(text, flush=True)


def study_states(study: Study, root: Path) -> dict[str, State]:
    """Every job's state (by folder), marked running where a process holds its log."""
    states = {}
    for job in study.jobs:
        state = job_state(job, root)
        state.running = state.state != DONE and is_running(job, root)
        states[job.folder] = state
    return states


def _policy_problems(study: Study, job: Job, states: Mapping[str, State], root: Path) -> list[str]:
    """Why ``job`` (a dataset playing a run's final policy) cannot run: the run of another study is not done, or
    a done run's model.zip is not there (a committed run keeps only its small files); ``[]`` when it can."""
    runs = [(study.file, root, dep, states[dep.folder]) for dep in map(study.job, job.deps) if dep.stage == "finetune"]
    runs += [(n.file, n.root, n.job, job_state(n.job, n.root)) for n in job.needed]
    problems = []
    for file, run_root, run, state in runs:
        where = f"{job.where}: plays the final policy of {run.folder} ({file})"
        if state.state != DONE:
            if run in study.jobs:
                continue  # this study runs it first
            if is_running(run, run_root):
                problems.append(f"{where}, which is running now: run this study again once it is done")
            else:
                problems.append(f"{where}, which is {state.state}: run m2r study run {file} --only {run.group} first")
        elif not (run_root / run.folder / MODEL_FILE).is_file():
            problems.append(
                f"{where}, which is done but has no model.zip (a committed run keeps only its small files): to "
                f"train it again, move {run_root / run.folder} away and run m2r study run {file} --only {run.group}"
            )
    return problems


def select_jobs(study: Study, names: Sequence[str]) -> Study:
    """``study`` with only the jobs of ``names`` and those they still need: the encoders and datasets of the jobs
    that are not done. A name is a dataset, encoder, run grid or probe grid of the file, or ``datasets/NAME``,
    ``encoders/NAME``, ``runs/GRID``, ``probes/GRID`` where one name is used for two kinds."""
    root = study.out.absolute()
    by_folder = {job.folder: job for job in study.jobs}
    kinds = {job.slot.split("/")[0] for job in study.jobs}
    chosen: set[str] = set()
    for name in names:
        kind, _, group = name.rpartition("/") if name.split("/")[0] in kinds else ("", "", name)
        matched = [j for j in study.jobs if group in j.groups and (not kind or j.slot.split("/")[0] == kind)]
        if not matched:
            known = sorted({f"{j.slot.split('/')[0]}/{g}" for j in study.jobs for g in j.groups})
            raise StudyError(f"{study.file}: --only {name}: no dataset, encoder, run or probe grid of that name; "
                             f"the file has {', '.join(known)}")  # fmt: skip
        todo = [j.folder for j in matched]
        while todo:
            folder = todo.pop()
            if folder not in chosen:
                chosen.add(folder)
                if job_state(by_folder[folder], root).state != DONE:
                    todo += by_folder[folder].deps
    return dataclasses.replace(study, jobs=[job for job in study.jobs if job.folder in chosen],
                               every_job=tuple(study.timed_jobs))  # fmt: skip


def default_workers(study: Study) -> int:
    """Usable CPUs ÷ torch threads per job (at least 1)."""
    from m2r.study.backends import usable_cpus

    return max(1, usable_cpus() // study.threads)


def show_plan(study: Study, workers: int, out: Print = _print) -> dict[str, State]:
    """Print the study's table (each job: state, progress, estimate); returns the states."""
    root = study.out.absolute()
    states = study_states(study, root)
    out(f"study {study.name}: {study.file} -> {study.out}")
    out(plan_table(study.jobs, states, measured_rates(study.timed_jobs, root), workers))
    return states


def held_last(todo: Sequence[Job], states: Mapping[str, State]) -> list[Job]:
    """``todo`` (in dependency order) with the jobs another process runs now, and those that need them, after the
    rest: a worker would wait for such a job's lock while other jobs are ready."""
    held = {job.folder for job in todo if states[job.folder].running}
    for job in todo:
        if any(d in held for d in job.deps):
            held.add(job.folder)
    return [j for j in todo if j.folder not in held] + [j for j in todo if j.folder in held]


def run_study(
    study: Study,
    workers: int | None = None,
    backend: str = "local",
    address: str | None = None,
    dry_run: bool = False,
    out: Print = _print,
) -> int:
    """Run every job of ``study`` that is not done; returns the exit code (0: all done, 1: some failed).

    Raises :class:`StudyError` before running anything when a job's folder holds other settings.
    """
    from m2r.study.backends import failure, local_futures, ray_futures

    root = study.out.absolute()
    workers = workers or default_workers(study)
    states = show_plan(study, workers, out)
    conflicts = [s for s in states.values() if s.state == CONFLICT]
    if conflicts:
        more = f" (and {len(conflicts) - 1} more job(s) like it)" if len(conflicts) > 1 else ""
        raise StudyError(conflicts[0].detail + more)
    todo = held_last([job for job in study.jobs if states[job.folder].state != DONE], states)
    if dry_run:
        return 0
    unplayable = [why for job in todo for why in _policy_problems(study, job, states, root)]
    if unplayable:
        more = f" (and {len(unplayable) - 1} more like it)" if len(unplayable) > 1 else ""
        raise StudyError(unplayable[0] + more)
    if not todo:
        out("nothing to do: every job is done")
        return 0
    root.mkdir(parents=True, exist_ok=True)
    if backend == "ray":
        futures_of = ray_futures(todo, str(root), address)
    else:
        futures_of = local_futures(todo, str(root), workers)
    start, failed, ran = time.monotonic(), [], 0
    with futures_of as futures:
        if backend == "ray":
            from m2r.study.backends import cluster_cpus

            workers = max(1, cluster_cpus() // study.threads)
        out(f"running {len(todo)} job(s) on {backend} ({workers} at a time); logs in {study.out / 'logs'}")
        job_of = {future: study.job(folder) for folder, future in futures.items()}
        finished: set[str] = set()
        for index, future in enumerate(as_completed(job_of), 1):
            job = job_of[future]
            finished.add(job.folder)
            rates = measured_rates(study.timed_jobs, root)
            left = sum(seconds_left(j, states[j.folder], rates) for j in todo if j.folder not in finished)
            try:
                result = future.result()
            except Exception as err:
                failed.append(job.folder)
                out(f"[{index}/{len(todo)}] failed {failure(err, job.folder)}")
                continue
            ran += result.ran
            out(completion_line(index, len(todo), job, result.seconds, result.work, left, workers, result.ran))
    took = fmt_duration(time.monotonic() - start)
    if failed:
        out(
            f"study {study.name}: {len(todo) - len(failed)} of {len(todo)} job(s) done, {len(failed)} failed, in "
            f"{took}; fix what their logs say and rerun the same command to continue"
        )
        return 1
    out(f"study {study.name}: {len(todo)} job(s) done in {took} ({ran} run, {len(todo) - ran} found done)")
    return 0
