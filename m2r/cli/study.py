"""``m2r study``: run a whole experiment grid from a study file, resume it, report it (docs/studies.md).

    m2r study run studies/smoke.yaml --workers 2        # every job not done yet, in dependency order
    m2r study run studies/smoke.yaml --dry-run          # the plan: each job done / partial / missing, and its cost
    m2r study status studies/smoke.yaml                 # the same table, with each job's progress
    m2r study run studies/paper.yaml --backend ray --address auto   # the same jobs as Ray tasks
    m2r study report studies/smoke.yaml                 # tables (Markdown, CSV) and curves (PNG)

Jobs run the real stage commands (``m2r collect``, ``m2r pretrain``, ``m2r finetune``) in the study folder
(the file's ``out``, relative to it, else ``data/studies/<name>``); rerunning the same command finishes an
interrupted study, and a finished one reruns as a no-op.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from m2r.checks import POSITIVE_INT

STAGE_COMMANDS = ("collect", "pretrain", "finetune", "probe")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    run = sub.add_parser(
        "run",
        help="run every job of the study that is not done",
        description="run every job of "
        "the study that is not done, in dependency order; rerun to continue an interrupted study",
    )
    run.add_argument("--trust-env-module", dest="_trust_env_module", action="store_true",
                     help="import the modules of module:EnvId envs that the study file names: this RUNS THEIR CODE, "
                     "so only for a study file you trust as much as a program")  # fmt: skip
    status = sub.add_parser(
        "status",
        help="each job's state and progress",
        description="each job's state (done, running, partial, missing, conflict), progress and estimated time left",
    )
    report = sub.add_parser(
        "report",
        help="the study's tables and learning curves",
        description="the study's tables (Markdown, CSV) and learning curves (PNG)",
    )
    for p in (run, status, report):
        p.add_argument("file", metavar="FILE", help="study file (YAML)")
        p.add_argument(
            "--out",
            type=Path,
            default=None,
            help="study folder (default: the study file's out, relative to the file, else data/studies/<study name>)",
        )
    for p in (run, status):
        p.add_argument(
            "--only",
            nargs="+",
            metavar="NAME",
            default=None,
            help="only these datasets, encoders, run grids or probe grids of the file (datasets/NAME, encoders/NAME, "
            "runs/GRID, probes/GRID where a name is used twice), and the jobs they need",
        )
    run.add_argument(
        "--workers",
        type=POSITIVE_INT,
        default=None,
        help="jobs at a time on the local backend (default: usable CPUs ÷ the study's threads per job)",
    )
    run.add_argument(
        "--backend",
        choices=("local", "ray"),
        default="local",
        help="local: a process pool on this machine; ray: Ray tasks (pip install 'm2r[ray]')",
    )
    run.add_argument(
        "--address",
        default=None,
        help="--backend ray: the cluster to join (auto: the one this "
        "machine is part of; default: RAY_ADDRESS, else a local Ray)",
    )
    run.add_argument("--dry-run", action="store_true", help="print the plan and cost estimate; run nothing")


def outputs(args: argparse.Namespace) -> list:
    """Nothing to remove on an input error: a study's folder holds finished work."""
    return []


def stage_parsers() -> dict[str, argparse.ArgumentParser]:
    """The parsers of ``m2r collect``, ``pretrain``, ``finetune`` and ``probe``: what a study file may set."""
    from m2r.cli import build_parser
    from m2r.config import _subparser

    parser = build_parser()
    return {name: _subparser(parser, name) for name in STAGE_COMMANDS}


def run(args: argparse.Namespace) -> int:
    from m2r.study import load_study

    study = load_study(args.file, stage_parsers(), out=args.out)
    if args.action == "report":
        from m2r.study.report import write_study_report

        paths = write_study_report(study)
        print("wrote:")
        for path in paths:
            print(f"  {path}")
        return 0
    from m2r.study.runner import default_workers, run_study, select_jobs, show_plan

    if args.only:
        study = select_jobs(study, args.only)
    if args.action == "status":
        show_plan(study, default_workers(study))
        return 0
    if args.address and args.backend != "ray":
        from m2r.study import StudyError

        raise StudyError("--address is for --backend ray")
    try:
        return run_study(study, args.workers, args.backend, args.address, args.dry_run)
    except KeyboardInterrupt:
        print("m2r study: interrupted; rerun the same command to continue where it stopped", flush=True)
        return 130
