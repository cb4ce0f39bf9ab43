"""Checked values: the argparse types of m2r's flags, and the same checks on config values.

``Number(int, 1)`` is a whole number >= 1; as an argparse ``type`` it parses and checks a flag,
and :meth:`Number.check` checks a value from a preset or a saved config. Errors say the value
and what was expected. :func:`parse_env_kwargs` reads ``--env-kwargs`` (``m2r collect``, ``m2r bench``).
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import yaml

from m2r.errors import InputError


def _fmt(x: float | None) -> str | None:
    if x is None:
        return None
    return str(int(x)) if float(x).is_integer() else f"{x:g}"


@dataclass(frozen=True)
class Number:
    """An int or float within ``[low, high]`` (``low_open``/``high_open`` exclude the bound)."""

    kind: type = int
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False

    @property
    def __name__(self) -> str:  # argparse names a type in some of its messages
        return self.describe()

    def describe(self) -> str:
        """``a whole number >= 1``, ``a number in [0, 1)``, ``a number > 0`` ..."""
        noun = "a whole number" if self.kind is int else "a number"
        lo, hi = _fmt(self.low), _fmt(self.high)
        if lo is not None and hi is not None:
            return f"{noun} in {'(' if self.low_open else '['}{lo}, {hi}{')' if self.high_open else ']'}"
        if lo is not None:
            return f"{noun} {'>' if self.low_open else '>='} {lo}"
        if hi is not None:
            return f"{noun} {'<' if self.high_open else '<='} {hi}"
        return noun

    def _in_range(self, x: float) -> bool:
        if not math.isfinite(x):
            return False
        if self.low is not None and (x < self.low or (self.low_open and x == self.low)):
            return False
        return not (self.high is not None and (x > self.high or (self.high_open and x == self.high)))

    def _ok(self, value: Any) -> bool:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return False
        if self.kind is int and not (isinstance(value, int) or (math.isfinite(value) and value.is_integer())):
            return False
        return self._in_range(float(value))

    def check(self, value: Any, name: str = "value") -> int | float:
        """``value`` as this kind when it is one and in range, else :class:`InputError` naming ``name``."""
        if not self._ok(value):
            raise InputError(f"{name}: expected {self.describe()}, got {value!r}")
        return self.kind(value)

    def parse(self, text: str) -> int | float:
        """A flag's text as a checked number (``1e3`` is a whole number; ``1.5`` is not)."""
        value: int | float | None = None
        try:
            value = int(text) if self.kind is int else float(text)
        except ValueError:
            try:
                value = float(text)
            except ValueError:
                value = None
        if value is None or not self._ok(value):
            raise InputError(f"expected {self.describe()}, got {text!r}")
        return self.kind(value)

    def __call__(self, text: str) -> int | float:
        try:
            return self.parse(str(text))
        except InputError as err:
            raise argparse.ArgumentTypeError(str(err)) from None


@dataclass(frozen=True)
class Check:
    """A check of a whole value that no range says: ``test(value)`` holds, else an error saying ``expected``."""

    test: Callable[[Any], bool]
    expected: str

    def check(self, value: Any, name: str = "value") -> Any:
        """``value`` when it passes, else :class:`InputError` naming ``name``, what was expected and what came."""
        if not self.test(value):
            raise InputError(f"{name}: expected {self.expected}, got {value!r}")
        return value


POSITIVE_INT = Number(int, 1)
COUNT = Number(int, 0)  # zero allowed
SEED = Number(int, 0, 2**32 - 1)  # numpy and Lightning take seeds in this range
THREADS = Number(int, 1, 1024)
POSITIVE = Number(float, 0, low_open=True)
NON_NEGATIVE = Number(float, 0)
UNIT = Number(float, 0, 1)
FRACTION = Number(float, 0, 1, high_open=True)  # a held-out fraction: 0 (none) up to, not including, 1
OPEN_FRACTION = Number(float, 0, 1, low_open=True, high_open=True)
WIDTH = Number(int, 1, 65_536)  # layer sizes: a typo of 1e9 would ask for terabytes


def check_values(values: dict[str, Any], spec: dict[str, Number], flag_style: bool = True) -> None:
    """Check the ``spec`` keys of ``values`` (``None`` means unset and passes); errors name the flag."""
    for key, number in spec.items():
        value = values.get(key)
        if value is not None:
            name = f"--{key.replace('_', '-')}" if flag_style else key
            number.check(value, name)


def parse_env_kwargs(value: Any) -> dict[str, Any]:
    """``--env-kwargs``: a mapping (from a preset), a JSON object, or ``key=value`` pairs (YAML values)."""
    if value is None or value == "":
        return {}
    if isinstance(value, dict):
        return dict(value)
    text = str(value).strip()
    if text.startswith("{"):
        try:
            out = json.loads(text)
        except json.JSONDecodeError as err:
            raise InputError(f"--env-kwargs is not valid JSON: {err}") from None
        if not isinstance(out, dict):
            raise InputError(f"--env-kwargs: expected a JSON object, got {type(out).__name__} {text!r}")
        return out
    out = {}
    for item in text.replace(",", " ").split():
        key, sep, raw = item.partition("=")
        if not sep or not key:
            raise InputError(f"--env-kwargs: {item!r} is not key=value")
        out[key] = yaml.safe_load(raw)
    return out


def env_kwargs_of(args: Any) -> dict[str, Any]:
    """The env kwargs of ``--env-kwargs``, ``--obs-mode`` and ``--image-size`` (the last two win), of parsed flags
    or of settings with those fields."""
    kwargs = parse_env_kwargs(args.env_kwargs)
    if args.obs_mode is not None:
        kwargs["obs_mode"] = args.obs_mode
    if args.image_size is not None:
        kwargs["image_size"] = args.image_size
    return kwargs
