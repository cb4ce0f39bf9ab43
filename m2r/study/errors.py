"""The error of a study file, and the rule for the names it gives (each names a folder)."""

from __future__ import annotations

import re

from m2r.errors import InputError

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")


class StudyError(InputError):
    """A study file that cannot be run as written: the message names the file, the entry and the key."""


def check_name(name: str, where: str) -> None:
    """Refuse a name that cannot be a folder's."""
    if not _NAME.match(name):
        raise StudyError(f"{where}: {name!r} is not a usable name (letters, digits, '.', '_', '-'; it names a folder)")
