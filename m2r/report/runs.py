"""Run folders written by ``m2r finetune``: discovery, loading and validation (methods: :mod:`m2r.report.methods`).

What a run folder holds (``config.yaml``, ``eval.csv``, ``status.json``) is :mod:`m2r.run_folder`'s;
this module reads it strictly, with errors that name the file and line.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from m2r.choices import OBS_MODES
from m2r.config import ConfigError, read_yaml
from m2r.report.errors import ReportError
from m2r.report.eval_csv import load_eval
from m2r.report.methods import ALGOS, MODES, Method
from m2r.rl.algorithms import ALGORITHMS
from m2r.run_folder import (
    CONFIG_FILE,
    DONE,
    EVAL_FILE,
    RUNNING,
    STATES,
    STATUS_FILE,
    is_variant,
    m2curl_lambdas,
)
from m2r.settings import LAMBDA_KEYS, upgrade_keys

REQUIRED_KEYS = ("env", "algo", "mode", "obs_mode", "seed")

# Config keys that are expected to differ between the seeds of one method (not worth a note).
PER_RUN_KEYS = frozenset(
    {"seed", "out", "out_dir", "run_dir", "name", "run_name", "device", "threads", "resume", "overwrite",
     "no_progress", "progress", "verbose", "config", "tensorboard", "tensorboard_log", "log_dir", "command",
     "runs_dir", "subproc", "save_freq", "save_replay_buffer"}
)  # fmt: skip


@dataclass
class Run:
    """One run folder: its method, seed and evaluation curve."""

    path: Path
    env: str
    method: Method
    seed: int
    timesteps: np.ndarray  # int64, strictly increasing
    returns: np.ndarray  # float64, mean evaluation return at each timestep
    state: str | None  # status.json "state", None when there is no status.json
    status_timesteps: int | None = None
    total_steps: int | None = None
    config: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)  # what loading left out, and why

    @property
    def in_progress(self) -> bool:
        """Not finished: ``status.json`` missing or its state is not ``done``."""
        return self.state != DONE

    @property
    def trained_steps(self) -> int:
        """How far the run has trained: status.json's timesteps, or the last evaluation's."""
        last = int(self.timesteps[-1])
        return max(last, self.status_timesteps) if self.status_timesteps is not None else last

    @property
    def last_eval(self) -> int:
        return int(self.timesteps[-1])

    def value_at(self, t: int) -> float | None:
        """The evaluation return at the largest evaluation timesteps ``<= t`` (``None`` before the first)."""
        i = int(np.searchsorted(self.timesteps, t, side="right")) - 1
        return None if i < 0 else float(self.returns[i])


def _is_run_candidate(folder: Path) -> bool:
    """A folder that looks like an ``m2r finetune`` run (and not, say, a pretrain output with a config.yaml)."""
    if not (folder / CONFIG_FILE).is_file():
        return False
    if (folder / EVAL_FILE).exists() or (folder / STATUS_FILE).exists():
        return True
    try:
        config = yaml.safe_load((folder / CONFIG_FILE).read_text())
    except (OSError, yaml.YAMLError):
        return False
    return isinstance(config, dict) and "algo" in config


def find_run_dirs(paths: Sequence[str | os.PathLike]) -> list[Path]:
    """Run folders among ``paths``: each is a run folder or a folder searched recursively for them.

    A run folder has a ``config.yaml`` and an ``eval.csv`` or ``status.json`` beside it (or an ``algo`` key
    in its config). Duplicates (the same folder reached twice) are dropped; the order is sorted.
    """
    if not paths:
        raise ReportError("no run folders given")
    found: dict[Path, None] = {}
    for p in paths:
        path = Path(p)
        if not path.exists():
            raise ReportError(f"{path} does not exist")
        if not path.is_dir():
            raise ReportError(f"{path} is not a folder (give run folders or folders containing them)")
        if (path / CONFIG_FILE).is_file() and not _is_run_candidate(path):
            raise ReportError(
                f"{path} has a {CONFIG_FILE} but no {EVAL_FILE} or {STATUS_FILE}: not an m2r finetune run folder"
            )
        for root, dirs, files in os.walk(path):
            dirs.sort()
            folder = Path(root)
            if CONFIG_FILE in files and _is_run_candidate(folder):
                found.setdefault(folder.resolve(), None)
    if not found:
        names = ", ".join(str(p) for p in paths)
        raise ReportError(
            f"no run folders found under {names} (a run folder holds {CONFIG_FILE} and {EVAL_FILE}, "
            "as written by m2r finetune)"
        )
    return sorted(found)


def _load_config(path: Path) -> dict[str, Any]:
    file = path / CONFIG_FILE
    try:
        config = read_yaml(file, "the run config")
    except ConfigError as err:
        raise ReportError(str(err)) from None
    if not isinstance(config, dict):
        raise ReportError(f"{file} must be a YAML mapping, got {type(config).__name__}")
    config = upgrade_keys({str(k).replace("-", "_"): v for k, v in config.items()})  # older runs' key names
    missing = [k for k in REQUIRED_KEYS if config.get(k) is None]
    algo = config.get("algo")
    if isinstance(algo, str) and algo in ALGORITHMS and ALGORITHMS[algo].contrastive:
        missing += [k for k in LAMBDA_KEYS if config.get(k) is None]
    if missing:
        raise ReportError(f"{file} is missing required key(s) {', '.join(missing)}")
    for key, choices in (("algo", ALGOS), ("mode", MODES), ("obs_mode", OBS_MODES)):
        if config[key] not in choices:
            raise ReportError(f"{file}: {key}={config[key]!r} is not one of {', '.join(choices)}")
    if not isinstance(config["env"], str) or not config["env"]:
        raise ReportError(f"{file}: env must be a Gymnasium id such as m2r/EdgeFollow-v0, got {config['env']!r}")
    if isinstance(config["seed"], bool) or not isinstance(config["seed"], int):
        raise ReportError(f"{file}: seed must be an integer, got {config['seed']!r}")
    return config


def _method(config: dict[str, Any], file: Path) -> Method:
    try:
        lambdas = m2curl_lambdas(config)
    except (TypeError, ValueError):
        raise ReportError(f"{file}: {', '.join(LAMBDA_KEYS)} must be numbers") from None
    variant = config.get("variant")
    if not is_variant(variant):
        raise ReportError(f"{file}: variant must be a non-empty string, got {variant!r}")
    return Method(config["algo"], config["mode"], config["obs_mode"], lambdas, variant.strip() if variant else None)


def _load_status(path: Path) -> dict[str, Any] | None:
    file = path / STATUS_FILE
    if not file.exists():
        return None
    try:
        status = json.loads(file.read_text())
    except json.JSONDecodeError as err:
        raise ReportError(f"{file} is not valid JSON: {err}") from None
    if not isinstance(status, dict) or not isinstance(status.get("state"), str):
        states = " | ".join(f'"{s}"' for s in STATES)
        raise ReportError(f'{file} must be an object like {{"state": {states}, "timesteps": int, ...}}')
    return status


def _int_or_none(value: Any) -> int | None:
    return int(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else None


def load_run(path: str | os.PathLike) -> Run | None:
    """Load one run folder; ``None`` for a run still in progress that has no evaluation yet.

    Raises :class:`ReportError` on a missing/malformed config.yaml, eval.csv or status.json.
    """
    path = Path(path)
    config = _load_config(path)
    method = _method(config, path / CONFIG_FILE)
    status = _load_status(path)
    state = None if status is None else status["state"]
    notes: list[str] = []
    curve = load_eval(path, running=status is not None and state != DONE, live=state == RUNNING, notes=notes)
    if curve is None:
        return None
    return Run(
        path=path,
        env=config["env"],
        method=method,
        seed=config["seed"],
        timesteps=curve[0],
        returns=curve[1],
        state=state,
        status_timesteps=None if status is None else _int_or_none(status.get("timesteps")),
        total_steps=None if status is None else _int_or_none(status.get("total_steps")),
        config=config,
        notes=notes,
    )


@dataclass
class LoadedRuns:
    """Runs found under the given paths, plus those skipped (in progress with no evaluation yet)."""

    runs: list[Run]
    skipped: list[Path]

    @property
    def notes(self) -> list[str]:
        """What loading the runs left out, and why (a row being written by a running run)."""
        return [note for run in self.runs for note in run.notes]


def check_runs(runs: Iterable[Run]) -> None:
    """Raise :class:`ReportError` when runs look mixed up: two runs of the same task, method and seed."""
    seen: dict[tuple[str, Method, int], Run] = {}
    for run in runs:
        key = (run.env, run.method, run.seed)
        if key in seen:
            raise ReportError(
                f"duplicate seed: {seen[key].path} and {run.path} are both {run.method.label} on {run.env} "
                f"with seed {run.seed} (give each run folder once; different settings need different seeds "
                "or separate reports)"
            )
        seen[key] = run


def load_runs(paths: Sequence[str | os.PathLike]) -> LoadedRuns:
    """Find, load and check the run folders under ``paths``."""
    runs, skipped = [], []
    for folder in find_run_dirs(paths):
        run = load_run(folder)
        if run is None:
            skipped.append(folder)
        else:
            runs.append(run)
    if not runs:
        raise ReportError(
            f"none of the {len(skipped)} run folder(s) under {', '.join(str(p) for p in paths)} has an evaluation "
            f"yet (all in progress with an empty {EVAL_FILE})"
        )
    check_runs(runs)
    return LoadedRuns(runs, skipped)


def group_runs(runs: Iterable[Run]) -> dict[str, dict[Method, list[Run]]]:
    """``{env: {method: [runs sorted by seed]}}``, tasks sorted by id and methods in the paper's order."""
    groups: dict[str, dict[Method, list[Run]]] = {}
    for run in runs:
        groups.setdefault(run.env, {}).setdefault(run.method, []).append(run)
    return {
        env: {m: sorted(groups[env][m], key=lambda r: r.seed) for m in sorted(groups[env], key=Method.sort_key)}
        for env in sorted(groups)
    }


def config_differences(runs: Sequence[Run]) -> dict[str, list[Any]]:
    """Config keys (other than per-run ones such as seed or out) whose values differ among ``runs``."""
    keys = sorted(set().union(*(r.config for r in runs)) - PER_RUN_KEYS)
    out = {}
    for key in keys:
        values = [r.config.get(key) for r in runs]
        distinct = []
        for v in values:
            if v not in distinct:
                distinct.append(v)
        if len(distinct) > 1:
            out[key] = distinct
    return out
