"""Presets: YAML files of the same options the CLI flags take.

``m2r <command> --config PRESET --flag value`` (a file, or the name of a preset shipped with m2r,
see :mod:`m2r.presets`): the preset sets defaults, flags override them,
and :func:`save_effective_config` writes what a run actually used, so that
``m2r <command> --config <run>/config.yaml`` reruns it exactly.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from m2r.settings import upgrade_keys

CONFIG_FILE = "config.yaml"


class ConfigError(ValueError):
    """A preset that cannot be applied (unreadable, not a mapping, unknown key)."""


def load_yaml(path: str | os.PathLike) -> dict[str, Any]:
    """Read a preset file into a dict with option names normalised to ``snake_case``."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"preset {path} does not exist") from None
    except yaml.YAMLError as err:
        raise ConfigError(f"preset {path} is not valid YAML: {err}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"preset {path} must be a mapping of option: value, got {type(data).__name__}")
    return {str(k).replace("-", "_"): v for k, v in data.items()}


def resolve_preset(value: str | os.PathLike, command: str | None = None) -> Path:
    """The file ``--config value`` names: a path, or a preset shipped with m2r (:mod:`m2r.presets`)."""
    from m2r.presets import PresetNotFound, find_preset

    try:
        return find_preset(value, command)
    except PresetNotFound as err:
        raise ConfigError(str(err)) from None


def _subparser(parser: argparse.ArgumentParser, command: str) -> argparse.ArgumentParser:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices[command]
    raise KeyError(command)


def option_names(parser: argparse.ArgumentParser) -> set[str]:
    """Destinations of a parser's options (what a preset may set)."""
    skip = ("help", "config", "debug")
    return {a.dest for a in parser._actions if a.dest not in skip and not a.dest.startswith("_")}


def _preset_path(argv: Sequence[str]) -> str | None:
    for i, arg in enumerate(argv):
        if arg == "--config" and i + 1 < len(argv):
            return argv[i + 1]
        if arg.startswith("--config="):
            return arg.split("=", 1)[1]
    return None


def _command(parser: argparse.ArgumentParser, argv: Sequence[str]) -> str | None:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return next((a for a in argv if a in action.choices), None)
    return None


def given_options(parser: argparse.ArgumentParser, argv: Sequence[str]) -> set[str]:
    """Destinations of the options ``argv`` sets explicitly (``--flag``, ``--flag=v``, unique prefixes)."""
    flags = {opt: a.dest for a in parser._actions for opt in a.option_strings}
    given = set()
    for arg in argv:
        if arg == "--":
            break
        name = arg.split("=", 1)[0]
        if not name.startswith("--"):
            continue
        matches = [flags[name]] if name in flags else {d for f, d in flags.items() if f.startswith(name)}
        if len(matches) == 1:
            given.add(next(iter(matches)))
    return given - {"help", "config", "debug"}


def _typed(action: argparse.Action, value: Any, preset: str) -> Any:
    """A preset value converted and checked by its flag's type, as the same text on the command line would be."""
    from m2r.checks import Number

    if not (isinstance(action.type, Number) or action.type in (int, float)) or value is None:
        return value
    several = action.nargs in ("+", "*") or isinstance(action.nargs, int)
    items = value if several and isinstance(value, list) else [value]
    out = []
    for item in items:
        if isinstance(item, (bool, list, dict)):
            raise ConfigError(f"preset {preset}: {action.dest}={value!r}: {item!r} is not a number")
        try:
            out.append(action.type(str(item)))
        except (argparse.ArgumentTypeError, ValueError) as err:
            raise ConfigError(f"preset {preset}: {action.dest}={value!r}: {err}") from None
    return out if several and isinstance(value, list) else out[0]


def apply_preset(parser: argparse.ArgumentParser, argv: Sequence[str]) -> argparse.Namespace:
    """Parse ``argv``; when ``--config`` is given, its values become defaults and flags win.

    The options set by the preset or on the command line are in ``args._given`` (see
    :func:`given_options`), so that a command can tell a flag from a default; those set by the
    preset alone are in ``args._from_preset``.
    """
    preset, command = _preset_path(argv), _command(parser, argv)
    if command is None:
        return parser.parse_args(argv)
    sub = _subparser(parser, command)
    if not preset:
        args = parser.parse_args(argv)
        args._given, args._from_preset = given_options(sub, argv), set()
        return args
    preset = str(resolve_preset(preset, command))
    values = upgrade_keys(load_yaml(preset))  # a preset or config.yaml may use an option's older name
    known = option_names(sub)
    unknown = sorted(set(values) - known)
    if unknown:
        raise ConfigError(
            f"preset {preset}: unknown option(s) {', '.join(unknown)} for 'm2r {command}'; "
            f"known: {', '.join(sorted(known))}"
        )
    for action in sub._actions:
        if action.dest not in values:
            continue
        values[action.dest] = value = _typed(action, values[action.dest], preset)
        if action.choices is not None and value is not None:
            # options taking several values (nargs="+", "*") check each one
            several = action.nargs in ("+", "*") or isinstance(action.nargs, int)
            items = value if several and isinstance(value, list) else [value]
            bad = [v for v in items if v not in action.choices]
            if bad:
                raise ConfigError(
                    f"preset {preset}: {action.dest}={values[action.dest]!r}: {bad[0]!r} is not one of "
                    f"{list(action.choices)}"
                )
        action.required = False  # satisfied by the preset: no longer demanded on the command line
    sub.set_defaults(**values)
    args = parser.parse_args(argv)
    flags = given_options(sub, argv)
    args._given, args._from_preset = flags | set(values), set(values) - flags
    return args


def effective_config(args: argparse.Namespace) -> dict[str, Any]:
    """The options a run used, as plain YAML-able values."""
    out: dict[str, Any] = {}
    for key, value in sorted(vars(args).items()):
        if key.startswith("_") or key in ("command", "config", "debug"):
            continue
        out[key] = str(value) if isinstance(value, os.PathLike) else value
    return out


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename (never a half-written file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def save_effective_config(args: argparse.Namespace | dict[str, Any], out_dir: str | os.PathLike) -> Path:
    """Write ``config.yaml`` (the effective options) into ``out_dir`` and return its path."""
    values = args if isinstance(args, dict) else effective_config(args)
    path = Path(out_dir) / CONFIG_FILE
    atomic_write_text(path, yaml.safe_dump(values, sort_keys=True))
    return path
