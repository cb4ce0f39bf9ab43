"""The m2r rollout format: names, versions, space (de)serialisation and validation.

Layout (one file per collection shard; see DESIGN "Dataset")::

    /                     attrs: format, format_version, env_id, env_kwargs, observation_space,
                          action_space, env_observation_keys, state_names, m2r_version, collector
    /episode_<i>/         attrs: index, seed, length, return, terminated, truncated, complete (last)
        observations/<k>  N+1 rows; images uint8 HWC, one frame per chunk, compressed
        actions           N rows; rewards N float32; terminations, truncations N bool

JSON-valued attrs are UTF-8 strings. ``observation_space`` describes what is *stored* (the env's
keys plus ``state``, always present); ``env_observation_keys`` lists the env's own keys.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces

from m2r.choices import COMPRESSIONS, DEFAULT_COMPRESSION  # noqa: F401  (part of the format)

FORMAT = "m2r-rollouts"
FORMAT_VERSION = 1
SUPPORTED_VERSIONS = (1,)

ROOT_ATTRS = (
    "format",
    "format_version",
    "env_id",
    "env_kwargs",
    "observation_space",
    "action_space",
    "env_observation_keys",
    "m2r_version",
    "collector",
)
EPISODE_PREFIX = "episode_"
EPISODE_RE = re.compile(r"^episode_(\d+)$")
STEP_KEYS = ("actions", "rewards", "terminations", "truncations")
STATE_KEY = "state"

# HDF5 file-format bounds for writing: 1.10's chunk indexes and compact groups cost ~5 KB less
# per episode than the 1.8 defaults, and every HDF5 >= 1.10 (h5py >= 2.10) reads them.
LIBVER = ("v110", "v110")

# --compression choices (lossless; images only). gzip is readable by every HDF5 tool; lzf by
# h5py (it ships the filter) but not by h5dump & co. gzip-1 (ISA-L's deflate, see .chunks) writes
# as fast as lzf with ~18% smaller files, and ~2x faster than gzip-4 for ~13% larger files
# (64x64 visuotactile, docs/benchmarks.md).


class DatasetError(ValueError):
    """A dataset that cannot be read or written as asked; the message names the file and the key."""


class CollectError(RuntimeError):
    """Collection cannot start or a worker failed."""


def fail(path: str | Path, key: str | None, problem: str, expected: Any = None, actual: Any = None) -> DatasetError:
    """A :class:`DatasetError` with a uniform message: ``file [key]: problem (expected .., got ..)``."""
    where = f"{path}" + (f" [{key}]" if key else "")
    detail = ""
    if expected is not None or actual is not None:
        detail = f" (expected {expected}, got {actual})"
    return DatasetError(f"{where}: {problem}{detail}")


def episode_name(index: int) -> str:
    return f"{EPISODE_PREFIX}{index}"


def is_image(shape: tuple[int, ...], dtype: Any) -> bool:
    """Images are stored per frame as uint8 ``(H, W, C)``; everything else is low-dimensional."""
    return len(shape) == 3 and np.dtype(dtype) == np.uint8


def deflate_level(choice: str) -> int | None:
    """The deflate level of a ``gzip-N`` compression choice, else ``None``."""
    return int(choice.split("-")[1]) if choice.startswith("gzip-") else None


def compression_kwargs(choice: str) -> dict[str, Any]:
    """h5py ``create_dataset`` keywords for one of :data:`COMPRESSIONS`."""
    if choice not in COMPRESSIONS:
        raise ValueError(f"compression {choice!r} is not one of {', '.join(COMPRESSIONS)}")
    if choice == "none":
        return {}
    if choice == "lzf":
        return {"compression": "lzf"}
    return {"compression": "gzip", "compression_opts": deflate_level(choice)}


# ---------------------------------------------------------------------------------------------
# Spaces <-> JSON (Box, Discrete, MultiDiscrete, MultiBinary, Dict)


def _num(x: float) -> float | str:
    x = float(x)
    return x if math.isfinite(x) else str(x)  # "inf", "-inf", "nan": JSON has no infinities


def _bound(a: np.ndarray) -> Any:
    a = np.asarray(a)
    if a.size and np.all(a == a.flat[0]):
        return _num(a.flat[0])
    return [_num(v) for v in a.ravel()]


def _unbound(v: Any, shape: tuple[int, ...], dtype: np.dtype) -> np.ndarray:
    flat = np.array([float(x) for x in (v if isinstance(v, list) else [v])], dtype=np.float64)
    a = np.full(shape, flat[0]) if flat.size == 1 else flat.reshape(shape)
    return a.astype(dtype) if np.issubdtype(dtype, np.floating) else a


def space_to_json(space: spaces.Space) -> dict[str, Any]:
    """A JSON-able description of a (flat or nested) Gymnasium space."""
    if isinstance(space, spaces.Dict):
        return {"type": "Dict", "spaces": {k: space_to_json(s) for k, s in space.spaces.items()}}
    if isinstance(space, spaces.Box):
        return {
            "type": "Box",
            "shape": list(space.shape),
            "dtype": str(space.dtype),
            "low": _bound(space.low),
            "high": _bound(space.high),
        }
    if isinstance(space, spaces.Discrete):
        return {"type": "Discrete", "n": int(space.n), "start": int(space.start)}
    if isinstance(space, spaces.MultiDiscrete):
        return {"type": "MultiDiscrete", "nvec": np.asarray(space.nvec).tolist(), "dtype": str(space.dtype)}
    if isinstance(space, spaces.MultiBinary):
        return {"type": "MultiBinary", "n": np.asarray(space.n).tolist()}
    raise TypeError(f"cannot store a {type(space).__name__} space (Box, Discrete, MultiDiscrete, MultiBinary, Dict)")


def space_from_json(d: Mapping[str, Any]) -> spaces.Space:
    """Inverse of :func:`space_to_json`."""
    kind = d["type"]
    if kind == "Dict":
        return spaces.Dict({k: space_from_json(v) for k, v in d["spaces"].items()})
    if kind == "Box":
        shape, dtype = tuple(d["shape"]), np.dtype(d["dtype"])
        return spaces.Box(_unbound(d["low"], shape, dtype), _unbound(d["high"], shape, dtype), shape, dtype)
    if kind == "Discrete":
        return spaces.Discrete(d["n"], start=d.get("start", 0))
    if kind == "MultiDiscrete":
        return spaces.MultiDiscrete(d["nvec"], dtype=d.get("dtype", "int64"))
    if kind == "MultiBinary":
        return spaces.MultiBinary(d["n"])
    raise ValueError(f"unknown space type {kind!r}")


def dumps(value: Any) -> str:
    """Canonical JSON for attrs (sorted keys), so equal values compare equal as strings."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def spaces_equal(a: spaces.Space, b: spaces.Space) -> bool:
    return dumps(space_to_json(a)) == dumps(space_to_json(b))


def stored_dtype(space: spaces.Space) -> np.dtype:
    return np.dtype(space.dtype)
