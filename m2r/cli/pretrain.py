"""``m2r pretrain``: M2CURL pretraining on an HDF5 rollout dataset with Lightning.

    m2r pretrain --config default --data data/edge.h5 --out data/pretrain/edge --max-steps 5000

The run folder holds ``config.yaml`` (the effective options), ``checkpoints/`` (Lightning's, with
``last.ckpt``), ``tensorboard/`` and ``csv/`` logs, ``encoder.pt`` (the m2r encoder export that
:func:`m2r.load_encoder` reads) and ``summary.json`` (final validation metrics).
``--resume`` continues from ``<out>/checkpoints/last.ckpt`` (or a given ``.ckpt``): the step count,
optimizer, scheduler and momentum state; the model and data options then come from the checkpoint
(config.yaml records them, and a flag that would change one gets a warning), and the options not given
(``--data``, ``--max-steps``, ...) from the run's config.yaml: ``m2r pretrain --out RUN --resume``
finishes an interrupted run. An existing run folder
is never replaced without ``--overwrite``.
Trainer options (accelerator, devices, strategy, precision, nodes) go straight to Lightning, so DDP
over GPUs and nodes is ``--accelerator gpu --devices 4 --strategy ddp --num-nodes 2``.
"""

from __future__ import annotations

import argparse

from m2r.cli.flags import add_settings_flags
from m2r.pretrain.settings import PretrainSettings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """One flag per field of :class:`~m2r.pretrain.settings.PretrainSettings`."""
    add_settings_flags(parser, PretrainSettings)


def run(args: argparse.Namespace) -> int:
    from m2r.config import effective_config
    from m2r.pretrain.train import pretrain

    # a resume takes the options not given from the run's config.yaml; its target comes from --max-steps
    # alone, not from a preset's (which may differ from the run's own), as in m2r finetune
    given = getattr(args, "_given", None)
    if given is not None and args.resume and "max_steps" in getattr(args, "_from_preset", ()):
        given = given - {"max_steps"}
    pretrain(effective_config(args), given=given)
    return 0
