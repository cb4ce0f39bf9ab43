"""Input errors: what the ``m2r`` command line reports in one line instead of a traceback.

Every error caused by what a user gave (flags, files, env kwargs, shapes) ends as
``m2r <command>: error: <what, where, expected, actual>`` with exit code 2; ``M2R_DEBUG=1`` or
``m2r --debug`` prints the traceback too. :func:`is_input_error` says which exceptions those are:
m2r's own error types (:class:`InputError`, ``DatasetError``, ``CheckpointError``, ...), missing or
unreadable paths, and a full or read-only disk.
"""

from __future__ import annotations

import errno
import os
import re
from collections.abc import Mapping
from typing import Any

DEBUG_ENV = "M2R_DEBUG"
# a full disk, a full quota (what was written is kept, to resume), a read-only filesystem: the user's to fix
_FULL_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT})
_PATH_ERRORS = (FileNotFoundError, FileExistsError, IsADirectoryError, NotADirectoryError, PermissionError)


class InputError(ValueError):
    """Bad input: a flag, a file, env kwargs, a shape. The message says what, where, expected and actual."""


def debug_enabled() -> bool:
    """``M2R_DEBUG`` set to anything but empty or ``0``."""
    return os.environ.get(DEBUG_ENV, "") not in ("", "0")


def is_full_disk(err: BaseException) -> bool:
    """A write that failed because the disk (or quota) is full."""
    if not isinstance(err, OSError):
        return False
    if err.errno in _FULL_ERRNOS:
        return True
    text = str(err)  # h5py reports the errno of the failed write only in its message
    return "No space left on device" in text or "Disk quota exceeded" in text


def is_read_only(err: BaseException) -> bool:
    """A write that failed because the filesystem is mounted read-only."""
    return isinstance(err, OSError) and (err.errno == errno.EROFS or "Read-only file system" in str(err))


def is_disk_error(err: BaseException) -> bool:
    """A write that failed because the disk (or quota) is full or the filesystem is read-only."""
    return is_full_disk(err) or is_read_only(err)


def is_input_error(err: BaseException) -> bool:
    """Whether ``err`` comes from the user's input (and gets one line), not from a bug in m2r."""
    if isinstance(err, _PATH_ERRORS) or is_disk_error(err):
        return True
    own = type(err).__module__.split(".")[0] == "m2r"
    return own and isinstance(err, (ValueError, RuntimeError, OSError))


def env_error(env_id: str, kwargs: Mapping[str, Any], err: BaseException) -> str:
    """What went wrong building ``env_id`` with ``kwargs``: an unknown key, or the env's own message."""
    m = re.search(r"unexpected keyword argument '(\w+)'", str(err))
    if m:
        return f"--env-kwargs: {env_id} takes no argument {m.group(1)!r} (env kwargs {dict(kwargs)})"
    return f"--env {env_id} with env kwargs {dict(kwargs)}: {one_line(err)}"


def one_line(err: BaseException) -> str:
    """The message of ``err`` on one line (an OSError names its file)."""
    if isinstance(err, OSError) and type(err).__module__ == "builtins" and err.strerror:
        text = f"{err.strerror}: {err.filename}" if err.filename else err.strerror
        if is_full_disk(err):
            text += " (free some space, or write elsewhere)"
        elif is_read_only(err):
            text += " (write elsewhere, or remount it writable)"
    else:
        text = str(err) or type(err).__name__
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    if lines and _WORKER.match(lines[0]):  # torch re-raises a DataLoader worker's error with its traceback
        lines = [re.sub(r"^[\w.]+: ", "", lines[-1], count=1)]
    return " ".join(lines)


_WORKER = re.compile(r"Caught \w+ in DataLoader worker process \d+\.")


class Interrupted(Exception):
    """A run stopped by a signal before its end, what it saved kept (to resume); ``code`` is the exit status the
    command ends with (128 + the signal's number, as a shell reports a process the signal ended)."""

    def __init__(self, message: str, code: int) -> None:
        super().__init__(message)
        self.code = int(code)


class M2RWarning(UserWarning):
    """Something the user should know (an option a resume ignores, a value shrunk to fit); one line on the CLI."""
