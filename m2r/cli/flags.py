"""Command-line flags generated from a stage's settings dataclass (light: building parsers imports no torch).

:func:`add_settings_flags` turns each field declared with :func:`m2r.settings.option` into one flag: its
name (``frame_stack`` -> ``--frame-stack``), type (``int``, ``float``, text; ``bool`` as ``--x/--no-x``;
a list as several values), default, choices and help, so that the settings, the flags and the presets
(whose keys are the flags') agree by construction.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import types
import typing
from collections.abc import Callable, Sequence
from typing import Any

from m2r.settings import LAMBDA_KEYS, TERMS, default, flag_name

# argparse keywords a field's metadata may carry (the other keys are m2r's: see m2r.settings.option)
ARGPARSE_KEYS = ("type", "choices", "nargs", "metavar", "action", "const", "required", "dest")
_TEXT_TYPES = {int: int, float: float, str: None}


class RenamedFlag(argparse.Action):
    """A flag's old name, kept working and hidden from ``--help``: sets the new option, with a note on stderr."""

    def __init__(self, option_strings: Sequence[str], dest: str, new: str = "", **kwargs: Any) -> None:
        self.new = new
        super().__init__(option_strings, dest, default=argparse.SUPPRESS, help=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser: Any, namespace: argparse.Namespace, values: Any, option_string: Any = None) -> None:
        print(f"{parser.prog}: warning: {option_string} is now called {self.new}", file=sys.stderr)
        setattr(namespace, self.dest, values)


def add_shift_arguments(group: Any, old: str, settings: type, what: str, kind: Callable[[str], Any]) -> None:
    """``--shift-padding`` / ``--tactile-shift-padding`` (how far the random shift moves the visual and the
    tactile images, in pixels) with ``settings``' defaults, and their old names ``--<old>-padding`` and
    ``--tactile-<old>-padding`` (hidden: ``m2r pretrain`` called them crop, ``m2r finetune`` aug)."""
    visual = default(settings, "shift_padding")
    shown = "image size / 16" if visual is None else f"{visual}"
    group.add_argument("--shift-padding", type=kind, default=visual,
                       help=f"random shift of the visual images {what}, in pixels (default: {shown})")  # fmt: skip
    group.add_argument("--tactile-shift-padding", type=kind, default=default(settings, "tactile_shift_padding"),
                       help="random shift of the tactile images, in pixels (default: image size / 64, "
                       "docs/pretrain.md)")  # fmt: skip
    for flag in ("shift-padding", "tactile-shift-padding"):
        group.add_argument(f"--{flag.replace('shift', old)}", dest=flag.replace("-", "_"), type=kind,
                           action=RenamedFlag, new=f"--{flag}")  # fmt: skip


def add_lambda_arguments(group: Any, settings: type, kind: Callable[[str], Any]) -> None:
    """``--lambda-vv`` … ``--lambda-tv``: the weight of each InfoNCE term of L_MM, with ``settings``' defaults
    (0 drops a term: the paper's intra-only and inter-only ablations)."""
    for key, term in zip(LAMBDA_KEYS, TERMS):
        query, keys = TERMS[term]
        group.add_argument(f"--{key.replace('_', '-')}", type=kind, default=default(settings, key),
                           help=f"weight of L_{term.upper()} ({query} queries, {keys} keys; 0 drops it)")  # fmt: skip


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
    if base is bool and "action" not in kwargs:
        kwargs["action"] = argparse.BooleanOptionalAction
    if kwargs.get("action") is None:
        if "type" not in kwargs and _TEXT_TYPES.get(base) is not None:
            kwargs["type"] = _TEXT_TYPES[base]
        if is_list and "type" not in meta and "nargs" not in kwargs:
            kwargs["nargs"] = "+"
    if not meta.get("positional"):
        kwargs["default"] = None if dataclasses.MISSING is f.default is f.default_factory else default_of(f)
    elif not (f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING):
        kwargs["default"] = default_of(f)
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
        if "group" in f.metadata:
            target = groups.setdefault(f.metadata["group"], parser.add_argument_group(f.metadata["group"]))
        if f.metadata.get("cli", True) is False or f.name in skip:
            continue
        kwargs = flag_kwargs(f, hints[f.name]) | overrides.get(f.name, {})
        names = [f.name] if f.metadata.get("positional") else [flag_name(f)]
        target.add_argument(*names, **kwargs)
        for old in f.metadata.get("renamed", ()):
            target.add_argument(old, dest=f.name, type=kwargs.get("type"), action=RenamedFlag, new=names[0])
    return groups
