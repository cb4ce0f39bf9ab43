"""The ``m2r`` command line: one module per subcommand, imported only when used."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

# name -> (module, one-line help). Each module defines ``add_arguments(parser)`` and ``run(args)``.
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "render": ("m2r.cli.render", "render an expert episode of a task (visual | tactile) to PNG or GIF"),
    "collect": ("m2r.cli.collect", "collect rollouts from a task into an HDF5 dataset"),
    "info": ("m2r.cli.info", "summarise an HDF5 rollout dataset"),
    "pretrain": ("m2r.cli.pretrain", "pretrain the M2CURL encoders on a dataset (Lightning)"),
    "probe": ("m2r.cli.probe", "linear probe: frozen encoder features -> privileged state"),
    "finetune": ("m2r.cli.finetune", "train SAC/PPO on a task, with pretrained or joint encoders"),
    "eval": ("m2r.cli.evaluate", "evaluate a trained SB3 model"),
    "baselines": ("m2r.cli.baselines", "reference returns (zero action, expert) behind the expert-normalised score"),
    "report": ("m2r.cli.report", "tables and learning curves from run folders"),
    "quickstart": ("m2r.cli.quickstart", "collect -> pretrain -> finetune -> report, tiny scale"),
    "bench": ("m2r.cli.bench", "benchmarks: env | data | pretrain | rl"),
}


def _available() -> dict[str, tuple[str, str]]:
    found = {}
    for name, (module, helptext) in SUBCOMMANDS.items():
        if importlib.util.find_spec(module) is not None:
            found[name] = (module, helptext)
    return found


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every installed subcommand."""
    from m2r import __version__

    parser = argparse.ArgumentParser(prog="m2r", description="Visuotactile RL with M2CURL.")
    parser.add_argument("--version", action="version", version=f"m2r {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, helptext) in _available().items():
        p = sub.add_parser(name, help=helptext, description=helptext)
        p.set_defaults(_module=module)
        p.add_argument("--config", metavar="YAML", help="preset file of these options; flags override it")
        importlib.import_module(module).add_arguments(p)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``m2r`` console script."""
    from m2r.config import ConfigError, apply_preset

    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    if not argv:
        parser.print_help()
        return 0
    try:
        args = apply_preset(parser, argv)
    except ConfigError as err:
        parser.exit(2, f"m2r: error: {err}\n")
    if getattr(args, "_module", None) is None:
        parser.print_help()
        return 0
    result = importlib.import_module(args._module).run(args)
    return int(result or 0)


if __name__ == "__main__":
    sys.exit(main())
