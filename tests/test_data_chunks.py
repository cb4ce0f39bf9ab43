"""Image chunks deflated/inflated by m2r: standard HDF5 deflate on disk, exact frames back."""

from __future__ import annotations

import zlib

import h5py
import numpy as np
import pytest

from m2r.data.chunks import chunk_table, deflate, frame_reader, map_file, write_deflated
from m2r.data.format import deflate_level


@pytest.fixture(scope="module")
def frames():
    rng = np.random.default_rng(0)
    f = np.zeros((7, 12, 10, 3), np.uint8)
    f[:, 3:9, 2:8] = rng.integers(0, 256, (7, 6, 6, 3))  # mostly zeros, like a tactile image
    return f


@pytest.mark.parametrize("level", [1, 4, 9])
def test_deflate_is_a_zlib_stream(frames, level):
    chunk = deflate(frames[0], level)
    assert zlib.decompress(chunk) == frames[0].tobytes()
    assert len(chunk) < frames[0].nbytes


@pytest.mark.parametrize("level", [1, 4, 9])
def test_write_deflated_reads_back_through_hdf5s_own_filter(tmp_path, frames, level):
    with h5py.File(tmp_path / "a.h5", "w") as f:
        write_deflated(f, "img", frames, level)
    with h5py.File(tmp_path / "a.h5", "r") as f:
        ds = f["img"]
        assert ds.compression == "gzip" and ds.compression_opts == level
        assert ds.chunks == (1, 12, 10, 3) and ds.dtype == np.uint8
        np.testing.assert_array_equal(ds[()], frames)  # decoded by HDF5, not by m2r
        assert ds.id.get_storage_size() < frames.nbytes


@pytest.mark.parametrize(
    "kwargs",
    [
        {},  # no filter: raw chunk bytes
        {"compression": "gzip", "compression_opts": 1},  # HDF5's own deflate
        {"compression": "lzf"},  # h5py path
        {"compression": "gzip", "shuffle": True},  # two filters: h5py path
    ],
    ids=["none", "gzip", "lzf", "gzip+shuffle"],
)
@pytest.mark.parametrize("mapped", [False, True], ids=["direct", "mapped"])
def test_frame_reader_equals_h5py(tmp_path, frames, kwargs, mapped):
    with h5py.File(tmp_path / "a.h5", "w") as f:
        f.create_dataset("img", data=frames, chunks=(1, *frames.shape[1:]), **kwargs)
        f.create_dataset("whole", data=frames, chunks=frames.shape, **kwargs)  # not one frame per chunk
    with h5py.File(tmp_path / "a.h5", "r") as f:
        for name in ("img", "whole"):
            read = frame_reader(f[name], map_file(tmp_path / "a.h5") if mapped else None)
            for t in range(len(frames)):
                out = read(t)
                assert out.dtype == np.uint8 and out.shape == frames.shape[1:]
                np.testing.assert_array_equal(out, frames[t])


def test_frame_reader_reads_m2r_written_chunks(tmp_path, frames):
    with h5py.File(tmp_path / "a.h5", "w") as f:
        write_deflated(f, "img", frames, 1)
    with h5py.File(tmp_path / "a.h5", "r") as f:
        read = frame_reader(f["img"])
        np.testing.assert_array_equal(np.stack([read(t) for t in range(len(frames))]), frames)
        with pytest.raises(Exception):  # noqa: B017 - h5py raises its own error type for a missing chunk
            read(len(frames))


@pytest.mark.parametrize("userblock", [0, 512])
def test_mapped_reader_slices_each_chunk_from_the_file(tmp_path, frames, userblock):
    path = tmp_path / "a.h5"
    with h5py.File(path, "w", userblock_size=userblock) as f:
        write_deflated(f, "gz", frames, 1)
        f.create_dataset("raw", data=frames, chunks=(1, *frames.shape[1:]))
    file_bytes = path.read_bytes()
    with h5py.File(path, "r") as f:
        table = chunk_table(f["gz"])
        assert table.shape == (len(frames), 3) and (table[:, 2] == 0).all()
        for t, (start, size, _) in enumerate(table):  # the offsets are the file's, user block included
            assert zlib.decompress(file_bytes[start : start + size]) == frames[t].tobytes()
        for name in ("gz", "raw"):
            read = frame_reader(f[name], map_file(path))
            assert read.__name__ == "read_mapped"
            np.testing.assert_array_equal(np.stack([read(t) for t in range(len(frames))]), frames)
            with pytest.raises(IndexError):
                read(len(frames))


def test_a_map_that_misses_chunks_falls_back_to_hdf5(tmp_path, frames):
    with h5py.File(tmp_path / "a.h5", "w") as f:
        write_deflated(f, "gz", frames, 1)
        f.create_dataset("empty", shape=frames.shape, dtype=np.uint8, chunks=(1, *frames.shape[1:]))
    short = np.frombuffer((tmp_path / "a.h5").read_bytes()[:1000], np.uint8)  # ends before the chunks
    with h5py.File(tmp_path / "a.h5", "r") as f:
        assert chunk_table(f["empty"]) is None  # no chunk written: nothing to map
        for name, expected in (("gz", frames), ("empty", np.zeros_like(frames))):
            read = frame_reader(f[name], short)
            assert read.__name__ != "read_mapped"
            np.testing.assert_array_equal(np.stack([read(t) for t in range(len(frames))]), expected)


def test_deflate_level():
    assert [deflate_level(c) for c in ("gzip-1", "gzip-4", "gzip-9", "lzf", "none")] == [1, 4, 9, None, None]
