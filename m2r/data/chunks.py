"""Image frames as HDF5 chunks, deflated and inflated by m2r rather than by HDF5's filter pipeline.

Every image key is stored one frame per chunk (DESIGN: Dataset) with HDF5's standard deflate
filter declared, so every HDF5 tool reads the files. m2r does the (de)compression itself and moves
whole chunks with ``write_direct_chunk`` / ``read_direct_chunk``:

- writing ``gzip-1`` uses ISA-L's level-1 deflate (``isal``), about 4x faster than zlib's level 1
  for files ~3% larger (docs/benchmarks.md); higher levels use zlib at that level;
- reading inflates with ISA-L (about 2x zlib) and skips HDF5's per-selection machinery.

Datasets with other filters (lzf, shuffle, ...) are read and written through h5py as usual.
Without ``isal`` (it is a declared dependency) zlib does everything, more slowly.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable

import h5py
import numpy as np
from h5py import h5z

try:
    from isal import isal_zlib
except ImportError:  # pragma: no cover - isal is a declared dependency; zlib still works
    isal_zlib = None

_inflate = zlib.decompress if isal_zlib is None else isal_zlib.decompress


def deflate(frame: np.ndarray, level: int) -> bytes:
    """One frame as a zlib stream (what HDF5's deflate filter stores for a chunk)."""
    if level == 1 and isal_zlib is not None:
        return isal_zlib.compress(frame, 1)
    return zlib.compress(frame, level)


def write_deflated(group: h5py.Group, key: str, frames: np.ndarray, level: int) -> None:
    """Create ``group[key]`` from uint8 ``frames`` ``(N, H, W, C)``: one deflated frame per chunk."""
    frames = np.ascontiguousarray(frames)
    ds = group.create_dataset(
        key, shape=frames.shape, dtype=np.uint8, chunks=(1, *frames.shape[1:]), compression="gzip",
        compression_opts=level,
    )  # fmt: skip
    zeros = (0,) * (frames.ndim - 1)
    for t, frame in enumerate(frames):
        ds.id.write_direct_chunk((t, *zeros), deflate(frame, level))


def frame_reader(ds: h5py.Dataset) -> Callable[[int], np.ndarray]:
    """A function ``t -> ds[t]`` (possibly a read-only array), by direct chunk reads where the layout allows."""
    shape = ds.shape[1:]
    per_frame = ds.chunks == (1, *shape) and ds.dtype == np.uint8
    plist = ds.id.get_create_plist()
    filters = [plist.get_filter(i)[0] for i in range(plist.get_nfilters())]
    if not per_frame or filters not in ([], [h5z.FILTER_DEFLATE]):
        return ds.__getitem__
    inflate = bool(filters)
    zeros = (0,) * len(shape)
    read_chunk = ds.id.read_direct_chunk

    def read(t: int) -> np.ndarray:
        mask, data = read_chunk((t, *zeros))
        if mask:  # HDF5 stored this chunk without its filter: let h5py decode it
            return ds[t]
        raw = _inflate(data) if inflate else data
        return np.frombuffer(raw, np.uint8).reshape(shape)

    return read
