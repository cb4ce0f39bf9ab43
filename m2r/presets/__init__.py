"""The presets that ship with m2r, found by name from any working directory.

A preset is a YAML file of a command's options (``m2r <command> --config NAME``). They are package
data, one folder per stage: ``collect/`` for ``m2r collect``, ``pretrain/`` for ``m2r pretrain`` and
``rl/`` for ``m2r finetune``. ``--config`` takes a path to a file, or a shipped preset's name, with or
without its folder and ``.yaml`` (``edge_follow_sac``, ``rl/edge_follow_sac.yaml``).
"""

from __future__ import annotations

import difflib
import os
from dataclasses import dataclass
from pathlib import Path

PRESETS_DIR = Path(__file__).resolve().parent

# command -> the folder of its presets
STAGES: dict[str, str] = {"collect": "collect", "pretrain": "pretrain", "finetune": "rl"}
SUFFIX = ".yaml"


@dataclass(frozen=True)
class Preset:
    """One shipped preset: its name, the folder (stage) it lives in, its file and first comment line."""

    name: str
    stage: str
    path: Path

    @property
    def command(self) -> str:
        """The ``m2r`` command that takes it."""
        return next(c for c, s in STAGES.items() if s == self.stage)

    @property
    def description(self) -> str:
        """The first comment line of the file (without ``#``), or an empty string."""
        for line in self.path.read_text().splitlines():
            text = line.strip()
            if not text.startswith("#"):
                break
            text = text.lstrip("#").strip()
            if text:
                return text
        return ""


def shipped_presets(stage: str | None = None) -> list[Preset]:
    """Every shipped preset (of one stage folder, when given), sorted by stage and name."""
    stages = [stage] if stage else sorted(set(STAGES.values()))
    return [Preset(path.stem, s, path) for s in stages for path in sorted((PRESETS_DIR / s).glob(f"*{SUFFIX}"))]


class PresetNotFound(LookupError):
    """``--config`` names neither a file nor a shipped preset."""


def _key(value: str) -> tuple[str | None, str] | None:
    """``rl/edge_follow_sac.yaml`` -> (``rl``, ``edge_follow_sac``); ``default`` -> (None, ``default``).

    None for any other path (``my/default.yaml``): a path names a file, never a shipped preset.
    """
    parts = Path(value).parts
    if len(parts) == 1:
        return None, parts[0].removesuffix(SUFFIX)
    if len(parts) == 2 and parts[0] in STAGES.values():
        return parts[0], parts[1].removesuffix(SUFFIX)
    return None


def find_preset(value: str | os.PathLike, command: str | None = None) -> Path:
    """The file ``--config value`` means for ``m2r <command>``: a path that exists, else a shipped preset.

    A shipped preset is matched by name in the command's folder first, then in the others; a value
    that matches nothing raises :class:`PresetNotFound` naming the closest names.
    """
    path = Path(value)
    if path.exists():
        return path
    key = _key(str(value))
    if key is None:
        raise PresetNotFound(f"preset {value} does not exist")
    stage, name = key
    own = STAGES.get(command or "")
    order = [stage] if stage else [s for s in [own, *sorted(set(STAGES.values()))] if s]
    for s in dict.fromkeys(order):
        candidate = PRESETS_DIR / s / f"{name}{SUFFIX}"
        if candidate.is_file():
            return candidate
    names = [p.name for p in shipped_presets(own)] or [p.name for p in shipped_presets()]
    close = difflib.get_close_matches(name, names, n=3, cutoff=0.5)
    hint = f"; close matches: {', '.join(close)}" if close else f"; shipped: {', '.join(names)}"
    raise PresetNotFound(f"preset {value} does not exist: no such file and no shipped preset of that name{hint} "
                         f"(`m2r presets` lists them)")  # fmt: skip


def preset_name(path: str | os.PathLike) -> str | None:
    """The shipped preset's name when ``path`` is one of them (for run configs and messages), else None."""
    resolved = Path(path).resolve()
    for preset in shipped_presets():
        if preset.path.resolve() == resolved:
            return preset.name
    return None
