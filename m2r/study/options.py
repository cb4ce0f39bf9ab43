"""A study file's values as the stage's command line takes them: the options of a stage's parser, each value
converted and checked by its flag's type and choices, and the presets an entry starts from."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from m2r.study.errors import StudyError

_SKIP = ("help", "config", "debug")  # flags of the command, not options of a job


def find_preset(value: str, file: Path, stage: str | None = None) -> Path:
    """The preset file ``config: value`` names: a path from the current folder or the study file's folder,
    else a preset shipped with m2r by name (``edge_follow_sac``; :mod:`m2r.presets`)."""
    from m2r.presets import PresetNotFound
    from m2r.presets import find_preset as shipped

    path = Path(str(value))
    for candidate in (path, file.parent / path):
        if candidate.is_file():
            return candidate
    try:
        return shipped(value, stage)
    except PresetNotFound as err:
        raise StudyError(str(err)) from None


def stage_options(parser: argparse.ArgumentParser) -> dict[str, argparse.Action]:
    """A stage parser's options by name (old, hidden flag names left out)."""
    out: dict[str, argparse.Action] = {}
    for action in parser._actions:
        if not action.option_strings or action.dest in _SKIP or action.dest.startswith("_"):
            continue
        if action.default is argparse.SUPPRESS:
            continue
        out.setdefault(action.dest, action)
    return out


def typed_value(action: argparse.Action, value: Any, where: str) -> Any:
    """``value`` converted and checked by its flag's type and choices, as the command line and presets do."""
    from m2r.checks import Number

    if value is None:
        return None
    key = action.dest
    if action.nargs == 0 and isinstance(action.default, bool):  # --flag / --no-flag
        if not isinstance(value, bool):
            raise StudyError(f"{where}: {key}={value!r}: expected true or false")
        return value
    several = action.nargs in ("+", "*") or isinstance(action.nargs, int)
    items = value if several and isinstance(value, list) else [value]
    if isinstance(action.type, Number) or action.type in (int, float):
        converted = []
        for item in items:
            if isinstance(item, (bool, list, dict)):
                raise StudyError(f"{where}: {key}={value!r}: {item!r} is not a number")
            try:
                converted.append(action.type(str(item)))
            except (argparse.ArgumentTypeError, ValueError) as err:
                raise StudyError(f"{where}: {key}={value!r}: {err}") from None
        items = converted
        value = converted if several and isinstance(value, list) else converted[0]
    elif isinstance(value, str) and callable(action.type) and action.type is not str:
        try:  # a text the command line reads as a list (--net-arch '256 256'): the list, as the stage saves it
            parsed = action.type(value)
        except (argparse.ArgumentTypeError, ValueError) as err:
            raise StudyError(f"{where}: {key}={value!r}: {err}") from None
        if isinstance(parsed, list):
            return parsed
    if action.choices is not None:
        bad = [v for v in items if v not in action.choices]
        if bad:
            raise StudyError(f"{where}: {key}={bad[0]!r} is not one of {', '.join(map(str, action.choices))}")
    return value
