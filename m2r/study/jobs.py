"""A study's jobs: what each one runs, its identity and folder, and what its folder holds (its state).

A job is one stage command (``m2r collect``, ``m2r pretrain``, ``m2r finetune`` or ``m2r probe``) with every option
resolved. Its identity is those options less the ones that only say how it runs (threads, progress
bars, its own folder); its folder, under the study's output folder, is ``<slot>-<digest>``: the slot is a
readable name from the study file (``datasets/edge``, ``runs/edge/EdgeFollow-v0__sac__frozen__...``) and
the digest a short hash of the identity. Its state is what that folder holds, read the way the stage
writes it (:mod:`m2r.run_folder` for runs); light to import (no torch).
"""

from __future__ import annotations

import contextlib
import csv
import fcntl
import hashlib
import json
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from m2r.config import CONFIG_FILE

STAGES = ("collect", "pretrain", "finetune", "probe")
# the option that sizes a job (a probe is one piece of work)
BUDGET = {"collect": "episodes", "pretrain": "max_steps", "finetune": "steps", "probe": None}
UNITS = {"collect": "episodes", "pretrain": "steps", "finetune": "env steps", "probe": "probes"}
# Options that say how a job runs, not what it computes: left out of its identity (and of its digest).
EXECUTION = {
    "collect": frozenset({"out", "resume", "overwrite", "no_progress", "workers"}),
    "pretrain": frozenset({"out", "resume", "overwrite", "threads", "progress_bar"}),
    "finetune": frozenset({"out", "runs_dir", "resume", "overwrite", "threads", "device", "subproc"}),
    "probe": frozenset({"out", "threads", "device", "trust_pickle"}),
}
# Options a stage may save changed (pretrain shrinks val_batch_size to the held-out frames): not compared.
ADJUSTED = {"collect": frozenset(), "pretrain": frozenset({"val_batch_size"}), "finetune": frozenset(),
            "probe": frozenset()}  # fmt: skip
DIGEST_CHARS = 8
_FOLDER = re.compile(rf"^(?P<slot>.+)-(?P<digest>[0-9a-f]{{{DIGEST_CHARS}}})$")

DONE, PARTIAL, MISSING, CONFLICT = "done", "partial", "missing", "conflict"
JOBS_DIR, LOGS_DIR = "jobs", "logs"  # under the study folder: each job's options file, and its output


def digest(stage: str, identity: Mapping[str, Any], defaults: Mapping[str, Any]) -> str:
    """Short hash of a job's identity: its stage and the options that differ from the stage's defaults (an
    option added to m2r later, at its default, leaves the digests of existing studies as they were)."""
    given = {k: v for k, v in sorted(identity.items()) if k not in defaults or v != defaults[k]}
    text = json.dumps({"stage": stage, "options": given}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:DIGEST_CHARS]


@dataclass(frozen=True)
class Needed:
    """A job of another study that a job needs done first (a dataset playing another study's run's policy)."""

    file: Path  # that study's file
    root: Path  # its folder
    job: Job


@dataclass(eq=False)
class Job:
    """One stage command of a study, with all its options; paths in them are relative to the study folder."""

    stage: str
    slot: str  # readable place in the study folder: datasets/<name>, encoders/<name>, runs/<grid>/<run name>
    digest: str
    options: dict[str, Any]  # every option of the stage but out, resume and overwrite
    deps: tuple[str, ...] = ()  # folders of the jobs this one needs (a dataset, an encoder)
    group: str = ""  # the dataset's, encoder's or run grid's name in the study file
    where: str = ""  # where the study file declares it, for messages
    cpus: int = 1  # CPUs it keeps busy (Ray reserves them)
    also: tuple[str, ...] = ()  # other probe grids that name the same probe (it runs once, in its first grid)
    needed: tuple[Needed, ...] = ()  # jobs of other studies it needs done (not run by this study)

    @property
    def groups(self) -> tuple[str, ...]:
        return (self.group, *self.also)

    @property
    def folder(self) -> str:
        return f"{self.slot}-{self.digest}"

    @property
    def total(self) -> int:
        key = BUDGET[self.stage]
        return 1 if key is None else int(self.options[key])

    @property
    def unit(self) -> str:
        return UNITS[self.stage]

    @property
    def options_file(self) -> str:
        return f"{JOBS_DIR}/{self.folder}.yaml"

    @property
    def log_file(self) -> str:
        return f"{LOGS_DIR}/{self.folder}.log"

    @property
    def timing_file(self) -> str:
        return f"{JOBS_DIR}/{self.folder}.timing.json"

    def identity(self) -> dict[str, Any]:
        """The options that make the job what it is (all but :data:`EXECUTION`'s)."""
        return {k: v for k, v in self.options.items() if k not in EXECUTION[self.stage]}

    def argv(self, flags: tuple[str, ...] = ()) -> list[str]:
        """The ``m2r`` command line that runs it from the study folder (``flags``: ``--resume``, ``--overwrite``)."""
        return [self.stage, "--config", self.options_file, "--out", self.folder, *flags]


@dataclass
class State:
    """What a job's folder holds: ``done``, ``partial``, ``missing`` or ``conflict`` (another job's settings),
    its progress, and the flags that continue it."""

    state: str
    done: int
    total: int
    flags: tuple[str, ...] = ()
    detail: str = ""
    running: bool = False  # a process holds its log locked: it is being run now

    @property
    def label(self) -> str:
        return "running" if self.running and self.state != DONE else self.state


def job_state(job: Job, root: Path) -> State:
    """The state of ``job`` in the study folder ``root`` (nothing is written)."""
    folder = root / job.folder
    if not folder.exists():
        others = _other_folders(job, root)
        if others:
            saved = _saved_config(job.stage, others[0])
            changes = differences(job, saved) if saved is not None else ["its config.yaml is missing"]
            return State(CONFLICT, 0, job.total, detail=_conflict(job, others[0], root, changes))
        return State(MISSING, 0, job.total)
    if not folder.is_dir():
        return State(CONFLICT, 0, job.total, detail=f"{job.folder} is a file, not a job folder")
    saved = _saved_config(job.stage, folder)
    if saved is not None:
        changes = differences(job, saved)
        if changes:
            return State(CONFLICT, 0, job.total, detail=_conflict(job, folder, root, changes))
    return _STAGE_STATE[job.stage](job, folder, saved is not None)


def is_running(job: Job, root: Path) -> bool:
    """Whether a process holds the job's log locked (what :func:`m2r.study.execute.execute` does while it runs)."""
    path = root / job.log_file
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(fd)
    return False


def differences(job: Job, saved: Mapping[str, Any]) -> list[str]:
    """``option: saved → wanted`` for each option of the job's identity that its folder's config.yaml holds
    otherwise (an option the job leaves unset, which the stage fills in, matches anything)."""
    out = []
    for key, wanted in job.identity().items():
        if wanted is None or key in ADJUSTED[job.stage]:
            continue
        held = saved.get(key)
        if held != wanted:
            out.append(f"{key}: {_show(held)} → {_show(wanted)}")
    return out


def _show(value: Any) -> str:
    return "unset" if value is None else json.dumps(value) if isinstance(value, (dict, list)) else str(value)


def _conflict(job: Job, folder: Path, root: Path, changes: list[str]) -> str:
    shown = "; ".join(changes[:4]) + (f"; and {len(changes) - 4} more" if len(changes) > 4 else "")
    where = folder.relative_to(root)
    return (
        f"{job.where}: {where} holds another job's settings ({shown}); nothing was changed: remove that "
        "folder to redo the job with the study's settings, or run the study into another --out"
    )


def _other_folders(job: Job, root: Path) -> list[Path]:
    """Folders of the job's slot with another digest (the same job under settings the study had before)."""
    parent, name = (root / job.slot).parent, Path(job.slot).name
    if not parent.is_dir():
        return []
    found = []
    for path in sorted(parent.glob(f"{name}-*")):
        m = _FOLDER.match(path.name)
        if m and m.group("slot") == name and m.group("digest") != job.digest:
            found.append(path)
    return found


def _saved_config(stage: str, folder: Path) -> dict[str, Any] | None:
    """The options a stage saved in its folder (completed with today's defaults), ``None`` when it has none."""
    path = folder / CONFIG_FILE
    if not path.is_file():
        return None
    try:
        saved = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError):
        return {}
    if not isinstance(saved, dict):
        return {}
    try:
        if stage == "finetune":
            from m2r.rl.settings import complete_config

            return complete_config(saved)
        if stage == "pretrain":
            from m2r.pretrain.settings import PretrainSettings

            return PretrainSettings.from_config(saved).config()
        if stage == "probe":
            from m2r.probe_settings import ProbeSettings

            return ProbeSettings.from_config(saved).config()
    except (ValueError, TypeError):  # not this stage's config: every option then differs
        return {}
    return saved  # m2r collect saves the options it was given, less the unset ones


def _collect_state(job: Job, folder: Path, configured: bool) -> State:
    from m2r.data.journal import journal_path, writer_pid
    from m2r.data.reader import scan_shard

    shards = sorted(folder.glob("shard-*.h5"))
    episodes: set[int] = set()
    settled = True
    for shard in shards:
        if journal_path(shard).exists():  # being written (counted as it is), or left mid-write by a killed
            settled = False  # collector: not opened here, since opening repairs it (m2r collect --resume does)
            if writer_pid(shard) is None:
                continue
        try:
            episodes.update(e.index for e in scan_shard(shard, validate=False).episodes)
        except Exception:  # a shard being created
            settled = False
    done = len(episodes)
    if configured and settled and done >= job.total:
        return State(DONE, done, job.total)
    flags = ("--resume",) if configured or shards else ()
    return State(PARTIAL, done, job.total, flags)


def _pretrain_state(job: Job, folder: Path, configured: bool) -> State:
    if (folder / "encoder.pt").is_file() and (folder / "summary.json").is_file():
        return State(DONE, job.total, job.total)
    if (folder / "checkpoints" / "last.ckpt").is_file():
        return State(PARTIAL, _pretrain_step(folder), job.total, ("--resume",))
    # stopped before its first checkpoint: nothing to keep (an empty folder needs no flag)
    return State(PARTIAL, 0, job.total, ("--overwrite",) if any(folder.iterdir()) else ())


def _pretrain_step(folder: Path) -> int:
    """The last training step Lightning's CSV log has recorded (0 when none)."""
    step = 0
    for path in folder.glob("csv/version_*/metrics.csv"):
        try:
            with path.open() as fh:
                for row in csv.DictReader(fh):
                    if row.get("step", "").strip():
                        step = max(step, int(float(row["step"])) + 1)
        except (OSError, ValueError):
            continue
    return step


def _finetune_state(job: Job, folder: Path, configured: bool) -> State:
    from m2r.run_folder import DONE as RUN_DONE
    from m2r.run_folder import MODEL_FILE, RUN_FILES, STATUS_FILE

    status: Any = {}
    with contextlib.suppress(OSError, ValueError):
        status = json.loads((folder / STATUS_FILE).read_text())
    status = status if isinstance(status, dict) else {}
    done = int(status.get("timesteps", 0))
    if status.get("state") == RUN_DONE:
        return State(DONE, done, job.total)
    if configured and (folder / MODEL_FILE).is_file():
        return State(PARTIAL, done, job.total, ("--resume",))
    # no checkpoint yet: m2r finetune --overwrite starts it again (an empty folder needs no flag)
    held = any((folder / name).exists() for name in RUN_FILES)
    return State(PARTIAL, 0, job.total, ("--overwrite",) if held else ())


def _probe_state(job: Job, folder: Path, configured: bool) -> State:
    from m2r.probe_settings import PROBE_FILE

    done = configured and (folder / PROBE_FILE).is_file()  # m2r probe writes its result last
    return State(DONE, 1, 1) if done else State(PARTIAL, 0, 1)  # a probe redone writes over what it left


_STAGE_STATE = {"collect": _collect_state, "pretrain": _pretrain_state, "finetune": _finetune_state,
                "probe": _probe_state}  # fmt: skip
