"""The journal's on-disk format and the low-level I/O that both of its sides use: the recovery of
:mod:`m2r.data.journal` and the transaction file of :mod:`m2r.data.journaled_file` (which the journal
opens), so that their imports point one way. See :mod:`m2r.data.journal` for the scheme.
"""

from __future__ import annotations

import os
import signal
import struct

PAGE = 4096
_sync = getattr(os, "fdatasync", os.fsync)  # data and size, without the mtime: cheaper than fsync
_MAGIC = b"M2RJRNL1"
_HEADER = struct.Struct("<8sQI")  # magic, committed size, writer pid
_RECORD = struct.Struct("<QI")  # offset, length (then the original bytes)
_SEAL = struct.Struct("<8sII")  # magic, record count, crc32 of the records
_SEAL_MAGIC = b"SEALED!!"


# --- fault injection for the crash tests -----------------------------------------------------

_crash_phase, _crash_at = None, 0
if os.environ.get("M2R_JOURNAL_CRASH"):
    _p, _n = os.environ["M2R_JOURNAL_CRASH"].split(":")
    _crash_phase, _crash_at = _p, int(_n)
_crash_count: dict[str, int] = {}


def _crash_point(phase: str, last_words=None) -> None:
    if _crash_phase != phase:
        return
    _crash_count[phase] = _crash_count.get(phase, 0) + 1
    if _crash_count[phase] == _crash_at:
        if last_words is not None:
            last_words()
        os.kill(os.getpid(), signal.SIGKILL)


# --- low-level helpers -----------------------------------------------------------------------


def _pwrite_all(fd: int, data: bytes | memoryview, offset: int) -> None:
    view = memoryview(data)
    while view.nbytes:
        n = os.pwrite(fd, view, offset)
        view, offset = view[n:], offset + n


def _pread(fd: int, n: int, offset: int) -> bytes:
    chunks, want = [], n
    while want > 0:
        b = os.pread(fd, want, offset)
        if not b:
            break
        chunks.append(b)
        want -= len(b)
        offset += len(b)
    return b"".join(chunks)
