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

from m2r.checks import COUNT, FRACTION, NON_NEGATIVE, POSITIVE, POSITIVE_INT, SEED, THREADS, UNIT, Number
from m2r.choices import ARCHITECTURES
from m2r.cli.flags import add_lambda_arguments, add_shift_arguments
from m2r.pretrain.settings import MODALITIES, PretrainSettings
from m2r.settings import default

WIDTH = Number(int, 1, 65_536)  # layer sizes: a typo of 1e9 would ask for terabytes


def _devices(value: str) -> int | str:
    return int(value) if value.lstrip("-").isdigit() else value


def _int_or_float(value: str) -> int | float:
    return float(value) if any(c in value for c in ".eE") else int(value)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    D = PretrainSettings
    bool_flag = argparse.BooleanOptionalAction
    d = parser.add_argument_group("data")
    d.add_argument(
        "--data",
        type=str,
        nargs="+",
        help="HDF5 dataset: a file, a folder of shards or a glob; several: one dataset of them all (a --resume: "
        "the run's)",
    )
    d.add_argument("--out", type=str, required=True, help="run folder (checkpoints, logs, encoder.pt)")
    d.add_argument(
        "--modalities",
        nargs="+",
        choices=MODALITIES,
        default=default(D, "modalities"),
        help="image modalities to encode (visual, tactile); one alone is single-modality CURL",
    )
    d.add_argument(
        "--frame-stack", type=POSITIVE_INT, default=D.frame_stack, help="stack k consecutive frames as channels"
    )
    d.add_argument("--val-fraction", type=FRACTION, default=D.val_fraction, help="fraction of episodes held out")
    d.add_argument("--batch-size", type=POSITIVE_INT, default=D.batch_size)
    d.add_argument(
        "--val-batch-size", type=POSITIVE_INT, default=D.val_batch_size, help="held-out batch size (chance = 1/B)"
    )
    d.add_argument("--num-workers", type=Number(int, 0, 256), default=D.num_workers, help="DataLoader worker processes")
    d.add_argument("--cache", action=bool_flag, default=D.cache, help="load the frames into RAM first")

    m = parser.add_argument_group("model")
    m.add_argument("--architecture", choices=ARCHITECTURES, default=D.architecture, help="encoder conv stack")
    m.add_argument("--features-dim", type=WIDTH, default=D.features_dim, help="features per modality")
    m.add_argument("--proj-dim", type=WIDTH, default=D.proj_dim, help="output size of the projection heads")
    m.add_argument("--hidden-dim", type=WIDTH, default=D.hidden_dim, help="hidden size of the projection heads")
    m.add_argument(
        "--normalize",
        choices=("dataset", "none"),
        default=D.normalize,
        help="per-channel mean/std from the training frames, or none (pixels/255)",
    )
    m.add_argument("--norm-frames", type=POSITIVE_INT, default=D.norm_frames, help="frames sampled for the statistics")
    m.add_argument("--channels-last", action=bool_flag, default=D.channels_last, help="channels-last conv weights")

    loss = parser.add_argument_group("loss (the paper's L_MM)")
    add_lambda_arguments(loss, D, NON_NEGATIVE)
    loss.add_argument("--temperature", type=POSITIVE, default=D.temperature, help="InfoNCE temperature τ")
    loss.add_argument("--momentum", type=UNIT, default=D.momentum, help="EMA coefficient α of the momentum side")
    add_shift_arguments(loss, "crop", D, "(random crop of the two views)", COUNT)

    o = parser.add_argument_group("optimisation")
    o.add_argument("--lr", type=POSITIVE, default=D.lr)
    o.add_argument("--weight-decay", type=NON_NEGATIVE, default=D.weight_decay)
    o.add_argument("--lr-schedule", choices=("constant", "cosine"), default=D.lr_schedule)
    o.add_argument("--warmup-steps", type=COUNT, default=D.warmup_steps)
    o.add_argument("--seed", type=SEED, default=D.seed)
    o.add_argument("--threads", type=THREADS, default=D.threads, help="torch CPU threads (default: all usable)")

    t = parser.add_argument_group("trainer (passed to lightning.Trainer)")
    t.add_argument("--max-steps", type=POSITIVE_INT, default=D.max_steps)
    t.add_argument("--accelerator", type=str, default=D.accelerator)
    t.add_argument("--devices", type=_devices, default=D.devices)
    t.add_argument("--strategy", type=str, default=D.strategy)
    t.add_argument("--precision", type=str, default=D.precision)
    t.add_argument("--num-nodes", type=POSITIVE_INT, default=D.num_nodes)
    t.add_argument("--accumulate-grad-batches", type=POSITIVE_INT, default=D.accumulate_grad_batches)
    t.add_argument("--gradient-clip-val", type=POSITIVE, default=D.gradient_clip_val)
    t.add_argument("--log-every-n-steps", type=POSITIVE_INT, default=D.log_every_n_steps)
    t.add_argument("--val-every", type=POSITIVE_INT, default=D.val_every, help="validate every N training steps")
    t.add_argument(
        "--limit-val-batches", type=_int_or_float, default=D.limit_val_batches, help="int: batches; float: fraction"
    )
    t.add_argument(
        "--ckpt-every", type=POSITIVE_INT, default=D.ckpt_every, help="save checkpoints/last.ckpt every N steps"
    )
    t.add_argument("--progress-bar", action=bool_flag, default=D.progress_bar)
    t.add_argument(
        "--resume",
        nargs="?",
        const="last",
        default=D.resume,
        metavar="CKPT",
        help="continue a run: <out>/checkpoints/last.ckpt, or the given .ckpt",
    )
    t.add_argument("--overwrite", action="store_true", help="replace the run already in --out")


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
