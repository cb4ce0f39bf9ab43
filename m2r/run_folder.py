"""The run folder of ``m2r finetune``: its file names, ``eval.csv`` and ``status.json``, its name.

One owner for what a run folder holds, so that training, evaluation, the report, quickstart and the
benchmarks agree on it; importable without torch or SB3 (``m2r report`` stays light)::

    <runs_dir>/<Task>__<algo>__<mode>__<obs_mode>[__<λ>][__<variant>]__s<seed>/
        config.yaml         the effective options (rerun with --config)
        eval.csv            one row per deterministic evaluation (EVAL_COLUMNS), timesteps increasing
        eval_episodes.csv   one row per episode of each evaluation (EPISODE_COLUMNS): a mean's outliers
        status.json         {"state": "running" | "done", "timesteps": int, "total_steps": int, "updated": str}
        model.zip           SB3's zip plus m2r's m2r.json (loaded as tensors only)
        replay_buffer.npz   SAC's replay buffer (arrays only)
        vecnormalize.json   observation / reward normalisation statistics
        encoder.pt          the frozen encoder of a run with cached features
        tb/                 TensorBoard events and progress.csv (SB3's training metrics, kept across resumes)
"""

from __future__ import annotations

import csv
import json
import os
import re
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from m2r.atomic import atomic_write_text
from m2r.config import CONFIG_FILE, read_yaml
from m2r.errors import InputError
from m2r.settings import LAMBDA_KEYS, M2CURLSettings

EVAL_FILE = "eval.csv"
EPISODES_FILE = "eval_episodes.csv"
FRESH_SEED = 12_345  # `m2r eval`'s seed: episodes neither training (seed) nor its evaluations (seed + 10,000) saw


def fresh_episodes_file(episodes: int) -> str:
    """The file of a run's evaluation on ``episodes`` fresh episodes (``--final-episodes``; m2r report's final)."""
    return f"eval_{int(episodes)}_episodes.csv"


STATUS_FILE = "status.json"
MODEL_FILE = "model.zip"
BUFFER_FILE = "replay_buffer.npz"
OLD_BUFFER_FILE = "replay_buffer.pkl"  # SB3's pickle, written by m2r before replay_buffer.npz; never loaded
NORMALIZE_FILE = "vecnormalize.json"
RESUME_FILE = "resume_state.npz"  # generators, current observation, env episodes: m2r.rl.resume_state
ENCODER_FILE = "encoder.pt"
TB_DIR = "tb"
# Any of these marks a folder as a run (a resume or --overwrite may touch it; other folders are refused).
RUN_FILES = (CONFIG_FILE, MODEL_FILE, EVAL_FILE, STATUS_FILE)

RESULT_COLUMNS = ("mean_return", "std_return", "mean_length", "success_rate", "score")  # what evaluate() measures
# wall_clock: seconds since the run started (evaluations included, summed over resumes) at each evaluation
EVAL_COLUMNS = ("timesteps", *RESULT_COLUMNS, "wall_clock")
# The columns of every eval.csv m2r has written (score and wall_clock came later): what a reader needs.
REQUIRED_EVAL_COLUMNS = ("timesteps", "mean_return", "std_return", "mean_length", "success_rate")
# eval_episodes.csv: an evaluation's episodes (numbered from 0) with their return, length and success (0 or 1)
EPISODE_COLUMNS = ("timesteps", "episode", "return", "length", "success")

RUNNING, DONE = "running", "done"
STATES = (RUNNING, DONE)  # status.json "state"
MISSING = "missing"  # run_state of a folder without status.json


def is_variant(value: Any) -> bool:
    """Whether ``value`` can be a run's ``variant`` (``--variant``): ``None`` or a non-blank text."""
    return value is None or (isinstance(value, str) and bool(value.strip()))


def m2curl_lambdas(cfg: Mapping[str, Any]) -> tuple[float, float, float, float] | None:
    """A config's λ weights ``(vv, tt, vt, tv)`` when it trains jointly with the contrastive loss and they are
    not the paper's uniform ones (``None`` otherwise); ValueError / TypeError on a non-number."""
    if cfg.get("mode") != "joint":  # joint mode ⇔ a contrastive algorithm (m2r.rl.build refuses any other pairing)
        return None
    values = tuple(float(cfg.get(key, 1.0)) for key in LAMBDA_KEYS)
    return None if values == tuple(M2CURLSettings().lambdas.values()) else values  # type: ignore[return-value]


def lambda_text(lambdas: Sequence[float]) -> str:
    """``intra-only``, ``inter-only`` (their two terms at 1), or the weights ``λ=(vv,tt,vt,tv)``."""
    vv, tt, vt, tv = lambdas
    tuple_text = "λ=(" + ",".join(f"{x:g}" for x in lambdas) + ")"
    nonzero = [x for x in lambdas if x != 0]
    if vt == tv == 0 and vv != 0 and tt != 0:
        return "intra-only" if nonzero == [1.0, 1.0] else f"intra-only {tuple_text}"
    if vv == tt == 0 and vt != 0 and tv != 0:
        return "inter-only" if nonzero == [1.0, 1.0] else f"inter-only {tuple_text}"
    return tuple_text


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9.+-]+", "-", text.strip().replace("λ", "lambda")).strip("-")


def default_run_dir(cfg: Mapping[str, Any]) -> Path:
    """``<runs_dir>/<Task>__<algo>__<mode>__<obs_mode>[__<λ>][__<variant>]__s<seed>`` (what ``m2r report``
    groups by); ``<λ>`` (``intra-only``, ``lambda-1-0.5-1-1``) names M2CURL's non-uniform weights unless the
    variant says them already, so that an ablation does not land in the full method's folder."""
    task = cfg["env"].replace("/", "-").replace(":", "-")
    parts = [task, cfg["algo"], cfg["mode"], cfg["obs_mode"]]
    variant = (cfg.get("variant") or "").strip()
    lambdas = m2curl_lambdas(cfg)
    if lambdas is not None and lambda_text(lambdas) not in variant:
        parts.append(_slug(lambda_text(lambdas)))
    if variant:
        parts.append(_slug(variant))
    return Path(cfg["runs_dir"]) / ("__".join(parts) + f"__s{cfg['seed']}")


def read_config(run_dir: str | os.PathLike) -> dict[str, Any]:
    """The effective config a run folder saved (``config.yaml``); FileNotFoundError when it has none."""
    path = Path(run_dir) / CONFIG_FILE
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file; expected an m2r finetune run folder")
    return read_yaml(path, "the run config")


def read_eval_csv(path: str | os.PathLike, drop_torn_last: bool = False) -> list[dict[str, float]]:
    """The rows of an ``eval.csv`` (or ``eval_episodes.csv``) as floats (``[]`` when there is none).

    A row without a number for each column of the header is an :class:`~m2r.errors.InputError` naming the
    file and line; ``drop_torn_last`` leaves out a torn last row instead (a write cut short), with a warning.
    (The report validates eval.csv more strictly.)
    """
    import warnings

    from m2r.errors import InputError, M2RWarning

    path = Path(path)
    if not path.exists():
        return []
    lines = path.read_text().splitlines()
    header = next(csv.reader(lines[:1]), [])
    rows = []
    for lineno, line in enumerate(lines[1:], start=2):
        cells = next(csv.reader([line]), [])
        if not any(c.strip() for c in cells):
            continue
        try:
            if len(cells) != len(header):
                raise ValueError(f"{len(cells)} of the header's {len(header)} columns")
            rows.append({k: float(v) for k, v in zip(header, cells)})
        except ValueError as err:
            problem = " ".join(str(err).split())
            if drop_torn_last and lineno == len(lines):
                note = "a resume redoes the evaluations after its last checkpoint"
                warnings.warn(f"{path} line {lineno}: left out its torn last row {line.strip()!r} ({problem}); {note}",
                              M2RWarning, stacklevel=2)  # fmt: skip
                continue
            expected = f"expected numbers for all {len(header)} columns ({','.join(header)})"
            got = f"got {line.strip()!r}: {problem} (a torn row?)"
            raise InputError(f"{path} line {lineno}: {expected}, {got}") from None
    return rows


def write_eval_csv(
    path: str | os.PathLike, rows: Sequence[Mapping[str, float]], columns: Sequence[str] = EVAL_COLUMNS
) -> None:
    """Write ``rows`` with the ``columns`` header (atomically; a missing value is ``nan``): :data:`EVAL_COLUMNS`
    for eval.csv, :data:`EPISODE_COLUMNS` for eval_episodes.csv."""
    lines = [",".join(columns)] + [",".join(repr(float(r.get(c, "nan"))) for c in columns) for r in rows]
    atomic_write_text(Path(path), "\n".join(lines) + "\n")


def drop_evaluations_after(run_dir: str | os.PathLike, timesteps: int) -> None:
    """Remove the rows of ``eval.csv`` and ``eval_episodes.csv`` made after ``timesteps`` (a resumed run
    redoes the evaluations made after its last checkpoint)."""
    for name, columns in ((EVAL_FILE, EVAL_COLUMNS), (EPISODES_FILE, EPISODE_COLUMNS)):
        path = Path(run_dir) / name
        if path.exists():
            rows = read_eval_csv(path, drop_torn_last=True)
            write_eval_csv(path, [r for r in rows if r["timesteps"] <= timesteps], columns)


def write_status(run_dir: str | os.PathLike, state: str, timesteps: int, total_steps: int) -> None:
    """Write ``status.json`` (atomically): ``state`` is one of :data:`STATES`."""
    if state not in STATES:
        raise ValueError(f"run state {state!r}: expected one of {STATES}")
    atomic_write_text(
        Path(run_dir) / STATUS_FILE,
        json.dumps({"state": state, "timesteps": int(timesteps), "total_steps": int(total_steps),
                    "updated": time.strftime("%Y-%m-%dT%H:%M:%S")}) + "\n",
    )  # fmt: skip


def run_state(run_dir: str | os.PathLike) -> str:
    """``status.json``'s state (``running`` or ``done``), :data:`MISSING` when the run has none yet."""
    path = Path(run_dir) / STATUS_FILE
    return json.loads(path.read_text())["state"] if path.exists() else MISSING


LOCK_FILE = ".m2r.lock"  # held (flock) by the process training in a run folder; its pid and command inside


class FolderInUse(InputError):
    """A run folder another process trains in (what the failed command found there is not its to remove)."""


class RunLock:
    """An exclusive ``flock`` on ``<folder>/.m2r.lock`` while a process trains in the folder (``m2r finetune``,
    ``m2r pretrain``): a second process that would write the same run is refused. The kernel releases the lock
    when its process ends, however it ends, so a lock file left by a dead process blocks nothing."""

    def __init__(self, folder: str | os.PathLike) -> None:
        self.folder = Path(folder)
        self.path = self.folder / LOCK_FILE
        self._fd: int | None = None

    def holder(self) -> str:
        """What the lock file says of the process holding it (``pid 123: m2r finetune ...``)."""
        try:
            return " ".join(self.path.read_text().split()) or "unknown"
        except OSError:
            return "unknown"

    def acquire(self) -> RunLock:
        """Take the lock, or raise :class:`~m2r.errors.InputError` naming the process that holds it."""
        import fcntl
        import shlex
        import sys

        if self._fd is not None:
            return self
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            raise FolderInUse(
                f"{self.folder} is in use by another process ({self.holder()}): two processes would both write the "
                "run; wait for it to end, or stop it first"
            ) from None
        cli = Path(sys.argv[0]).name in ("m2r", "__main__.py")  # the m2r command, or python -m m2r
        command = shlex.join(["m2r", *sys.argv[1:]] if cli else sys.argv)
        os.ftruncate(fd, 0)
        os.write(fd, f"pid {os.getpid()}: {command}\n".encode())
        self._fd = fd
        return self

    def release(self) -> None:
        """Remove the lock file and let the lock go (idempotent)."""
        if self._fd is None:
            return
        try:
            if self.path.exists() and os.path.samestat(os.stat(self.path), os.fstat(self._fd)):
                self.path.unlink()
        except OSError:
            pass
        os.close(self._fd)
        self._fd = None

    def __enter__(self) -> RunLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()


def folder_entries(folder: str | os.PathLike) -> list[Path]:
    """What a folder holds, but its lock file (a run folder that holds only one is empty)."""
    return sorted(p for p in Path(folder).iterdir() if p.name != LOCK_FILE)


def clear_folder(folder: str | os.PathLike, keep: Sequence[str] = ()) -> None:
    """Remove what ``folder`` holds but the names in ``keep`` and its lock file (which its holder keeps)."""
    import shutil

    for p in folder_entries(folder):
        if p.name in keep:
            continue
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p)
        else:
            p.unlink()
