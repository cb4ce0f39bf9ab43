"""``m2r finetune``: SAC/PPO on a task with frozen, fine-tuned or jointly trained (M2CURL) encoders.

    m2r finetune --config edge_follow_sac --algo m2curl_sac --seed 0
    m2r finetune --config edge_follow_sac --algo sac --mode frozen --encoder data/pretrain/edge/encoder.pt

The presets in ``rl/`` hold one family's settings (SAC or PPO) per task, shared by the method and its
baselines; ``--algo`` picks which. Rerun an interrupted run with the same command plus ``--resume``.
"""

from __future__ import annotations

import argparse

from m2r.cli.flags import add_settings_flags
from m2r.rl.settings import FinetuneSettings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """One flag per field of :class:`~m2r.rl.settings.FinetuneSettings`."""
    add_settings_flags(parser, FinetuneSettings)


def run(args: argparse.Namespace) -> int:
    from m2r.config import effective_config
    from m2r.rl.train import finetune

    cfg = effective_config(args)
    # a resume warns only about options the user set (flags, preset), not about defaults; its new steps
    # target comes from --steps alone, not from a preset's steps (which may differ from the run's own target)
    given = getattr(args, "_given", None)
    if given is not None and args.resume and "steps" in getattr(args, "_from_preset", ()):
        given = given - {"steps"}
    finetune(cfg, given=given)  # a FinetuneError (bad options) is one line from m2r.cli.main
    return 0


def outputs(args: argparse.Namespace) -> list:
    """The run folder (removed again if the run fails on bad input before it was made)."""
    from m2r.rl.build import resolve_mode
    from m2r.run_folder import default_run_dir

    if args.out:
        return [args.out]
    if not (args.env and args.algo):  # the run fails before it makes a folder
        return []
    settings = FinetuneSettings.from_args(args)
    return [default_run_dir({**settings.config(), "mode": resolve_mode(settings)})]
