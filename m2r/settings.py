"""The M2CURL settings, and what every stage's settings share; light to import (no torch).

:class:`M2CURLSettings` is the one object the loss's settings travel in, from the command line to
:class:`m2r.pretrain.M2CURLModule` or an RL algorithm, to :class:`m2r.nn.M2CURL` and
:class:`m2r.losses.M2CURLLoss`. Files store it flat (``lambda_vv``, ..., ``temperature``, ``beta``: see
:meth:`M2CURLSettings.flat`), as config.yaml, presets and checkpoints always have.

A stage's settings (``m2r collect``, ``pretrain``, ``finetune``, ...) are one dataclass of
:class:`StageSettings` whose fields are declared with :func:`option`: the field's type, default, help and
checks are the command's flag (:func:`m2r.cli.flags.add_settings_flags`), a preset's keys and the run's
``config.yaml``, so that a new setting is one field.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, TypeVar

from m2r.errors import InputError

# term -> (query modality, key modality); see m2r.losses
TERMS: dict[str, tuple[str, str]] = {
    "vv": ("visual", "visual"),
    "tt": ("tactile", "tactile"),
    "vt": ("visual", "tactile"),
    "tv": ("tactile", "visual"),
}
LAMBDA_KEYS = tuple(f"lambda_{t}" for t in TERMS)  # how files store the λ of each term
DEFAULT_LAMBDA = 1.0  # the paper's weight of every term

# Options renamed since files were written: old key -> today's (presets, config.yaml, checkpoints).
RENAMED = {
    "crop_padding": "shift_padding",  # m2r pretrain
    "tactile_crop_padding": "tactile_shift_padding",
    "aug_padding": "shift_padding",  # m2r finetune
    "tactile_aug_padding": "tactile_shift_padding",
}


def upgrade_keys(values: Mapping[str, Any]) -> dict[str, Any]:
    """``values`` with keys of :data:`RENAMED` under today's names (a today's key, when both are there, wins)."""
    out = dict(values)
    for old, new in RENAMED.items():
        if old in out:
            value = out.pop(old)
            out.setdefault(new, value)
    return out


@dataclass(frozen=True)
class M2CURLSettings:
    """The loss L_MM and its model: λ per term of :data:`TERMS`, InfoNCE temperature, EMA α, head sizes, and β.

    ``beta`` weighs L_MM against the RL loss (joint RL only; pretraining has L_MM alone). The defaults
    are the paper's SAC settings and the one default of each of these settings; an RL family that differs
    (PPO's β and temperature) says so in its :data:`m2r.rl.algorithms.FAMILIES` entry.
    """

    lambdas: Mapping[str, float] = field(default_factory=lambda: dict.fromkeys(TERMS, DEFAULT_LAMBDA))
    temperature: float = 0.1
    momentum: float = 0.99
    proj_dim: int = 128
    hidden_dim: int = 2048
    beta: float = 0.1

    def __post_init__(self) -> None:
        unknown = sorted(set(self.lambdas) - set(TERMS))
        if unknown:
            raise InputError(f"M2CURL λ of unknown term(s) {unknown}; the terms are {list(TERMS)}")
        lambdas = {t: float(self.lambdas.get(t, DEFAULT_LAMBDA)) for t in TERMS}
        object.__setattr__(self, "lambdas", lambdas)
        for name, kind in (("temperature", float), ("momentum", float), ("beta", float), ("proj_dim", int),
                           ("hidden_dim", int)):  # fmt: skip
            object.__setattr__(self, name, kind(getattr(self, name)))
        if self.temperature <= 0:
            raise InputError(f"temperature must be positive, got {self.temperature}")
        if not 0.0 <= self.momentum <= 1.0:
            raise InputError(f"momentum must be in [0, 1], got {self.momentum}")

    def flat(self, beta: bool = True) -> dict[str, Any]:
        """The settings as files store them: ``lambda_vv`` ... ``lambda_tv``, ``temperature``, ``momentum``,
        ``proj_dim``, ``hidden_dim`` and (``beta=True``) ``beta``."""
        out: dict[str, Any] = {"beta": self.beta} if beta else {}
        out |= {"temperature": self.temperature, "momentum": self.momentum}
        out |= {key: self.lambdas[t] for key, t in zip(LAMBDA_KEYS, TERMS)}
        return out | {"proj_dim": self.proj_dim, "hidden_dim": self.hidden_dim}

    @classmethod
    def from_flat(cls, values: Mapping[str, Any], strict: bool = False) -> M2CURLSettings:
        """The settings from flat keys (config.yaml, checkpoint hyperparameters); missing or ``None`` ones
        take the defaults. ``strict``: a key that is no setting raises (else it is ignored)."""
        known = {"beta", "temperature", "momentum", "proj_dim", "hidden_dim", *LAMBDA_KEYS}
        unknown = sorted(set(values) - known)
        if strict and unknown:
            raise InputError(f"unknown M2CURL setting(s) {unknown}; known: {sorted(known)}")
        given = {k: v for k, v in values.items() if k in known and v is not None}
        lambdas = {t: given.pop(key) for key, t in zip(LAMBDA_KEYS, TERMS) if key in given}
        return cls(lambdas=lambdas, **given)

    @classmethod
    def coerce(cls, value: M2CURLSettings | Mapping[str, Any] | None) -> M2CURLSettings:
        """Settings from settings, flat keys (unknown ones raise) or ``None`` (the defaults)."""
        if isinstance(value, cls):
            return value
        return cls.from_flat(value or {}, strict=True)


T = TypeVar("T")
S = TypeVar("S", bound="StageSettings")


def option(default: Any = dataclasses.MISSING, *, help: str | None = None, **keywords: Any) -> Any:
    """A settings field and its command-line flag (:func:`m2r.cli.flags.add_settings_flags`).

    ``default``: the setting's default (a list or dict is copied for each object; none: required).
    ``help``: the flag's help. ``keywords`` are argparse's (``type``, ``choices``, ``nargs``, ``metavar``,
    ``action``, ``const``, ``required``) where the field's type does not say them,
    and m2r's: ``check`` (what :meth:`StageSettings.validate` checks the value with, e.g. a
    :class:`~m2r.checks.Number`; by default a ``type`` that is one), ``group`` (the title of the argument
    group this field starts: it and the fields after it), ``renamed`` (old flag names, hidden from
    ``--help``), ``flag`` (the flag's name, default ``--field-name``), ``positional`` and ``cli=False``
    (no flag: set from Python or files only).
    """
    meta = {"help": help, **keywords}
    if isinstance(default, (list, dict, set)):
        return field(default_factory=lambda: type(default)(default), metadata=meta)
    return field(default=default, metadata=meta)


def lambda_option(term: str, **keywords: Any) -> Any:
    """The ``lambda_<term>`` field of a stage's settings: the weight of one InfoNCE term of L_MM (0 drops it),
    default :data:`DEFAULT_LAMBDA`; ``keywords``: as :func:`option`'s."""
    query, keys = TERMS[term]
    text = f"weight of L_{term.upper()} ({query} queries, {keys} keys; 0 drops it)"
    return option(DEFAULT_LAMBDA, help=text, **keywords)


class StageSettings:
    """What the settings dataclass of every stage shares: built from options, flags or a ``config.yaml``
    (:meth:`from_config`, :meth:`from_args`), checked (:meth:`validate`) and saved (:meth:`config`)."""

    STAGE: ClassVar[str] = "m2r"  # the command, in messages

    @classmethod
    def from_config(cls: type[S], values: Mapping[str, Any]) -> S:
        """Settings from options or a saved ``config.yaml`` (older key names accepted; missing: defaults)."""
        return settings_from(cls, values, cls.STAGE)

    @classmethod
    def from_args(cls: type[S], args: Any) -> S:
        """Settings from parsed flags (an ``argparse.Namespace``, with a preset's values): its settings' fields."""
        values = dict(args) if isinstance(args, Mapping) else vars(args)
        names = {f.name for f in dataclasses.fields(cls)}
        return cls.from_config({k: v for k, v in values.items() if k in names})

    @classmethod
    def coerce(cls: type[S], value: StageSettings | Mapping[str, Any]) -> S:
        """``value`` when it is settings of this class, else settings from its options (:meth:`from_config`)."""
        return value if isinstance(value, cls) else cls.from_config(value)  # type: ignore[arg-type]

    def config(self) -> dict[str, Any]:
        """The options as a plain dict (what ``config.yaml`` holds)."""
        return dataclasses.asdict(self)  # type: ignore[call-overload]

    def saved(self) -> dict[str, Any]:
        """What the run's ``config.yaml`` holds: the options, less how this command treated the run folder."""
        return {k: v for k, v in self.config().items() if k not in ("resume", "overwrite")}

    def validate(self: S) -> S:
        """The settings, when every field's value passes its check (see :func:`check_fields`)."""
        check_fields(type(self), {f.name: getattr(self, f.name) for f in dataclasses.fields(self)})  # no copies
        return self


def flag_name(f: dataclasses.Field) -> str:
    """The command-line flag of a settings field: ``--frame-stack`` (its ``flag`` when it has one)."""
    return f.metadata.get("flag") or "--" + f.name.replace("_", "-")


def check_fields(cls: type, values: Mapping[str, Any]) -> None:
    """Check ``values`` by the fields of settings dataclass ``cls``: each against its ``check`` (or a checking
    ``type``) and ``choices``; ``None`` is unset and passes. One :class:`~m2r.errors.InputError` names every
    bad field: flag, expected, got."""
    errors = []
    for f in dataclasses.fields(cls):
        if values.get(f.name) is None:
            continue
        value, name = values[f.name], flag_name(f)
        checker = f.metadata.get("check", f.metadata.get("type"))
        whole = getattr(checker, "expected", None) is not None  # a m2r.checks.Check: of the whole value
        items = value if isinstance(value, (list, tuple)) and not whole else [value]  # several values: each one
        try:
            for item in items:
                if hasattr(checker, "check"):
                    checker.check(item, name)
                choices = f.metadata.get("choices")
                if choices is not None and item not in choices:
                    raise InputError(f"{name}: expected one of {', '.join(map(str, choices))}, got {item!r}")
        except InputError as err:
            errors.append(str(err))
    if errors:
        raise InputError("; ".join(errors))


def settings_from(cls: type[T], values: Mapping[str, Any], what: str) -> T:
    """A stage's settings dataclass from option values (old key names upgraded); unknown or missing
    required options raise :class:`~m2r.errors.InputError` naming them."""
    values = upgrade_keys({str(k).replace("-", "_"): v for k, v in values.items()})
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - names)
    if unknown:
        raise InputError(f"unknown {what} option(s) {', '.join(unknown)} (remove them, or rename them to today's "
                         f"options); known: {', '.join(sorted(names))}")  # fmt: skip
    required = [f.name for f in dataclasses.fields(cls) if _required(f) and f.name not in values]
    if required:
        raise InputError(f"{what} needs option(s) {', '.join(required)}")
    for f in dataclasses.fields(cls):
        if f.name in values:
            values[f.name] = _of_kind(f, values[f.name], what)
    return cls(**values)


# the annotations whose values are checked by their kind (numbers have their ranges: m2r.checks)
_KINDS: dict[str, tuple[str, Any]] = {
    "bool": ("true or false", lambda v: isinstance(v, bool)),
    "str": ("a text", lambda v: isinstance(v, (str, os.PathLike))),
    "str | None": ("a text", lambda v: v is None or isinstance(v, (str, os.PathLike))),
    "list[str]": ("a list of texts", lambda v: isinstance(v, (list, tuple)) and all(isinstance(x, str) for x in v)),
    "str | list[str]": (
        "a text or a list of texts",
        lambda v: (
            isinstance(v, (str, os.PathLike))
            or (isinstance(v, (list, tuple)) and all(isinstance(x, (str, os.PathLike)) for x in v))
        ),
    ),
    "dict[str, Any] | None": ("a mapping", lambda v: v is None or isinstance(v, Mapping)),
}


def _of_kind(f: dataclasses.Field, value: Any, what: str) -> Any:
    """A bool, text, list-of-texts or mapping option's value checked to be one (``'false'`` as a text is not
    false): a number for a text is its text, a lone text for a list of texts is that list."""
    kind = _KINDS.get(str(f.type))
    if kind is None:
        return value
    if kind[0].startswith("a text") and isinstance(value, (int, float)) and not isinstance(value, bool):
        value = str(value)
    if kind[0] == "a list of texts" and isinstance(value, str):
        value = [value]
    if not kind[1](value):
        raise InputError(f"{what} option {f.name}: expected {kind[0]}, got {type(value).__name__} {value!r}")
    return value


def _required(f: dataclasses.Field) -> bool:
    return f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING


def as_text(settings: Any, *names: str) -> None:
    """Path options of a settings dataclass as text (config.yaml and weights-only checkpoints hold them)."""
    for name in names:
        value = getattr(settings, name)
        if isinstance(value, os.PathLike):
            object.__setattr__(settings, name, os.fspath(value))


def default(cls: type, name: str) -> Any:
    """The default of option ``name`` of a settings dataclass (what the CLI's flag defaults to)."""
    f = next(f for f in dataclasses.fields(cls) if f.name == name)
    return f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
