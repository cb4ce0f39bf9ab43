"""A study file's errors, and the names it gives (datasets, encoders, grids, reports name folders): what the
file's reading (:mod:`m2r.study.spec`) and its report sections (:mod:`m2r.study.report_spec`) share."""

from __future__ import annotations

import re

from m2r.errors import InputError

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")


class StudyError(InputError):
    """A study file that cannot be run as written: the message names the file, the entry and the key."""


def check_name(name: str, where: str) -> None:
    """A name of the study file that names a folder: letters, digits, '.', '_', '-'."""
    if not _NAME.match(name):
        raise StudyError(f"{where}: {name!r} is not a usable name (letters, digits, '.', '_', '-'; it names a folder)")
