"""Command-line flags generated from a stage's settings dataclass (light: building parsers imports no torch).

:func:`add_settings_flags` turns each field declared with :func:`m2r.settings.option` into one flag: its
name (``frame_stack`` -> ``--frame-stack``), type (``int``, ``float``, text as ``type=str``; ``bool`` as ``--x/--no-x``;
a list as several values), default, choices and help, so that the settings, the flags and the presets
(whose keys are the flags') agree by construction.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import types
import typing
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from m2r.settings import flag_name

# argparse keywords a field's metadata may carry (the other keys are m2r's: see m2r.settings.option)
ARGPARSE_KEYS = ("type", "choices", "nargs", "metavar", "action", "const", "required")
_TEXT_TYPES = {int: int, float: float, str: str, Path: Path}  # str: a preset's value must be a text (m2r.config)


class RenamedFlag(argparse.Action):
    """A flag's old name, kept working and hidden from ``--help``: sets the new option, with a note on stderr."""

    def __init__(self, option_strings: Sequence[str], dest: str, new: str = "", **kwargs: Any) -> None:
        self.new = new
        super().__init__(option_strings, dest, default=argparse.SUPPRESS, help=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser: Any, namespace: argparse.Namespace, values: Any, option_string: Any = None) -> None:
        print(f"{parser.prog}: warning: {option_string} is now called {self.new}", file=sys.stderr)
        setattr(namespace, self.dest, values)


class OneOrMore(argparse._StoreAction):
    """``nargs="+"`` of a setting that is one value or several (``data: str | list[str]``): one value given
    is stored as itself, as the settings keep it (``--data a.h5`` -> ``'a.h5'``; ``--data a.h5 b.h5`` -> a list)."""

    def __call__(self, parser: Any, namespace: argparse.Namespace, values: Any, option_string: Any = None) -> None:
        setattr(namespace, self.dest, values[0] if isinstance(values, list) and len(values) == 1 else values)


def _one_or_more(hint: Any) -> bool:
    """``T | list[T]``: one value, or a list of them."""
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    if typing.get_origin(hint) not in (typing.Union, types.UnionType) or len(args) != 2:
        return False
    lists = [a for a in args if typing.get_origin(a) is list]
    return len(lists) == 1 and typing.get_args(lists[0]) == tuple(a for a in args if a is not lists[0])


def _base_type(hint: Any) -> tuple[Any, bool]:
    """``(type, is_list)`` of an annotation: ``int | None`` -> ``(int, False)``, ``list[str]`` -> ``(str, True)``."""
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        return _base_type(args[0]) if len(args) == 1 else (None, False)
    if typing.get_origin(hint) is list:
        return (args[0] if args else None), True
    return hint, False


def flag_kwargs(f: dataclasses.Field, hint: Any) -> dict[str, Any]:
    """The ``add_argument`` keywords of one settings field (see :func:`add_settings_flags`)."""
    meta = f.metadata
    kwargs = {k: meta[k] for k in ARGPARSE_KEYS if k in meta}
    base, is_list = _base_type(hint)
    if _one_or_more(hint) and kwargs.get("nargs") in ("+", "*") and "action" not in kwargs:
        kwargs["action"] = OneOrMore
    if base is bool and "action" not in kwargs:
        kwargs["action"] = argparse.BooleanOptionalAction
    if kwargs.get("action") is None:
        if "type" not in kwargs and _TEXT_TYPES.get(base) is not None:
            kwargs["type"] = _TEXT_TYPES[base]
        if is_list and "type" not in meta and "nargs" not in kwargs:
            kwargs["nargs"] = "+"
    required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
    if not required:
        kwargs["default"] = default_of(f)
    elif not meta.get("positional"):
        kwargs["default"] = None  # a required setting may come from a preset (or, on a resume, from the run)
    if meta.get("help") is not None:
        kwargs["help"] = meta["help"]
    return kwargs


def default_of(f: dataclasses.Field) -> Any:
    """A field's default (a fresh copy of a list)."""
    return f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default


def add_settings_flags(
    parser: argparse.ArgumentParser, settings: type, skip: Sequence[str] = (), **overrides: dict[str, Any]
) -> dict[str, Any]:
    """One flag per field of the settings dataclass ``settings`` (in field order), in the argument groups
    the fields start (``group`` in a field's metadata), with old names kept hidden (``renamed``); a
    ``positional`` field is an argument. ``skip``: fields without a flag here; ``overrides``: per field,
    ``add_argument`` keywords that replace the generated ones. Returns the groups by title."""
    hints = typing.get_type_hints(settings)
    target: Any = parser
    groups: dict[str, Any] = {}
    for f in dataclasses.fields(settings):
        title = f.metadata.get("group")
        if title is not None:
            if title not in groups:
                groups[title] = parser.add_argument_group(title)
            target = groups[title]
        if f.metadata.get("cli", True) is False or f.name in skip:
            continue
        kwargs = flag_kwargs(f, hints[f.name]) | overrides.get(f.name, {})
        names = [f.name] if f.metadata.get("positional") else [flag_name(f)]
        target.add_argument(*names, **kwargs)
        for old in f.metadata.get("renamed", ()):
            target.add_argument(old, dest=f.name, type=kwargs.get("type"), action=RenamedFlag, new=names[0])
    return groups
