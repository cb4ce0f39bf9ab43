"""Reading back every stored value of a dataset (``m2r info`` does, unless ``--no-verify``): every image frame
decodes, and the state, actions and rewards are finite."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import h5py
import numpy as np

from m2r.data.format import STATE_KEY, STEP_KEYS, DatasetError, is_image
from m2r.data.reader import DatasetInfo, open_h5


def _check_finite(path: Path, key: str, values: np.ndarray, names: Sequence[str] | None) -> None:
    bad = np.argwhere(~np.isfinite(values.reshape(len(values), -1)))
    if len(bad):
        t, i = (int(x) for x in bad[0])
        field = names[i] if names is not None and i < len(names) and key.endswith(STATE_KEY) else f"value {i}"
        raise DatasetError(
            f"{path} [{key} frame {t}]: {field} is {values.reshape(len(values), -1)[t, i]}; expected finite numbers "
            f"({len(bad)} non-finite value(s) in it: a damaged or edited file?)"
        )


def _check_episode_data(path: Path, g: h5py.Group, keys: Sequence[str], file_map: np.ndarray,
                        names: Sequence[str] | None) -> None:  # fmt: skip
    from m2r.data.chunks import damaged, frame_reader

    for key in keys:
        ds, where = g[key], f"{g.name.lstrip('/')}/{key}"
        if key.startswith("observations/") and is_image(ds.shape[1:], ds.dtype):
            read = frame_reader(ds, file_map)
            for t in range(ds.shape[0]):
                read(t)
            continue
        try:
            values = ds[()]
        except OSError as err:
            raise damaged(path, where, None, err) from None
        if np.issubdtype(values.dtype, np.floating):
            _check_finite(path, where, values, names)


def check_data(info: DatasetInfo) -> int:
    """Read back every stored value of every complete episode: every image frame decodes to a frame, and the
    state, actions and rewards are finite. Raises a :class:`DatasetError` naming the file, key and frame of the
    first damaged one; returns the number of frames read."""
    from m2r.data.chunks import map_file

    keys = [f"observations/{k}" for k in info.observation_space.spaces] + list(STEP_KEYS)
    for shard in info.shards:
        file_map = map_file(shard.path)
        with open_h5(shard.path, rdcc_nbytes=0) as f:
            for e in shard.episodes:
                _check_episode_data(shard.path, f[e.name], keys, file_map, info.state_names)
    return info.num_frames
