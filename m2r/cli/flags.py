"""Flags that several commands share (light: building parsers imports no torch)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from typing import Any

from m2r.settings import LAMBDA_KEYS, TERMS, default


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
