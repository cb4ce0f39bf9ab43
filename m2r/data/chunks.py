"""Image frames as HDF5 chunks, deflated and inflated by m2r rather than by HDF5's filter pipeline.

Every image key is stored one frame per chunk (DESIGN: Dataset) with HDF5's standard deflate
filter declared, so every HDF5 tool reads the files. m2r does the (de)compression itself and moves
whole chunks with ``write_direct_chunk`` / ``read_direct_chunk``:

- writing ``gzip-1`` uses ISA-L's level-1 deflate (``isal``), about 4x faster than zlib's level 1
  for files ~3% larger (docs/benchmarks.md); higher levels use zlib at that level;
- reading looks each frame's chunk up once (its file offset and size), then takes the bytes from a
  read-only memory map of the file and inflates them with ISA-L (about 2x zlib): no HDF5 call per
  frame. Without a map, one ``read_direct_chunk`` per frame.

Datasets with other filters (lzf, shuffle, ...) are read and written through h5py as usual.
Without ``isal`` (it is a declared dependency) zlib does everything, more slowly.
"""

from __future__ import annotations

import mmap
import zlib
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np
from h5py import h5z

from m2r.data.format import DatasetError

try:
    from isal import isal_zlib
except ImportError:  # pragma: no cover - isal is a declared dependency; zlib still works
    isal_zlib = None

_inflate = zlib.decompress if isal_zlib is None else isal_zlib.decompress
_INFLATE_ERRORS: tuple[type[BaseException], ...] = (zlib.error,) if isal_zlib is None else (zlib.error, isal_zlib.error)


def damaged(path: str | Path, key: str, t: int | None, err: BaseException) -> DatasetError:
    """The error for frame ``t`` (``None``: some frame) of dataset ``key`` of ``path`` whose stored bytes do not
    decode."""
    why = " ".join(str(err).split()) or type(err).__name__
    frame = "" if t is None else f" frame {t}"
    return DatasetError(
        f"{path} [{key.lstrip('/')}{frame}]: damaged data ({why}); the file changed after m2r wrote it (a disk, "
        "copy or download error?): copy it again, or collect that episode again"
    )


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


def map_file(path: str | Path) -> np.ndarray:
    """The whole file as a read-only uint8 array backed by a memory map (pages come from the OS cache)."""
    with open(path, "rb") as f:
        return np.frombuffer(mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ), np.uint8)


def chunk_table(ds: h5py.Dataset) -> np.ndarray | None:
    """``(N, 3)`` int64 file offset (user block included), size and filter mask of each frame's chunk.

    None if a frame has no chunk yet.
    """
    n = ds.shape[0]
    table = np.full((n, 3), -1, np.int64)

    def note(info: h5py.h5d.StoreInfo) -> None:
        table[info.chunk_offset[0]] = (info.byte_offset, info.size, info.filter_mask)

    if n and hasattr(ds.id, "chunk_iter"):
        ds.id.chunk_iter(note)
    elif n:  # h5py built against HDF5 < 1.12.3: one call per chunk
        for i in range(ds.id.get_num_chunks()):
            note(ds.id.get_chunk_info(i))
    return None if (table[:, 0] < 0).any() else table


def _fits_map(table: np.ndarray, file_map: np.ndarray, raw_size: int | None) -> bool:
    """Whether every chunk of ``table`` lies inside ``file_map``, filtered (and ``raw_size`` long if given)."""
    start, size, mask = table.T
    inside = (start + size <= len(file_map)).all()
    return bool(inside and not mask.any() and (raw_size is None or (size == raw_size).all()))


def frame_reader(ds: h5py.Dataset, file_map: np.ndarray | None = None) -> Callable[[int], np.ndarray]:
    """A function ``t -> ds[t]`` (possibly a read-only array), by direct chunk reads where the layout allows.

    ``file_map`` (:func:`map_file` of ``ds``'s file) lets frames be sliced from the map instead of
    read through HDF5, unless a chunk lies outside it (the file changed since it was mapped) or
    HDF5 stored one unfiltered. Datasets with other filters or chunking, or with frames never
    written, are read by h5py.
    """
    shape = ds.shape[1:]
    path, key = ds.file.filename, ds.name
    per_frame = ds.chunks == (1, *shape) and ds.dtype == np.uint8
    plist = ds.id.get_create_plist()
    filters = [plist.get_filter(i)[0] for i in range(plist.get_nfilters())]
    table = chunk_table(ds) if per_frame and filters in ([], [h5z.FILTER_DEFLATE]) else None

    def read_h5py(t: int) -> np.ndarray:
        try:
            return ds[t]
        except OSError as err:  # a filter (lzf, deflate) that fails on damaged bytes
            raise damaged(path, key, t, err) from None

    if table is None:
        return read_h5py
    inflate = bool(filters)
    raw_size = None if inflate else int(np.prod(shape))
    mapped = file_map is not None and _fits_map(table, file_map, raw_size)
    if mapped and inflate:
        spans = table[:, :2].tolist()  # Python ints: faster to index per frame than numpy scalars

        def read_mapped(t: int) -> np.ndarray:
            start, size = spans[t]
            try:
                return np.frombuffer(_inflate(file_map[start : start + size]), np.uint8).reshape(shape)
            except (*_INFLATE_ERRORS, ValueError) as err:  # a stream that does not inflate, or not to a frame
                raise damaged(path, key, t, err) from None

        return read_mapped
    if mapped:  # raw chunks: the frame is a view of the map
        starts = table[:, 0].tolist()

        def read_mapped(t: int) -> np.ndarray:
            start = starts[t]
            return file_map[start : start + raw_size].reshape(shape)

        return read_mapped
    zeros = (0,) * len(shape)
    read_chunk = ds.id.read_direct_chunk

    def read(t: int) -> np.ndarray:
        mask, data = read_chunk((t, *zeros))
        if mask:  # HDF5 stored this chunk without its filter: let h5py decode it
            return read_h5py(t)
        try:
            raw = _inflate(data) if inflate else data
            return np.frombuffer(raw, np.uint8).reshape(shape)
        except (*_INFLATE_ERRORS, ValueError) as err:
            raise damaged(path, key, t, err) from None

    return read
