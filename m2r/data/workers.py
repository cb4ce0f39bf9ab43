"""The workers of a collection: one job (episodes -> one shard) each, in this process or in spawned ones.

Machine ``i`` of ``n`` collects the episodes ``e`` with ``e % n == i``; its worker ``w`` of ``W``
collects every ``W``-th of those, into its own shard file. Workers report progress as tuples on a
queue; Ctrl-C lets them finish their episode, a second one stops them (the shards are crash-safe).
"""

from __future__ import annotations

import contextlib
import errno
import multiprocessing as mp
import os
import queue as queue_mod
import signal
import sys
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from m2r.data.episodes import collection_env, run_episode
from m2r.data.format import CollectError
from m2r.data.policies import PolicySpec, make_policy
from m2r.data.progress import Progress
from m2r.data.writer import DatasetMeta, EpisodeRecorder, ShardWriter, create_shard
from m2r.errors import debug_enabled, is_disk_error, is_full_disk, one_line


@dataclass
class Job:
    """What one worker does: play ``episodes`` and append them to ``path``."""

    worker: int
    path: Path
    episodes: list[int]
    env_spec: Any
    env_kwargs: dict[str, Any]
    max_episode_steps: int | None
    policy: PolicySpec
    expert_noise: float
    deterministic: bool
    seed: int
    compression: str
    fsync: bool
    meta: DatasetMeta
    trust_pickle: bool = False


def run_job(job: Job, report: Callable[[tuple], None], should_stop: Callable[[], bool] = lambda: False) -> None:
    """Run a worker's episodes in this process; ``report`` gets progress messages (tuples).

    A full disk is an ``OSError(ENOSPC)`` that names the shard (whatever HDF5 or the journal said), a read-only
    filesystem an ``OSError(EROFS)``.
    """
    try:
        _run_job(job, report, should_stop)
    except OSError as err:
        if not is_disk_error(err):
            raise
        code = errno.ENOSPC if is_full_disk(err) else errno.EROFS
        raise OSError(code, os.strerror(code), str(job.path)) from err


def _run_job(job: Job, report: Callable[[tuple], None], should_stop: Callable[[], bool]) -> None:
    env = collection_env(job.env_spec, job.env_kwargs, job.max_episode_steps)
    try:
        policy = make_policy(job.policy, env, job.expert_noise, job.deterministic, job.trust_pickle)
        if not job.path.exists():
            create_shard(job.path, job.meta)
        with ShardWriter(job.path, job.compression, fsync=job.fsync) as writer:
            pending = [0]
            last = [time.monotonic()]

            def on_step() -> None:
                pending[0] += 1
                now = time.monotonic()
                if now - last[0] > 0.2:
                    report(("steps", job.worker, pending[0]))
                    pending[0], last[0] = 0, now

            for index in job.episodes:
                if should_stop():
                    break
                if index in writer.complete:
                    continue
                recorder = EpisodeRecorder(job.meta.observation_space, job.meta.action_space)
                ep = run_episode(env, policy, recorder, index, job.seed, on_step)
                writer.write(ep)
                report(("steps", job.worker, pending[0]))
                pending[0] = 0
                report(("episode", job.worker, index, ep.length, ep.episode_return, ep.attrs.get("success")))
    finally:
        env.close()


def _die_with_parent() -> None:
    """Linux: SIGKILL this worker when the collector dies, however it dies."""
    with contextlib.suppress(Exception):
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


def _worker_main(job: Job, q: Any, stop: Any) -> None:
    _die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides: finish the episode, or kill
    parent = mp.parent_process()
    if parent is not None and not parent.is_alive():
        return
    try:
        run_job(job, q.put, stop.is_set)
        q.put(("done", job.worker))
    except BaseException as err:
        summary = f"{type(err).__name__}: {one_line(err)}"
        q.put(("error", job.worker, summary, traceback.format_exc(), is_full_disk(err)))


def run_jobs(jobs: list[Job], progress: Progress) -> bool:
    """Run the jobs (in-process for one, else one spawned process each); False when interrupted."""
    if len(jobs) == 1:
        try:
            run_job(jobs[0], progress)
        except KeyboardInterrupt:
            return False
        return True
    ctx = mp.get_context("spawn")
    q, stop = ctx.Queue(), ctx.Event()
    procs = {
        j.worker: ctx.Process(target=_worker_main, args=(j, q, stop), name=f"m2r-collect-{j.worker}") for j in jobs
    }
    for p in procs.values():
        p.start()
    running, interrupted, failure, disk_full = set(procs), False, None, None
    try:
        while running:
            try:
                try:
                    msg = q.get(timeout=0.5)
                except queue_mod.Empty:
                    for w in list(running):
                        if not procs[w].is_alive() and procs[w].exitcode != 0:
                            failure = failure or (
                                f"worker {w} died (exit code {procs[w].exitcode}); its finished episodes are saved"
                            )
                            running.discard(w)
                    if failure:
                        break
                    continue
                if msg[0] in ("done", "error"):
                    running.discard(msg[1])
                    if msg[0] == "error":
                        _, worker, summary, trace, disk = msg
                        failure = f"worker {worker} failed: {summary}"
                        disk_full = next(j.path for j in jobs if j.worker == worker) if disk else None
                        if debug_enabled():
                            print(f"worker {worker}:\n{trace}", file=sys.stderr)
                        break
                else:
                    progress(msg)
            except KeyboardInterrupt:
                if interrupted:
                    break  # a second Ctrl-C: stop now (the shards are crash-safe)
                interrupted = True
                stop.set()
                progress.bar.write("stopping after the current episodes (Ctrl-C again to stop now)", file=sys.stderr)
    finally:
        stop.set()
        for p in procs.values():
            p.join(timeout=0 if running else 5)
            if p.is_alive():
                p.terminate()
                p.join()
        with contextlib.suppress(Exception):  # messages sent before the end still count
            while True:
                msg = q.get_nowait()
                if msg[0] in ("steps", "episode"):
                    progress(msg)
    if disk_full is not None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(disk_full))
    if failure:
        raise CollectError(failure)
    return not interrupted
