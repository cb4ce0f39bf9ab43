"""``m2r presets``: the presets shipped with m2r, by name; ``m2r presets show NAME`` prints one.

m2r presets                          # name, command and description of each
m2r presets show edge_follow_sac     # the YAML, ready to copy and edit
m2r finetune --config edge_follow_sac --steps 300
"""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("action", nargs="?", choices=("list", "show"), default="list", help="list (default) or show")
    parser.add_argument("name", nargs="?", help="show: the preset's name (or stage/name)")


def run(args: argparse.Namespace) -> int:
    from m2r.config import resolve_preset
    from m2r.errors import InputError
    from m2r.presets import shipped_presets

    if args.action == "show":
        if not args.name:
            raise InputError("m2r presets show NAME: expected a preset's name (m2r presets lists them)")
        path = resolve_preset(args.name)
        print(path.read_text(), end="")
        return 0
    presets = shipped_presets()
    width = max(len(p.name) for p in presets)
    print(f"{'preset':<{width}}  {'command':<12}  description")
    for p in presets:
        print(f"{p.name:<{width}}  {'m2r ' + p.command:<12}  {p.description}")
    print("\nuse one with `m2r <command> --config NAME`; print it with `m2r presets show NAME`")
    return 0
