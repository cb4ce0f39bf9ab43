"""One transaction of a :class:`~m2r.data.journal.Journal`: the file object h5py writes through, holding
writes to the committed region in memory until :meth:`JournaledFile.commit` (see :mod:`m2r.data.journal`)."""

from __future__ import annotations

import io
import os
import zlib
from pathlib import Path
from typing import Protocol

from m2r.data.journal_format import (
    _HEADER,
    _MAGIC,
    _RECORD,
    _SEAL,
    _SEAL_MAGIC,
    PAGE,
    _crash_point,
    _pread,
    _pwrite_all,
    _sync,
)


class _Owner(Protocol):
    """What a transaction uses of the :class:`~m2r.data.journal.Journal` that began it."""

    path: Path
    fsync: bool
    _fd: int


class JournaledFile(io.RawIOBase):
    """One transaction on a file, seen by h5py as a file object (see the module docstring)."""

    def __init__(self, journal: _Owner):
        super().__init__()
        self._journal = journal
        self._fd = os.open(journal.path, os.O_RDWR)
        self._base = os.fstat(self._fd).st_size  # the committed region: [0, base)
        self._size = self._base  # the logical size HDF5 sees
        self._pages: dict[int, bytearray] = {}
        self._pos = 0
        self._error: OSError | None = None  # a failed append (a full disk), raised by commit
        header = _HEADER.pack(_MAGIC, self._base, os.getpid())
        _pwrite_all(journal._fd, header, 0)
        os.ftruncate(journal._fd, _HEADER.size)

    # --- io.RawIOBase ---------------------------------------------------------------------
    def readable(self) -> bool:
        return True

    def writable(self) -> bool:
        return True

    def seekable(self) -> bool:
        return True

    def seek(self, offset: int, whence: int = 0) -> int:
        base = {0: 0, 1: self._pos, 2: self._size}[whence]
        self._pos = base + offset
        return self._pos

    def tell(self) -> int:
        return self._pos

    def _page(self, p: int) -> bytearray:
        page = self._pages.get(p)
        if page is None:
            start = p * PAGE
            page = self._pages[p] = bytearray(_pread(self._fd, min(PAGE, self._base - start), start))
        return page

    def readinto(self, buffer) -> int:
        out = memoryview(buffer).cast("B")
        start, end = self._pos, min(self._pos + out.nbytes, self._size)
        if end <= start:
            return 0
        cur = start
        while cur < end:
            if cur < self._base:
                p = cur // PAGE
                stop = min((p + 1) * PAGE, self._base, end)
                if p in self._pages:
                    out[cur - start : stop - start] = self._pages[p][cur - p * PAGE : stop - p * PAGE]
                    cur = stop
                    continue
                # a run of untouched committed pages
                while stop < min(self._base, end) and (stop // PAGE) not in self._pages:
                    stop = min(stop + PAGE, self._base, end)
            else:
                stop = end
            n = os.preadv(self._fd, [out[cur - start : stop - start]], cur)
            if n < stop - cur:  # a hole past the physical end reads as zeros
                out[cur - start + n : stop - start] = bytes(stop - cur - n)
            cur = stop
        self._pos = end
        return end - start

    def write(self, data) -> int:
        src = memoryview(data).cast("B")
        start = self._pos
        cur, end = start, start + src.nbytes
        while cur < min(end, self._base):
            p = cur // PAGE
            stop = min((p + 1) * PAGE, self._base, end)
            self._page(p)[cur - p * PAGE : stop - p * PAGE] = src[cur - start : stop - start]
            cur = stop
        if cur < end and self._error is None:
            _crash_point("append")
            try:
                _pwrite_all(self._fd, src[cur - start :], cur)
            except OSError as err:
                # HDF5 does not survive an error from its file driver (h5py fails every later flush,
                # down to a segfault in dealloc): keep the error and fail the commit instead.
                self._error = err
        self._pos = end
        self._size = max(self._size, end)
        return src.nbytes

    def truncate(self, size: int | None = None) -> int:
        size = self._pos if size is None else size
        os.ftruncate(self._fd, max(size, self._base))  # the committed region is cut only at commit
        self._size = size
        return size

    def flush(self) -> None:
        pass  # durability is commit's job

    # --- the transaction ------------------------------------------------------------------
    def commit(self) -> None:
        """Make everything written so far part of the file, atomically with respect to a kill."""
        if self._error is not None:
            raise self._error
        j, fd, final = self._journal, self._fd, self._size
        touched = set(self._pages)
        if final < self._base:  # bytes the commit will cut off must be restorable too
            touched |= set(range(final // PAGE, (self._base - 1) // PAGE + 1))
        if touched:
            records = bytearray()
            for p in sorted(touched):
                start = p * PAGE
                orig = _pread(fd, min(PAGE, self._base - start), start)
                records += _RECORD.pack(start, len(orig)) + orig
            _pwrite_all(j._fd, records, _HEADER.size)
            _crash_point("journal")
            seal = _SEAL.pack(_SEAL_MAGIC, len(touched), zlib.crc32(records))
            _pwrite_all(j._fd, seal, _HEADER.size + len(records))
            if j.fsync:
                _sync(j._fd)
        if j.fsync:
            _sync(fd)  # appended data reaches the disk before anything points at it
        for p in sorted(self._pages):
            start = p * PAGE
            if start < final:
                page = memoryview(self._pages[p])[: final - start]
                _crash_point("tear", lambda pg=page, at=start: _pwrite_all(fd, pg[: len(pg) // 2], at))  # torn
                _pwrite_all(fd, page, start)
                _crash_point("apply")
        if os.fstat(fd).st_size != final:
            os.ftruncate(fd, final)
        if j.fsync:
            _sync(fd)
        _crash_point("clear")
        os.ftruncate(j._fd, 0)
        self._pages.clear()
        self._base = self._size = final

    def abort(self) -> None:
        """Forget the transaction: the file is left exactly as at the last commit."""
        self._pages.clear()
        os.ftruncate(self._fd, self._base)
        os.ftruncate(self._journal._fd, 0)
        self._size = self._base

    def close(self) -> None:
        if not self.closed:
            os.close(self._fd)
        super().close()
