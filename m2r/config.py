"""Presets: YAML files of the same options the CLI flags take.

``m2r <command> --config PRESET --flag value`` (a file, or the name of a preset shipped with m2r,
see :mod:`m2r.presets`): the preset sets defaults, flags override them,
and :func:`save_effective_config` writes what a run actually used, so that
``m2r <command> --config <run>/config.yaml`` reruns it exactly.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from m2r.atomic import atomic_write_text
from m2r.settings import upgrade_keys

CONFIG_FILE = "config.yaml"


class ConfigError(ValueError):
    """A preset that cannot be applied (unreadable, not a mapping, unknown key)."""


class UniqueKeyLoader(yaml.SafeLoader):
    """PyYAML's SafeLoader that refuses a mapping giving one key twice (SafeLoader keeps the last silently)."""


def _unique_mapping(loader: UniqueKeyLoader, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
    seen: dict[Any, int] = {}
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":  # ``<<: *base`` may be overridden key by key
            continue
        key = loader.construct_object(key_node, deep=True)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r} (first given on line {seen[key] + 1}); expected each key once",
                key_node.start_mark,
            )  # fmt: skip
        seen[key] = key_node.start_mark.line
    loader.flatten_mapping(node)
    return loader.construct_mapping(node, deep=deep)


UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _unique_mapping)


def yaml_problem(err: yaml.YAMLError) -> str:
    """A YAML error on one line: ``line 3 column 1: duplicate key 'seed' ...``."""
    mark = getattr(err, "problem_mark", None)
    problem = getattr(err, "problem", None) or str(err)
    where = f"line {mark.line + 1} column {mark.column + 1}: " if mark is not None else ""
    return where + " ".join(str(problem).split())


def read_yaml(path: str | os.PathLike, what: str = "preset") -> Any:
    """A YAML file's content, read with :class:`UniqueKeyLoader`; :class:`ConfigError` (one line naming
    ``what`` and the file) for a missing, unreadable, binary or invalid file or a folder."""
    path = Path(path)
    if path.is_dir():
        raise ConfigError(f"{what} {path} is a folder; expected a YAML file")
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise ConfigError(f"{what} {path} does not exist") from None
    except OSError as err:
        raise ConfigError(f"{what} {path} cannot be read: {err.strerror or err}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ConfigError(
            f"{what} {path} is not a text file (byte {err.start} is not UTF-8, {len(raw)} bytes); expected a YAML file"
        ) from None
    try:
        return yaml.load(text, Loader=UniqueKeyLoader)  # a SafeLoader
    except yaml.YAMLError as err:
        raise ConfigError(f"{what} {path} is not valid YAML: {yaml_problem(err)}") from None


def load_yaml(path: str | os.PathLike) -> dict[str, Any]:
    """Read a preset file into a dict with option names normalised to ``snake_case``."""
    path = Path(path)
    data = read_yaml(path)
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


_TRUE, _FALSE = ("true", "yes", "on", "1"), ("false", "no", "off", "0")


def _is_switch(action: argparse.Action) -> bool:
    """A flag that takes no value: ``store_true``, ``store_false``, ``--x/--no-x``."""
    if isinstance(action, argparse.BooleanOptionalAction):
        return True
    return action.nargs == 0 and isinstance(action.const, bool)


def _switch(action: argparse.Action, value: Any, preset: str) -> bool:
    """A preset's value of an on/off option: a YAML boolean, or the text true/yes/on/1, false/no/off/0."""
    if isinstance(value, bool):
        return value
    text = str(value).strip().lower() if isinstance(value, (str, int)) else None
    if text in _TRUE or text in _FALSE:
        return text in _TRUE
    raise ConfigError(f"preset {preset}: {action.dest}={value!r}: expected true or false")


def _typed(action: argparse.Action, value: Any, preset: str) -> Any:
    """A preset value converted and checked by its flag's type, as the same text on the command line would be:
    numbers by their :class:`~m2r.checks.Number`, texts (``type=str`` or a path) from text or a number,
    on/off options from a boolean (or true/false, yes/no, on/off), and a lone value of a list option as a list."""
    from m2r.checks import Number

    if value is None:
        return value
    if _is_switch(action):
        return _switch(action, value, preset)
    several = action.nargs in ("+", "*") or isinstance(action.nargs, int)
    if several and not isinstance(value, list) and not isinstance(value, dict):
        value = [value]  # ``modalities: visual`` is the list [visual], not the letters of 'visual'
    numeric = isinstance(action.type, Number) or action.type in (int, float)
    text = action.type is str or action.type is Path
    if not (numeric or text):
        return value
    items = value if several and isinstance(value, list) else [value]
    out = []
    for item in items:
        if text:
            if isinstance(item, bool) or not isinstance(item, (str, int, float)):
                kind = type(item).__name__
                raise ConfigError(f"preset {preset}: {action.dest}={value!r}: expected a text, got {kind} {item!r}")
            out.append(action.type(str(item)))
            continue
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


def save_effective_config(args: argparse.Namespace | dict[str, Any], out_dir: str | os.PathLike) -> Path:
    """Write ``config.yaml`` (the effective options) into ``out_dir`` and return its path."""
    values = args if isinstance(args, dict) else effective_config(args)
    path = Path(out_dir) / CONFIG_FILE
    atomic_write_text(path, yaml.safe_dump(values, sort_keys=True))
    return path
