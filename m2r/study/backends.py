"""Where a study's jobs run: a local process pool, or Ray. Both give one future per job, chained to the
futures of the jobs it needs, so that a job starts as soon as those are done and no code of m2r's waits in
a loop or keeps a queue: the pool's and Ray's own schedulers do.

- ``local``: a :class:`~concurrent.futures.ProcessPoolExecutor` of ``workers`` processes runs the jobs;
  each job's future is a thread that waits for the futures it needs, then for its own pool future.
- ``ray``: each job is a Ray task (reserving the CPUs it keeps busy) whose arguments are the ObjectRefs
  of the jobs it needs, which Ray resolves before it starts the task.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, ThreadPoolExecutor
from typing import Any

from m2r.study.execute import JobFailed, Result, execute, execute_after, init_worker
from m2r.study.jobs import Job

BACKENDS = ("local", "ray")


def usable_cpus() -> int:
    """CPUs this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def _after(needed: Sequence[tuple[str, Future]], pool: ProcessPoolExecutor, job: Job, root: str) -> Result:
    """Wait for the jobs ``job`` needs, then run it in the pool (one thread per job: no polling, no queue)."""
    for folder, future in needed:
        try:
            future.result()
        except BaseException:
            raise JobFailed(job.folder, f"{job.folder}: not run: it needs {folder}, which failed") from None
    return pool.submit(execute, job, root).result()


@contextlib.contextmanager
def local_futures(jobs: Sequence[Job], root: str, workers: int) -> Iterator[dict[str, Future]]:
    """One future per job (by folder) on a local pool of ``workers`` processes; ``jobs`` in dependency order."""
    import multiprocessing

    stopping = multiprocessing.get_context().Event()
    with ProcessPoolExecutor(max_workers=workers, initializer=init_worker, initargs=(stopping,)) as pool:
        pool.submit(os.getpid).result()  # start the workers from this thread, before any other thread exists
        with ThreadPoolExecutor(max_workers=max(1, len(jobs)), thread_name_prefix="m2r-study") as waiters:
            futures: dict[str, Future] = {}
            for job in jobs:
                needed = [(d, futures[d]) for d in job.deps if d in futures]
                futures[job.folder] = waiters.submit(_after, needed, pool, job, root)
            try:
                yield futures
            except BaseException:  # Ctrl-C: no job starts any more; those running end with their commands
                stopping.set()
                pool.shutdown(wait=False, cancel_futures=True)
                raise


@contextlib.contextmanager
def ray_futures(jobs: Sequence[Job], root: str, address: str | None = None) -> Iterator[dict[str, Future]]:
    """One future per job (by folder) on Ray: the cluster at ``address`` (``auto``: the one this machine is part
    of), a Ray already initialised in this process, or else a local one; ``jobs`` in dependency order."""
    try:
        import ray
    except ImportError:
        from m2r.study.spec import StudyError

        raise StudyError("--backend ray needs Ray: pip install 'm2r[ray]'") from None
    started = not ray.is_initialized()
    if started:
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    try:
        task = ray.remote(execute_after)
        refs: dict[str, Any] = {}
        for job in jobs:
            needed = [refs[d] for d in job.deps if d in refs]
            refs[job.folder] = task.options(num_cpus=job.cpus, name=job.folder, max_retries=1).remote(
                job, root, *needed
            )
        try:
            yield {folder: ref.future() for folder, ref in refs.items()}
        except BaseException:  # Ctrl-C: stop the study's tasks (a Ray this study started goes with them)
            for ref in refs.values():
                ray.cancel(ref, force=True)
            raise
    finally:
        if started:
            ray.shutdown()


def cluster_cpus() -> int:
    """The CPUs of the Ray cluster this process is connected to."""
    import ray

    return max(1, int(ray.cluster_resources().get("CPU", 1)))


def failure(err: BaseException, folder: str) -> str:
    """One line for a job's failure (a Ray task's error is unwrapped to its cause)."""
    cause = getattr(err, "cause", None) or err
    if isinstance(cause, JobFailed):
        if cause.folder != folder:  # Ray failed the job because one it needs failed
            return f"{folder}: not run: it needs {cause.folder}, which failed"
        return cause.message
    from m2r.errors import one_line

    return f"{folder}: {one_line(cause)}"
