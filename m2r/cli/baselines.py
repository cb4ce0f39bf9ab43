"""``m2r baselines``: measure a task's reference returns (zero action, scripted expert) for the score.

    m2r baselines                          # print the committed table
    m2r baselines --env m2r/EdgeFollow-v0  # measure one task and store it in the table

The expert-normalised score of a return R is (R - R_zero) / (R_expert - R_zero) (:mod:`m2r.scores`).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

from m2r.checks import POSITIVE_INT, SEED
from m2r.cli.flags import add_settings_flags
from m2r.errors import InputError
from m2r.settings import StageSettings, option


@dataclass(kw_only=True)
class BaselinesSettings(StageSettings):
    """Everything ``m2r baselines`` takes (see its ``--help``)."""

    STAGE = "baselines"

    env: list[str] | None = option(None, action="append", help="task id to measure (repeatable); none: print the "
                                   "table")  # fmt: skip
    episodes: int | None = option(None, type=POSITIVE_INT, help="episodes per policy (default 20)")
    seed: int | None = option(None, type=SEED, help="first episode seed (default 777000)")
    table: Path | None = option(None, help="table to update (default: the one m2r ships)")
    dry_run: bool = option(False, action="store_true", help="measure and print, but do not store")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """One flag per field of :class:`BaselinesSettings`."""
    add_settings_flags(parser, BaselinesSettings)


def run(args: argparse.Namespace) -> int:
    import m2r.envs
    from m2r import scores

    args = BaselinesSettings.from_args(args)  # the command's settings, by the names of its flags
    table_path = args.table or scores.REFERENCE_FILE
    for env_id in args.env or []:  # every name before the first measurement
        if env_id not in m2r.envs.TASKS:
            raise InputError(f"--env {env_id}: unknown task; m2r's tasks: {', '.join(m2r.envs.TASKS)}")
    measured = {}
    for env_id in args.env or []:
        measured[env_id] = scores.measure_reference(
            env_id, args.episodes or scores.REFERENCE_EPISODES,
            scores.REFERENCE_SEED if args.seed is None else args.seed,
        )  # fmt: skip
    if measured and not args.dry_run:
        scores.write_reference_table(measured, table_path)
    table = {**scores.reference_table(table_path), **measured}
    print(f"{'env':28s} {'R_zero':>10s} {'R_expert':>10s} {'episodes':>8s}")
    for env_id, e in sorted(table.items()):
        print(f"{env_id:28s} {e['zero']:10.2f} {e['expert']:10.2f} {e['episodes']:8d}")
    if measured and not args.dry_run:
        print(f"stored in {table_path}")
    print("score = (R - R_zero) / (R_expert - R_zero)")
    return 0
