"""``m2r pretrain``: M2CURL pretraining on an HDF5 rollout dataset with Lightning.

    m2r pretrain --config pretrain/default.yaml --data data/edge.h5 --out data/pretrain/edge --max-steps 5000

The run folder holds ``config.yaml`` (the effective options), ``checkpoints/`` (Lightning's, with
``last.ckpt``), ``tensorboard/`` and ``csv/`` logs, ``encoder.pt`` (the m2r encoder export that
:func:`m2r.load_encoder` reads) and ``summary.json`` (final validation metrics).
``--resume`` continues from ``<out>/checkpoints/last.ckpt`` (or a given ``.ckpt``): the step count,
optimizer, scheduler and momentum state; the model options then come from the checkpoint.
Trainer options (accelerator, devices, strategy, precision, nodes) go straight to Lightning, so DDP
over GPUs and nodes is ``--accelerator gpu --devices 4 --strategy ddp --num-nodes 2``.
"""

from __future__ import annotations

import argparse
import json
import warnings
from pathlib import Path
from typing import Any

from m2r.nn import ARCHITECTURES

MODALITIES = ("visual", "tactile")


def _devices(value: str) -> int | str:
    return int(value) if value.lstrip("-").isdigit() else value


def _int_or_float(value: str) -> int | float:
    return float(value) if any(c in value for c in ".eE") else int(value)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    bool_flag = argparse.BooleanOptionalAction
    d = parser.add_argument_group("data")
    d.add_argument("--data", required=True, help="HDF5 dataset: a file, a folder of shards or a glob")
    d.add_argument("--out", required=True, help="run folder (checkpoints, logs, encoder.pt)")
    d.add_argument(
        "--modalities",
        nargs="+",
        choices=MODALITIES,
        default=list(MODALITIES),
        help="image modalities to encode (visual, tactile); one alone is single-modality CURL",
    )
    d.add_argument("--frame-stack", type=int, default=1, help="stack k consecutive frames as channels")
    d.add_argument("--val-fraction", type=float, default=0.1, help="fraction of episodes held out")
    d.add_argument("--batch-size", type=int, default=128)
    d.add_argument("--val-batch-size", type=int, default=64, help="held-out batch size (chance = 1/B)")
    d.add_argument("--num-workers", type=int, default=0, help="DataLoader worker processes")
    d.add_argument("--cache", action=bool_flag, default=False, help="load the frames into RAM first")

    m = parser.add_argument_group("model")
    m.add_argument("--architecture", choices=ARCHITECTURES, default="nature", help="encoder conv stack")
    m.add_argument("--features-dim", type=int, default=512, help="features per modality")
    m.add_argument("--proj-dim", type=int, default=128, help="output size of the projection heads")
    m.add_argument("--hidden-dim", type=int, default=2048, help="hidden size of the projection heads")
    m.add_argument(
        "--normalize",
        choices=("dataset", "none"),
        default="dataset",
        help="per-channel mean/std from the training frames, or none (pixels/255)",
    )
    m.add_argument("--norm-frames", type=int, default=2048, help="frames sampled for the statistics")
    m.add_argument("--channels-last", action=bool_flag, default=True, help="channels-last conv weights")

    loss = parser.add_argument_group("loss (the paper's L_MM)")
    for term in ("vv", "tt", "vt", "tv"):
        loss.add_argument(f"--lambda-{term}", type=float, default=1.0, help=f"weight of L_{term.upper()}")
    loss.add_argument("--temperature", type=float, default=0.1, help="InfoNCE temperature τ")
    loss.add_argument("--momentum", type=float, default=0.99, help="EMA coefficient α of the momentum side")
    loss.add_argument(
        "--crop-padding",
        type=int,
        default=None,
        help="random-crop shift of the visual images in pixels (default: image size / 16)",
    )
    loss.add_argument(
        "--tactile-crop-padding",
        type=int,
        default=None,
        help="random-crop shift of the tactile images in pixels (default: image size / 64, docs/pretrain.md)",
    )

    o = parser.add_argument_group("optimisation")
    o.add_argument("--lr", type=float, default=1e-3)
    o.add_argument("--weight-decay", type=float, default=0.0)
    o.add_argument("--lr-schedule", choices=("constant", "cosine"), default="constant")
    o.add_argument("--warmup-steps", type=int, default=0)
    o.add_argument("--seed", type=int, default=0)
    o.add_argument("--threads", type=int, default=None, help="torch CPU threads (default: all usable)")

    t = parser.add_argument_group("trainer (passed to lightning.Trainer)")
    t.add_argument("--max-steps", type=int, default=10_000)
    t.add_argument("--accelerator", default="auto")
    t.add_argument("--devices", type=_devices, default="auto")
    t.add_argument("--strategy", default="auto")
    t.add_argument("--precision", default="32-true")
    t.add_argument("--num-nodes", type=int, default=1)
    t.add_argument("--accumulate-grad-batches", type=int, default=1)
    t.add_argument("--gradient-clip-val", type=float, default=None)
    t.add_argument("--log-every-n-steps", type=int, default=50)
    t.add_argument("--val-every", type=int, default=500, help="validate every N training steps")
    t.add_argument("--limit-val-batches", type=_int_or_float, default=1.0, help="int: batches; float: fraction")
    t.add_argument("--ckpt-every", type=int, default=1000, help="save checkpoints/last.ckpt every N steps")
    t.add_argument("--progress-bar", action=bool_flag, default=True)
    t.add_argument(
        "--resume",
        nargs="?",
        const="last",
        default=None,
        metavar="CKPT",
        help="continue a run: <out>/checkpoints/last.ckpt, or the given .ckpt",
    )


def module_kwargs(args: argparse.Namespace, encoder_config: dict[str, Any]) -> dict[str, Any]:
    """The :class:`M2CURLModule` arguments from the CLI options."""
    return {
        "encoder_config": encoder_config,
        "proj_dim": args.proj_dim,
        "hidden_dim": args.hidden_dim,
        "momentum": args.momentum,
        "temperature": args.temperature,
        "lambda_vv": args.lambda_vv,
        "lambda_tt": args.lambda_tt,
        "lambda_vt": args.lambda_vt,
        "lambda_tv": args.lambda_tv,
        "crop_padding": args.crop_padding,
        "tactile_crop_padding": args.tactile_crop_padding,
        "lr": args.lr,
        "weight_decay": args.weight_decay,
        "lr_schedule": args.lr_schedule,
        "warmup_steps": args.warmup_steps,
        "seed": args.seed,
        "channels_last": args.channels_last,
    }


def encoder_config_for(args: argparse.Namespace, datamodule: Any) -> dict[str, Any]:
    """Encoder config from the data (channels, image size, statistics) and the model options."""
    from m2r.nn import MultimodalEncoder

    spec = datamodule.image_spec()
    if args.normalize == "dataset":
        for name, stats in datamodule.channel_stats(args.norm_frames).items():
            spec[name].update(stats)
    encoder = MultimodalEncoder.build(spec, features_dim=args.features_dim, architecture=args.architecture)
    return encoder.config()


def _resume_path(args: argparse.Namespace, out: Path) -> Path | None:
    if args.resume is None:
        return None
    path = out / "checkpoints" / "last.ckpt" if args.resume == "last" else Path(args.resume)
    if not path.is_file():
        raise SystemExit(f"m2r pretrain: --resume: no checkpoint at {path}")
    return path


def run(args: argparse.Namespace) -> int:
    import lightning as L
    import torch
    from lightning.pytorch.callbacks import LearningRateMonitor
    from lightning.pytorch.loggers import CSVLogger, TensorBoardLogger

    from m2r.augment import modality_shifts
    from m2r.checkpoint import save_encoder
    from m2r.config import atomic_write_text, save_effective_config
    from m2r.pretrain import LastCheckpoint, M2CURLModule, RolloutDataModule
    from m2r.runtime import configure_torch

    if not args.modalities:  # argparse and presets check each value; only an empty list is left
        raise SystemExit(f"m2r pretrain: --modalities needs one or more of {MODALITIES}")
    configure_torch(args.threads)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    resume = _resume_path(args, out)
    L.seed_everything(args.seed, workers=True)
    datamodule = RolloutDataModule(
        args.data,
        modalities=args.modalities,
        frame_stack=args.frame_stack,
        batch_size=args.batch_size,
        val_batch_size=args.val_batch_size,
        val_fraction=args.val_fraction,
        seed=args.seed,
        num_workers=args.num_workers,
        cache=args.cache,
    )
    if resume is not None:  # the model is the checkpoint's; only trainer options may change
        hparams = torch.load(resume, map_location="cpu", weights_only=True)["hyper_parameters"]
        module = M2CURLModule(**hparams)
        print(f"m2r pretrain: resuming {resume} (model options come from the checkpoint)")
    else:
        encoder_config = encoder_config_for(args, datamodule)
        sizes = {m: spec["image_size"] for m, spec in encoder_config["modalities"].items()}
        shifts = modality_shifts(sizes, visual=args.crop_padding, tactile=args.tactile_crop_padding)
        args.crop_padding, args.tactile_crop_padding = shifts.get("visual"), shifts.get("tactile")
        module = M2CURLModule(**module_kwargs(args, encoder_config))
    save_effective_config(args, out)

    checkpoint = LastCheckpoint(dirpath=out / "checkpoints", every_n_train_steps=args.ckpt_every)
    trainer = L.Trainer(
        default_root_dir=out,
        max_steps=args.max_steps,
        accelerator=args.accelerator,
        devices=args.devices,
        strategy=args.strategy,
        precision=args.precision,
        num_nodes=args.num_nodes,
        accumulate_grad_batches=args.accumulate_grad_batches,
        gradient_clip_val=args.gradient_clip_val,
        log_every_n_steps=args.log_every_n_steps,
        val_check_interval=args.val_every,
        check_val_every_n_epoch=None,
        limit_val_batches=args.limit_val_batches,
        num_sanity_val_steps=0,
        enable_progress_bar=args.progress_bar,
        logger=[TensorBoardLogger(out, name="tensorboard"), CSVLogger(out, name="csv")],
        callbacks=[checkpoint, LearningRateMonitor(logging_interval="step")],
    )
    # RolloutDataModule resumes mid-epoch itself (its sampler skips the batches already trained on).
    warnings.filterwarnings("ignore", message=".*resuming from a checkpoint that ended before the epoch ended")
    summary_path = out / "summary.json"
    if resume is None:  # the starting point of the curves (step 0) and of summary.json
        initial = _validate(trainer, module, datamodule)
    else:
        initial = json.loads(summary_path.read_text()).get("initial", {}) if summary_path.is_file() else {}
    trainer.fit(module, datamodule=datamodule, ckpt_path=resume, weights_only=True)
    final = _validate(trainer, module, datamodule)
    if trainer.is_global_zero:
        summary = {
            "global_step": trainer.global_step,
            "data": str(args.data),
            "split": {"val_fraction": args.val_fraction, "seed": args.seed},  # m2r probe scores the same held-out
            "initial": initial,
            "final": final,
        }
        save_encoder(out / "encoder.pt", module.model.encoder, metadata=summary)
        atomic_write_text(summary_path, json.dumps(summary, indent=2) + "\n")
        print(f"m2r pretrain: {trainer.global_step} steps; encoder -> {out / 'encoder.pt'}")
        for key, value in final.items():
            start = f"  (step 0: {initial[key]:.4f})" if key in initial else ""
            print(f"  {key}: {value:.4f}{start}")
    return 0


def _validate(trainer: Any, module: Any, datamodule: Any) -> dict[str, float]:
    """Validation metrics now (empty without held-out episodes)."""
    datamodule.setup("validate")
    if datamodule.val_set is None:
        return {}
    results = trainer.validate(module, datamodule=datamodule, verbose=False)
    return {k: float(v) for k, v in (results[0] if results else {}).items()}
