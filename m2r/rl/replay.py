"""A run's replay buffer as ``replay_buffer.npz``: the buffer's arrays, never a pickle.

SB3's ``save_replay_buffer`` / ``load_replay_buffer`` pickle the whole buffer object, and loading a
pickle runs whatever code it holds; m2r saves the arrays of its (Dict)ReplayBuffer instead -- the
filled rows of ``observations``, ``next_observations``, ``actions``, ``rewards``, ``dones``,
``timeouts`` -- with ``pos``, ``full`` and the model's step count, in an ``.npz`` written through a
temporary file and a rename, and reads it with ``np.load(allow_pickle=False)`` into the buffer of the
model rebuilt from the run's config (every array checked against that buffer's dtypes and shapes).
"""

from __future__ import annotations

import os
import warnings
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from m2r.atomic import atomic_file
from m2r.checkpoint import CheckpointError
from m2r.errors import M2RWarning

FORMAT, FORMAT_VERSION = "m2r-replay-buffer", 1
FIELDS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def _arrays(buffer: Any) -> dict[str, np.ndarray]:
    """``name -> array`` of the buffer (Dict observations as ``observations.<key>``)."""
    out = {}
    for field in FIELDS:
        value = getattr(buffer, field, None)
        if isinstance(value, dict):
            out.update({f"{field}.{k}": v for k, v in value.items()})
        elif value is not None:
            out[field] = value
    return out


def save_replay_buffer(buffer: Any, path: str | os.PathLike, num_timesteps: int = -1) -> Path:
    """Write ``buffer``'s filled rows, ``pos`` and ``full`` to ``path`` (atomic: temporary file + rename);
    ``num_timesteps``: the step count of the model it belongs to (-1: not said)."""
    path = Path(path)
    rows = buffer.buffer_size if buffer.full else buffer.pos
    arrays = {name: a[:rows] for name, a in _arrays(buffer).items()}
    meta = {"format": np.array(FORMAT), "format_version": np.array(FORMAT_VERSION),
            "pos": np.array(int(buffer.pos)), "full": np.array(bool(buffer.full)),
            "num_timesteps": np.array(int(num_timesteps))}  # fmt: skip
    with atomic_file(path) as fh:  # a file object: numpy adds no suffix
        np.savez(fh, **meta, **{f"array.{k}": v for k, v in arrays.items()})
    return path


def _scalar(npz: Any, key: str, kind: type, path: Path) -> Any:
    if key not in npz.files:
        raise CheckpointError(f"{path}: no '{key}'; not a replay buffer written by m2r")
    value = npz[key]
    if value.shape != () or not isinstance(value.item(), kind) or (kind is int and isinstance(value.item(), bool)):
        raise CheckpointError(f"{path}: '{key}' is {value!r}, expected one {kind.__name__}")
    return value.item()


def load_replay_buffer(buffer: Any, path: str | os.PathLike, num_timesteps: int = -1) -> None:
    """Fill ``buffer`` (the rebuilt model's, empty) from ``path``; errors name the file and the array.

    Warns when the buffer was saved at another step count than ``num_timesteps`` (the model's).
    """
    path = Path(path)
    try:
        npz = np.load(path, allow_pickle=False)
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as err:
        raise CheckpointError(f"{path}: not a readable .npz replay buffer ({err.__class__.__name__}: {err})") from None
    if not isinstance(npz, np.lib.npyio.NpzFile):
        raise CheckpointError(f"{path}: a single array, not an m2r replay buffer (.npz of arrays)")
    with npz:
        try:
            if _scalar(npz, "format", str, path) != FORMAT:
                raise CheckpointError(f"{path}: format {npz['format'].item()!r}, expected {FORMAT!r}")
            version = _scalar(npz, "format_version", int, path)
            if version != FORMAT_VERSION:
                raise CheckpointError(f"{path}: format_version {version} is not supported (this m2r reads "
                                      f"{FORMAT_VERSION})")  # fmt: skip
            pos, full = _scalar(npz, "pos", int, path), _scalar(npz, "full", bool, path)
            saved_at = _scalar(npz, "num_timesteps", int, path)
            if not 0 <= pos < buffer.buffer_size:
                raise CheckpointError(f"{path}: pos {pos} outside a buffer of {buffer.buffer_size} rows")
            rows = buffer.buffer_size if full else pos
            targets = _arrays(buffer)
            names = {k[len("array.") :] for k in npz.files if k.startswith("array.")}
            if names != set(targets):
                raise CheckpointError(f"{path}: holds arrays {sorted(names)}, the run's buffer has "
                                      f"{sorted(targets)} (another obs mode or algorithm?)")  # fmt: skip
            for name, target in targets.items():
                value = npz[f"array.{name}"]  # object arrays raise ValueError: allow_pickle is off
                want = (rows, *target.shape[1:])
                if value.dtype != target.dtype or value.shape != want:
                    raise CheckpointError(f"{path}: {name} is {value.dtype}{list(value.shape)}, the run's buffer "
                                          f"takes {target.dtype}{list(want)} (is it this run's?)")  # fmt: skip
                target[:rows] = value
        except (ValueError, zipfile.BadZipFile, EOFError, OSError) as err:
            if isinstance(err, CheckpointError):
                raise
            raise CheckpointError(f"{path}: not a valid m2r replay buffer ({err.__class__.__name__}: {err})") from None
    buffer.pos, buffer.full = pos, full
    if saved_at >= 0 and num_timesteps >= 0 and saved_at != num_timesteps:
        warnings.warn(f"{path} was saved at step {saved_at}, the model at step {num_timesteps} (a run stopped "
                      "between the two writes of a checkpoint); resuming with both as they are", M2RWarning,
                      stacklevel=2)  # fmt: skip
