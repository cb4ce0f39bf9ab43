"""Crash-safe in-place appends to an HDF5 file: a page overlay plus a rollback journal.

A plain HDF5 file killed while it is being flushed can lose *every* episode in it: HDF5 rewrites
the superblock and the root group's B-tree/heap in place, in no particular order, and a half-done
flush leaves links to objects that were never written. So the writer never lets HDF5 touch the
bytes that were in the file at the last commit (the *committed region*) until the commit itself:

- h5py writes through :class:`JournaledFile` (its ``fileobj`` driver). Writes that land in the
  committed region are held in memory page by page (reads see them); writes past it go straight
  to disk. A kill during this phase leaves the old file plus bytes past its end, which HDF5
  ignores, so the file opens with plain h5py and every committed episode reads back.
- :meth:`JournaledFile.commit` saves the *original* pages to ``<file>.journal``, seals the journal
  (count + CRC), fsyncs, applies the held pages, fsyncs and empties the journal.
- :func:`recover` (run by the next writer and by every m2r reader) rolls a sealed journal back, or
  cuts an unsealed transaction's appended bytes, giving exactly the file of the last commit.

The writer holds an exclusive ``flock`` on the journal for its lifetime, so a reader can tell a
live writer (leave it alone) from a dead one (roll back). This is SQLite's rollback journal, at
4 KiB pages. Set ``M2R_JOURNAL_CRASH=phase:n`` (phases: ``append``, ``journal``, ``tear`` (half a
page written), ``apply``, ``clear``) to SIGKILL the process at the n-th such point: the
crash-safety tests use it.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import zlib
from pathlib import Path

from m2r.data.journal_format import (  # noqa: F401 (PAGE and the helpers: the journal's names too)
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
from m2r.data.journaled_file import JournaledFile

JOURNAL_SUFFIX = ".journal"


class JournalError(OSError):
    """The journal cannot be taken or used (another live writer, a read-only file)."""


def journal_path(path: str | os.PathLike) -> Path:
    path = Path(path)
    return path.with_name(path.name + JOURNAL_SUFFIX)


def _rollback(jfd: int, path: Path) -> bool:
    """Undo what a dead writer's journal describes; returns True when the file was changed."""
    size = os.fstat(jfd).st_size
    if size < _HEADER.size:
        if size:
            os.ftruncate(jfd, 0)  # a torn header: the transaction had written nothing yet
        return False
    raw = _pread(jfd, size, 0)
    magic, committed, _pid = _HEADER.unpack_from(raw, 0)
    if magic != _MAGIC:
        raise JournalError(f"{journal_path(path)}: not an m2r journal; move it away to open {path}")
    records, pos = [], _HEADER.size
    sealed = False
    while pos + _SEAL.size <= len(raw):
        if raw[pos : pos + 8] == _SEAL_MAGIC:
            _, count, crc = _SEAL.unpack_from(raw, pos)
            sealed = count == len(records) and crc == zlib.crc32(raw[_HEADER.size : pos])
            break
        if pos + _RECORD.size > len(raw):
            break
        off, length = _RECORD.unpack_from(raw, pos)
        pos += _RECORD.size
        records.append((off, raw[pos : pos + length]))
        pos += length
    fd = os.open(path, os.O_RDWR)
    try:
        if sealed:  # the apply phase may have started: put every original page back
            for off, data in records:
                _pwrite_all(fd, data, off)
        if os.fstat(fd).st_size != committed:
            os.ftruncate(fd, committed)
        _sync(fd)
    finally:
        os.close(fd)
    os.ftruncate(jfd, 0)
    _sync(jfd)
    return True


def _same_file(fd: int, path: Path) -> bool:
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return False
    fst = os.fstat(fd)
    return (st.st_dev, st.st_ino) == (fst.st_dev, fst.st_ino)


def recover(path: str | os.PathLike) -> bool:
    """Roll back a transaction that a killed writer left in ``path``.

    Returns True when the file was repaired. Does nothing while a live writer holds the journal.
    Raises :class:`JournalError` when a repair is needed but the file cannot be written.
    """
    path = Path(path)
    jpath = journal_path(path)
    try:
        jfd = os.open(jpath, os.O_RDWR)
    except FileNotFoundError:
        return False
    except PermissionError:
        if jpath.stat().st_size == 0:
            return False
        raise JournalError(
            f"{path}: its collector was killed mid-write and the file must be repaired, but it is "
            f"read-only here; run `m2r info {path}` once with write access"
        ) from None
    try:
        try:
            fcntl.flock(jfd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return False  # a live writer: the committed file is what a reader should see
        if not _same_file(jfd, jpath):
            return False  # its writer finished and removed it while we waited
        changed = _rollback(jfd, path)
        jpath.unlink()
        return changed
    finally:
        os.close(jfd)


def writer_pid(path: str | os.PathLike) -> int | None:
    """The pid of a live writer of ``path``, or None."""
    jpath = journal_path(path)
    try:
        jfd = os.open(jpath, os.O_RDONLY)
    except OSError:
        return None
    try:
        try:
            fcntl.flock(jfd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            head = _pread(jfd, _HEADER.size, 0)
            return _HEADER.unpack(head)[2] if len(head) == _HEADER.size else -1
        return None
    finally:
        os.close(jfd)


# --- the writer's side -----------------------------------------------------------------------


class Journal:
    """Exclusive ownership of a file for writing: ``<file>.journal``, locked while this lives."""

    def __init__(self, path: str | os.PathLike, fsync: bool = True):
        self.path = Path(path)
        self.fsync = fsync
        self.jpath = journal_path(self.path)
        while True:
            fd = os.open(self.jpath, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                raise JournalError(f"{self.path} is being written by another process (lock on {self.jpath})") from None
            if _same_file(fd, self.jpath):
                break
            os.close(fd)  # a reader repaired and removed it between our open and lock: retry
        self._fd = fd
        self.recovered = _rollback(fd, self.path)

    def begin(self) -> JournaledFile:
        """Start a transaction: the returned file-like object is what h5py should open."""
        return JournaledFile(self)

    def close(self) -> None:
        """Release the file (no transaction may be open)."""
        if self._fd is None:
            return
        with contextlib.suppress(FileNotFoundError):
            self.jpath.unlink()
        os.close(self._fd)
        self._fd = None

    def __enter__(self) -> Journal:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
