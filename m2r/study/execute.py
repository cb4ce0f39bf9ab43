"""Running one job where a backend put it (a local worker process, a Ray task): the real stage command.

:func:`execute` locks the job's log (``logs/<job>.log``), reads what the job's folder holds, and runs
``python -m m2r <stage> --config jobs/<job>.yaml --out <job> [--resume | --overwrite]`` from the study folder,
its output appended to the log. The lock lives as long as any process of the job: one started by a study
that was killed keeps it until it ends, and the next study waits for it instead of running the job twice.
A job's process dies with the process that started it (Linux), so killing a study leaves nothing running.
"""

from __future__ import annotations

import fcntl
import json
import os
import shlex
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from m2r.atomic import atomic_write_text
from m2r.study.jobs import CONFLICT, DONE, Job, job_state

# Runs ``m2r`` in the job's process, set to be killed when its parent (the worker) dies; argv[1] is the pid
# of that parent, which has died already if it is not the parent any more.
_CHILD = """\
import os, signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)  # Ctrl-C ends the job (its worker ignores it)
if sys.platform.startswith("linux"):
    import ctypes
    ctypes.CDLL(None).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
if os.getppid() != int(sys.argv[1]):
    sys.exit("m2r study: the study that started this job has ended")
sys.argv = ["m2r", *sys.argv[2:]]
import runpy
runpy.run_module("m2r", run_name="__main__", alter_sys=True)
"""
PROGRESS_SECONDS = "30"  # how often a job's progress bars write a line to its log


class JobFailed(RuntimeError):
    """A job's command failed (or a job it needs did); the message says which and how."""

    def __init__(self, folder: str, message: str) -> None:
        super().__init__(folder, message)
        self.folder, self.message = folder, message

    def __str__(self) -> str:
        return self.message


@dataclass(frozen=True)
class Result:
    """What running a job did: ``ran`` (the command ran) or ``done`` already, the work done and its seconds."""

    folder: str
    ran: bool
    work: int
    total: int
    seconds: float


_stopping: Any = None  # a local worker's multiprocessing.Event: set when its study was interrupted


def init_worker(stopping: Any = None) -> None:
    """A local worker's initializer: killed when its parent dies (Linux), deaf to Ctrl-C (which its job's
    command, in the same process group, gets and ends on), and starting no job once ``stopping`` is set."""
    import signal

    global _stopping
    if sys.platform.startswith("linux"):
        import ctypes

        ctypes.CDLL(None).prctl(1, signal.SIGKILL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _stopping = stopping


def child_env(job: Job) -> dict[str, str]:
    """The job's environment: this one, with this m2r first on the path and the job's thread count."""
    import m2r

    env = dict(os.environ)
    source = str(Path(m2r.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join([source, *filter(None, env.get("PYTHONPATH", "").split(os.pathsep))])
    threads = str(job.options.get("threads") or 1)
    for key in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        env.setdefault(key, threads)
    env.setdefault("TQDM_MININTERVAL", PROGRESS_SECONDS)
    env["PYTHONUNBUFFERED"] = "1"
    return env


def execute(job: Job, root: str | os.PathLike) -> Result:
    """Run ``job`` in the study folder ``root`` unless its folder holds it done; continue it where it stopped.

    Raises :class:`JobFailed` when its command fails, and the state's error when its folder holds another
    job's settings (nothing is changed then).
    """
    from m2r.study.spec import StudyError

    root = Path(root)
    log = root / job.log_file
    log.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)  # waits while a process of an earlier study still runs this job
        if _stopping is not None and _stopping.is_set():
            raise JobFailed(job.folder, f"{job.folder}: not run: the study was interrupted")
        before = job_state(job, root)
        if before.state == CONFLICT:
            raise StudyError(before.detail)
        if before.state == DONE:
            return Result(job.folder, False, 0, before.total, 0.0)
        options = {k: v for k, v in job.options.items() if k not in ("out", "resume", "overwrite")}
        atomic_write_text(root / job.options_file, yaml.safe_dump(options, sort_keys=True))
        argv = job.argv(before.flags)
        stamp = time.strftime("%Y-%m-%d %H:%M:%S")
        os.write(fd, f"\n== {stamp} m2r {shlex.join(argv)}\n".encode())
        start = time.monotonic()
        code = subprocess.call(
            [sys.executable, "-c", _CHILD, str(os.getpid()), *argv],
            cwd=root,
            stdin=subprocess.DEVNULL,
            stdout=fd,
            stderr=fd,
            env=child_env(job),
        )
        seconds = time.monotonic() - start
        after = job_state(job, root)
        if code != 0 or after.state != DONE:
            why = f"exit code {code}" if code else f"it ended {after.state}"
            raise JobFailed(
                job.folder, f"{job.folder}: m2r {job.stage} failed ({why}): {last_line(log)} (log: {job.log_file})"
            )
        work = max(0, after.done - before.done)
        timing = {"seconds": round(seconds, 3), "work": work, "unit": job.unit}
        atomic_write_text(root / job.timing_file, json.dumps(timing, sort_keys=True) + "\n")
        return Result(job.folder, True, work, after.total, seconds)
    finally:
        os.close(fd)


def execute_after(job: Job, root: str, *needed: Result) -> Result:
    """:func:`execute`, for a backend that passes it the results of the jobs it needs (Ray's ObjectRefs)."""
    return execute(job, root)


def last_line(path: Path) -> str:
    """The last line of a log that says something (a stage's one-line error), shortened."""
    try:
        with path.open("rb") as fh:
            fh.seek(max(0, path.stat().st_size - 8192))
            lines = fh.read().decode(errors="replace").replace("\r", "\n").splitlines()
    except OSError:
        return ""
    text = next((ln.strip() for ln in reversed(lines) if ln.strip()), "")
    return text if len(text) <= 300 else text[:297] + "..."
