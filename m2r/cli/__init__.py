"""The ``m2r`` command line: one module per subcommand, imported only when used."""

from __future__ import annotations

import argparse
import contextlib
import importlib
import importlib.util
import os
import shutil
import sys
import traceback
import warnings
from collections.abc import Iterator, Sequence
from pathlib import Path
from types import ModuleType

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
    "presets": ("m2r.cli.presets", "list the presets shipped with m2r, or print one (m2r presets show NAME)"),
    "export": ("m2r.cli.export", "write an encoder as a shareable folder: config.json, model.safetensors, README.md"),
    "quickstart": ("m2r.cli.quickstart", "collect -> pretrain -> finetune -> report, tiny scale"),
    "study": ("m2r.cli.study", "a study file's whole experiment grid: run (and resume), status, report"),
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
    parser.add_argument("--debug", action="store_true", help="show the traceback of an error (as M2R_DEBUG=1 does)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, helptext) in _available().items():
        p = sub.add_parser(name, help=helptext, description=helptext)
        p.set_defaults(_module=module)
        p.add_argument("--config", metavar="PRESET", help="a shipped preset's name (m2r presets) or a YAML file "
                       "of these options; flags override it")  # fmt: skip
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show the traceback of an error")
        importlib.import_module(module).add_arguments(p)
        if "--env" in p._option_string_actions or name == "eval":  # commands that build an env
            p.add_argument("--trust-env-module", dest="_trust_env_module", action="store_true",
                           help="import the module of a module:EnvId env that a file (a preset, a run's config.yaml) "
                           "names: this RUNS ITS CODE, so only for files you trust as much as a program; a module "
                           "named by --env on the command line needs no flag")  # fmt: skip
    return parser


def _command_name(argv: Sequence[str]) -> str | None:
    return next((a for a in argv if a in SUBCOMMANDS), None)


def _new_outputs(module: ModuleType, args: argparse.Namespace) -> list[Path]:
    """The outputs a command would create that do not exist yet: the topmost missing folder of each.

    A module may say what it writes with ``outputs(args)``; otherwise its ``--out``.
    """
    outputs = getattr(module, "outputs", None)
    try:
        paths = outputs(args) if outputs is not None else [getattr(args, "out", None)]
    except Exception:  # a bad option: the command itself reports it
        paths = []
    new = []
    for p in paths:
        if p is None or str(p) == "":
            continue
        top = Path(p).absolute()
        if top.exists() or top.is_symlink():
            continue
        while top.parent != top and not top.parent.exists():
            top = top.parent
        new.append(top)
    return new


def _remove(paths: Sequence[Path]) -> None:
    """Remove what a failed command created (only paths that did not exist before it started)."""
    for path in paths:
        with contextlib.suppress(OSError):
            if path.is_dir() and not path.is_symlink():
                shutil.rmtree(path)
            else:
                path.unlink(missing_ok=True)


@contextlib.contextmanager
def _one_line_warnings(command: str) -> Iterator[None]:
    """m2r's own warnings as ``m2r <command>: warning: ...`` lines on stderr; others as Python prints them."""
    from m2r.errors import M2RWarning

    default = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, M2RWarning):
            print(f"m2r {command}: warning: {message}", file=sys.stderr)
        else:
            default(message, category, filename, lineno, file, line)

    warnings.showwarning = show
    try:
        yield
    finally:
        warnings.showwarning = default


def _fail(command: str, err: BaseException, created: Sequence[Path]) -> int:
    """Print an input error on one line (and its traceback when debugging); returns exit code 2."""
    from m2r.errors import debug_enabled, is_full_disk, one_line
    from m2r.run_folder import FolderInUse

    if debug_enabled():
        traceback.print_exception(err)
    message = one_line(err)
    if is_full_disk(err):  # work done before the disk filled up is kept, to be resumed
        message += "; what was written is kept: rerun with --resume once there is space"
    elif not isinstance(err, FolderInUse):  # another process's run folder (made while this one started)
        _remove(created)
    print(f"m2r {command}: error: {message}", file=sys.stderr)
    return 2


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``m2r`` console script.

    Errors caused by input (see :func:`m2r.errors.is_input_error`) end as one line
    ``m2r <command>: error: ...`` with exit code 2, and what the command had created is removed;
    ``--debug`` or ``M2R_DEBUG=1`` also prints the traceback.
    """
    from m2r.config import ConfigError, apply_preset
    from m2r.errors import Interrupted, is_input_error

    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    if not argv:
        parser.print_help()
        return 0
    prog = " ".join(filter(None, ("m2r", _command_name(argv))))
    try:
        args = apply_preset(parser, argv)
    except ConfigError as err:
        parser.exit(2, f"{prog}: error: {err}\n")
    if getattr(args, "_module", None) is None:
        parser.print_help()
        return 0
    module = importlib.import_module(args._module)
    created = _new_outputs(module, args)
    with _one_line_warnings(args.command), _debug(args.debug), _env_modules(args):
        try:
            _check_preset_env(args)
            result = module.run(args)
        except Interrupted as err:  # stopped by a signal: what it saved is kept, to resume
            print(f"m2r {args.command}: interrupted: {err}", file=sys.stderr)
            return err.code
        except Exception as err:
            if not is_input_error(err):
                raise
            return _fail(args.command, err, created)
    return int(result or 0)


def _named_envs(args: argparse.Namespace) -> list[str]:
    env = getattr(args, "env", None)
    return [e for e in (env if isinstance(env, list) else [env]) if isinstance(e, str)]


def _env_modules(args: argparse.Namespace) -> contextlib.AbstractContextManager[None]:
    """The env modules this command may import: those of ``--env`` given on the command line (not by a preset),
    or all with ``--trust-env-module`` (:func:`m2r.tasks.trusting`)."""
    from m2r.tasks import trusting

    on_command_line = "env" in getattr(args, "_given", set()) - getattr(args, "_from_preset", set())
    named = _named_envs(args) if on_command_line else []
    return trusting(*named, all_modules=getattr(args, "_trust_env_module", False))


def _check_preset_env(args: argparse.Namespace) -> None:
    """A preset's ``env: module:EnvId`` is refused unless trusted (so the message names the preset)."""
    from m2r.tasks import check_env_module

    if "env" in getattr(args, "_from_preset", set()):
        for env in _named_envs(args):
            check_env_module(env, f"preset {args.config}")


@contextlib.contextmanager
def _debug(on: bool) -> Iterator[None]:
    """``--debug``: M2R_DEBUG=1 for this command (worker processes see it too), as it was afterwards."""
    from m2r.errors import DEBUG_ENV

    before = os.environ.get(DEBUG_ENV)
    if on:
        os.environ[DEBUG_ENV] = "1"
    try:
        yield
    finally:
        if on and before is None:
            os.environ.pop(DEBUG_ENV, None)
        elif on:
            os.environ[DEBUG_ENV] = before


if __name__ == "__main__":
    sys.exit(main())
