"""A run's folder before training: new, started over (``--overwrite``) or resumed (``--resume``), never silently
reused or overwritten, and locked while it trains (:class:`m2r.run_folder.RunLock`)."""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path
from typing import Any

from m2r.config import read_yaml
from m2r.errors import M2RWarning
from m2r.rl.build import FinetuneError
from m2r.rl.settings import FinetuneSettings
from m2r.run_folder import (
    CONFIG_FILE,
    MODEL_FILE,
    RUN_FILES,
    RunLock,
    clear_folder,
    default_run_dir,
    folder_entries,
    read_config,
)

# Options that locate a run or say how this command treats it: a resume may see them differ.
RESUME_FREE = ("steps", "resume", "overwrite", "out", "runs_dir")


def _where(run_dir: Path, s: FinetuneSettings) -> str:
    """``run_dir`` absolute, saying when a relative one was taken from the current folder."""
    given = s.out or s.runs_dir or ""
    note = "" if Path(given).is_absolute() else f" (relative: taken from the current folder {Path.cwd()})"
    return f"{run_dir.absolute()}{note}"


def _resumed_config(cfg: FinetuneSettings, prev: FinetuneSettings, run_dir: Path, given: set[str]) -> FinetuneSettings:
    """The run's saved settings with the new step count; warns about the options a resume ignores (of
    those in ``given``, the ones the user set). A ``steps`` in ``given`` is the new target, even below
    the saved one; without one the run keeps its own."""
    new, old = cfg.config(), prev.config()
    keys = sorted(set(given) & set(new))
    ignored = [f"--{k.replace('_', '-')} {new[k]!r} (the run has {old[k]!r})" for k in keys
               if k not in RESUME_FREE and new[k] != old[k]]  # fmt: skip
    # a run already past a lowered target stops at once; one not given keeps the run's own, not the default
    steps = int(cfg.steps if "steps" in given else prev.steps)
    if ignored:
        warnings.warn(f"--resume continues {run_dir} with its saved config; ignored: {'; '.join(ignored)}",
                      M2RWarning, stacklevel=3)  # fmt: skip
    return dataclasses.replace(prev, steps=steps, resume=True)


def with_saved_options(values: dict[str, Any], given: set[str]) -> dict[str, Any]:
    """On ``--resume --out RUN``, the options the user did not set (``--env`` and ``--algo`` too) from
    the run's ``config.yaml``, so that the run is checked as what it is; other values unchanged."""
    if not (values.get("resume") and values.get("out")):
        return values
    try:
        prev = read_config(values["out"])
    except FileNotFoundError:  # nothing to resume: prepare_run_dir says so
        return values
    if not isinstance(prev, dict):  # not a run's config: prepare_run_dir says so
        return values
    return {**values, **{k: v for k, v in prev.items() if k not in given}}


def _saved_run_config(saved: Path) -> FinetuneSettings:
    prev = read_yaml(saved, "the run config")
    if not isinstance(prev, dict) or "steps" not in prev:
        raise FinetuneError(f"--resume: {saved} is not the config of an m2r finetune run")
    return FinetuneSettings.from_config(prev)  # an older run's keys as today's, defaults for newer options


def prepare_run_dir(cfg: FinetuneSettings, given: set[str]) -> tuple[Path, FinetuneSettings, bool, RunLock]:
    """(run dir, effective settings, resuming?, the folder's lock, held) — never silently reuses or overwrites a
    run folder, nor one another process trains in. A ``--resume`` of a run killed before its first checkpoint
    (a config.yaml, no model.zip) starts it again from step 0 with its config."""
    run_dir = Path(cfg.out) if cfg.out else default_run_dir(cfg.config())
    saved = run_dir / CONFIG_FILE
    if cfg.resume:
        if cfg.overwrite:
            raise FinetuneError("--resume and --overwrite exclude each other")
        if not saved.is_file():
            raise FinetuneError(f"--resume: nothing to resume at {_where(run_dir, cfg)}: no {MODEL_FILE} and "
                                f"{CONFIG_FILE} there; start it without --resume")  # fmt: skip
        prev = _saved_run_config(saved)
        lock = RunLock(run_dir).acquire()
        resumed = _resumed_config(cfg, prev, run_dir, given)
        if (run_dir / MODEL_FILE).exists():
            return run_dir, resumed, True, lock
        warnings.warn(f"--resume: {run_dir} has saved no checkpoint yet (it stopped before its first one): "
                      f"starting it again from step 0 with its {CONFIG_FILE}", M2RWarning, stacklevel=3)  # fmt: skip
        clear_folder(run_dir, keep=(CONFIG_FILE,))
        return run_dir, dataclasses.replace(resumed, resume=False), False, lock
    if run_dir.exists() and not run_dir.is_dir():
        raise FinetuneError(f"--out {run_dir} is a file; expected a run folder")
    lock = None
    if run_dir.exists() and folder_entries(run_dir):
        if not any((run_dir / name).exists() for name in RUN_FILES):
            names = ", ".join(p.name for p in folder_entries(run_dir)[:5])
            raise FinetuneError(f"{run_dir} holds files that are not an m2r finetune run ({names}); refusing to "
                                "use or replace it: give a new or empty folder")  # fmt: skip
        if not cfg.overwrite:
            if not (run_dir / MODEL_FILE).exists() and saved.is_file():
                raise FinetuneError(f"{run_dir} holds a run that saved no checkpoint yet; pass --resume to start it "
                                    "again from step 0 with its config.yaml, or --overwrite to start over with these "
                                    "options")  # fmt: skip
            raise FinetuneError(
                f"{run_dir} already holds a run; pass --resume to continue it or --overwrite to start over"
            )
        lock = RunLock(run_dir).acquire()  # not while another process trains in it
        clear_folder(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    return run_dir, cfg, False, lock or RunLock(run_dir).acquire()
