"""``m2r pretrain``: M2CURL pretraining on an HDF5 rollout dataset with Lightning.

    m2r pretrain --config pretrain/default.yaml --data data/edge.h5 --out data/pretrain/edge --max-steps 5000

The run folder holds ``config.yaml`` (the effective options), ``checkpoints/`` (Lightning's, with
``last.ckpt``), ``tensorboard/`` and ``csv/`` logs, ``encoder.pt`` (the m2r encoder export that
:func:`m2r.load_encoder` reads) and ``summary.json`` (final validation metrics).
``--resume`` continues from ``<out>/checkpoints/last.ckpt`` (or a given ``.ckpt``): the step count,
optimizer, scheduler and momentum state; the model and data options then come from the checkpoint
(config.yaml records them, and a flag that would change one gets a warning). An existing run folder
is never replaced without ``--overwrite``.
Trainer options (accelerator, devices, strategy, precision, nodes) go straight to Lightning, so DDP
over GPUs and nodes is ``--accelerator gpu --devices 4 --strategy ddp --num-nodes 2``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import warnings
from pathlib import Path
from typing import Any

from m2r.checks import COUNT, FRACTION, NON_NEGATIVE, POSITIVE, POSITIVE_INT, SEED, THREADS, UNIT, Number
from m2r.choices import ARCHITECTURES
from m2r.errors import InputError, M2RWarning

MODALITIES = ("visual", "tactile")
WIDTH = Number(int, 1, 65_536)  # layer sizes: a typo of 1e9 would ask for terabytes
# What a run folder of m2r pretrain holds (and --overwrite replaces).
RUN_ENTRIES = ("config.yaml", "encoder.pt", "summary.json", "checkpoints", "csv", "tensorboard")
# Options a resume takes from the checkpoint: they define the model, its loss and the data it sees.
MODEL_OPTIONS = ("proj_dim", "hidden_dim", "momentum", "temperature", "lambda_vv", "lambda_tt", "lambda_vt",
                 "lambda_tv", "crop_padding", "tactile_crop_padding", "lr", "weight_decay", "lr_schedule",
                 "warmup_steps", "seed", "channels_last")  # fmt: skip
DATA_OPTIONS = ("modalities", "frame_stack", "batch_size", "val_batch_size", "val_fraction", "seed")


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
    d.add_argument("--frame-stack", type=POSITIVE_INT, default=1, help="stack k consecutive frames as channels")
    d.add_argument("--val-fraction", type=FRACTION, default=0.1, help="fraction of episodes held out")
    d.add_argument("--batch-size", type=POSITIVE_INT, default=128)
    d.add_argument("--val-batch-size", type=POSITIVE_INT, default=64, help="held-out batch size (chance = 1/B)")
    d.add_argument("--num-workers", type=Number(int, 0, 256), default=0, help="DataLoader worker processes")
    d.add_argument("--cache", action=bool_flag, default=False, help="load the frames into RAM first")

    m = parser.add_argument_group("model")
    m.add_argument("--architecture", choices=ARCHITECTURES, default="nature", help="encoder conv stack")
    m.add_argument("--features-dim", type=WIDTH, default=512, help="features per modality")
    m.add_argument("--proj-dim", type=WIDTH, default=128, help="output size of the projection heads")
    m.add_argument("--hidden-dim", type=WIDTH, default=2048, help="hidden size of the projection heads")
    m.add_argument(
        "--normalize",
        choices=("dataset", "none"),
        default="dataset",
        help="per-channel mean/std from the training frames, or none (pixels/255)",
    )
    m.add_argument("--norm-frames", type=POSITIVE_INT, default=2048, help="frames sampled for the statistics")
    m.add_argument("--channels-last", action=bool_flag, default=True, help="channels-last conv weights")

    loss = parser.add_argument_group("loss (the paper's L_MM)")
    for term in ("vv", "tt", "vt", "tv"):
        loss.add_argument(f"--lambda-{term}", type=NON_NEGATIVE, default=1.0, help=f"weight of L_{term.upper()}")
    loss.add_argument("--temperature", type=POSITIVE, default=0.1, help="InfoNCE temperature τ")
    loss.add_argument("--momentum", type=UNIT, default=0.99, help="EMA coefficient α of the momentum side")
    loss.add_argument(
        "--crop-padding",
        type=COUNT,
        default=None,
        help="random-crop shift of the visual images in pixels (default: image size / 16)",
    )
    loss.add_argument(
        "--tactile-crop-padding",
        type=COUNT,
        default=None,
        help="random-crop shift of the tactile images in pixels (default: image size / 64, docs/pretrain.md)",
    )

    o = parser.add_argument_group("optimisation")
    o.add_argument("--lr", type=POSITIVE, default=1e-3)
    o.add_argument("--weight-decay", type=NON_NEGATIVE, default=0.0)
    o.add_argument("--lr-schedule", choices=("constant", "cosine"), default="constant")
    o.add_argument("--warmup-steps", type=COUNT, default=0)
    o.add_argument("--seed", type=SEED, default=0)
    o.add_argument("--threads", type=THREADS, default=None, help="torch CPU threads (default: all usable)")

    t = parser.add_argument_group("trainer (passed to lightning.Trainer)")
    t.add_argument("--max-steps", type=POSITIVE_INT, default=10_000)
    t.add_argument("--accelerator", default="auto")
    t.add_argument("--devices", type=_devices, default="auto")
    t.add_argument("--strategy", default="auto")
    t.add_argument("--precision", default="32-true")
    t.add_argument("--num-nodes", type=POSITIVE_INT, default=1)
    t.add_argument("--accumulate-grad-batches", type=POSITIVE_INT, default=1)
    t.add_argument("--gradient-clip-val", type=POSITIVE, default=None)
    t.add_argument("--log-every-n-steps", type=POSITIVE_INT, default=50)
    t.add_argument("--val-every", type=POSITIVE_INT, default=500, help="validate every N training steps")
    t.add_argument("--limit-val-batches", type=_int_or_float, default=1.0, help="int: batches; float: fraction")
    t.add_argument("--ckpt-every", type=POSITIVE_INT, default=1000, help="save checkpoints/last.ckpt every N steps")
    t.add_argument("--progress-bar", action=bool_flag, default=True)
    t.add_argument(
        "--resume",
        nargs="?",
        const="last",
        default=None,
        metavar="CKPT",
        help="continue a run: <out>/checkpoints/last.ckpt, or the given .ckpt",
    )
    t.add_argument("--overwrite", action="store_true", help="replace the run already in --out")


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


def _limit_val_batches(value: int | float) -> int | float:
    if isinstance(value, bool) or value <= 0 or (isinstance(value, float) and value > 1):
        raise InputError(f"--limit-val-batches: expected a whole number of batches >= 1 or a fraction in (0, 1], "
                         f"got {value!r}")  # fmt: skip
    return value


def _where(path: Path, given: str) -> str:
    """``path`` absolute, saying when a relative one was taken from the current folder."""
    note = "" if Path(given).is_absolute() else f" (--out {given} taken from the current folder {Path.cwd()})"
    return f"{path.absolute()}{note}"


def _resume_path(args: argparse.Namespace, out: Path) -> Path | None:
    """The checkpoint ``--resume`` continues from; nothing to resume is an error, never a fresh run."""
    if args.resume is None:
        return None
    if args.overwrite:
        raise InputError("--resume and --overwrite exclude each other")
    if args.resume != "last":
        path = Path(args.resume)
        if not path.is_file():
            raise InputError(f"--resume {args.resume}: no such checkpoint file ({path.absolute()})")
        return path
    path = out / "checkpoints" / "last.ckpt"
    if path.is_file():
        return path
    if not out.is_dir():
        why = "there is no run folder there"
    else:
        why = "the run there has saved no checkpoint yet (one every --ckpt-every steps); start it over with --overwrite"
    raise InputError(f"--resume: nothing to resume at {_where(path, args.out)}: {why}")


def is_run_folder(out: Path) -> bool:
    """A folder ``m2r pretrain`` wrote: its checkpoints or export, or a config.yaml of pretrain options."""
    if any((out / name).exists() for name in ("encoder.pt", "summary.json", "checkpoints")):
        return True
    try:
        import yaml

        config = yaml.safe_load((out / "config.yaml").read_text())
    except (OSError, ValueError):
        return False
    return isinstance(config, dict) and {"data", "max_steps", "lambda_vv"} <= set(config)


def is_launched_rank() -> bool:
    """A process Lightning (or a scheduler) started as a further rank of a distributed run: rank 0 has
    already checked and prepared ``--out``, and this one finds it made."""
    keys = ("RANK", "LOCAL_RANK", "NODE_RANK", "SLURM_PROCID", "JSM_NAMESPACE_RANK")
    return any(os.environ.get(k, "0").strip() not in ("", "0") for k in keys)


def _check_out(args: argparse.Namespace, out: Path, resume: Path | None) -> bool:
    """Whether ``out`` holds a run that ``--overwrite`` replaces; refuses to replace anything silently."""
    if is_launched_rank():
        return False
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out} is a file; expected a run folder (new, empty, or one of m2r pretrain)")
    if not out.is_dir() or not any(out.iterdir()):
        return False
    if not is_run_folder(out):
        names = sorted(p.name for p in out.iterdir())
        shown = ", ".join(names[:5]) + (", ..." if len(names) > 5 else "")
        raise InputError(f"--out {out} holds files that are not an m2r pretrain run ({shown}); give a new or empty "
                         "folder")  # fmt: skip
    if resume is not None:
        return False
    if not args.overwrite:
        held = ", ".join(n for n in ("encoder.pt", "checkpoints/last.ckpt") if (out / n).exists()) or "its logs"
        raise InputError(f"{out} already holds a pretrain run ({held}); pass --resume to continue it or --overwrite "
                         "to replace it")  # fmt: skip
    return True


def _read_checkpoint(path: Path) -> dict[str, Any]:
    """A Lightning checkpoint of m2r pretrain (tensors and primitives only), or an error that says why not."""
    import torch

    try:
        ckpt = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises several types for truncated, foreign or unsafe files
        first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise InputError(f"--resume {path}: not readable as a Lightning checkpoint (truncated or another kind of "
                         f"file?): {type(err).__name__}: {first}") from None  # fmt: skip
    hparams = ckpt.get("hyper_parameters") if isinstance(ckpt, dict) else None
    if not isinstance(hparams, dict) or "encoder_config" not in hparams or "state_dict" not in ckpt:
        found = sorted(map(str, ckpt))[:6] if isinstance(ckpt, dict) else type(ckpt).__name__
        raise InputError(f"--resume {path}: not a checkpoint of m2r pretrain (expected hyper_parameters with an "
                         f"encoder_config and a state_dict; found {found})")  # fmt: skip
    return ckpt


def _checkpoint_options(ckpt: dict[str, Any]) -> dict[str, Any]:
    """The run options a checkpoint fixes: the module's and data module's hyperparameters, the encoder's."""
    hparams, data = ckpt["hyper_parameters"], ckpt.get("datamodule_hyper_parameters") or {}
    encoders = hparams["encoder_config"]["modalities"]
    first = next(iter(encoders.values()))
    plain = all(set(e.get("mean", [0])) == {0} and set(e.get("std", [1])) == {1} for e in encoders.values())
    options = {k: hparams[k] for k in MODEL_OPTIONS if k in hparams}
    options |= {k: data[k] for k in DATA_OPTIONS if k in data}
    options["modalities"] = list(data.get("modalities", encoders))
    options |= {"features_dim": first["features_dim"], "architecture": first["architecture"]}
    options["normalize"] = "none" if plain else "dataset"
    return options


def _adopt_checkpoint(args: argparse.Namespace, ckpt: dict[str, Any], resume: Path) -> None:
    """Set the run options of ``args`` to the checkpoint's (what the run is); warn about flags that differ."""
    import yaml

    options = _checkpoint_options(ckpt)
    saved = resume.parent.parent / "config.yaml"  # the run's own config: norm_frames is only there
    with_config = yaml.safe_load(saved.read_text()) if saved.is_file() else None
    if isinstance(with_config, dict) and "norm_frames" in with_config:
        options.setdefault("norm_frames", with_config["norm_frames"])
    given = getattr(args, "_given", set(options))
    ignored = []
    for key, value in options.items():
        if key in given and _differs(getattr(args, key, None), value):
            ignored.append(f"--{key.replace('_', '-')} {_show(getattr(args, key))} (the run has {_show(value)})")
        setattr(args, key, list(value) if isinstance(value, tuple) else value)
    if ignored:
        warnings.warn(f"--resume keeps the checkpoint's model and data options; ignored: {'; '.join(ignored)}",
                      M2RWarning, stacklevel=2)  # fmt: skip


def _differs(a: Any, b: Any) -> bool:
    if isinstance(a, (list, tuple)) or isinstance(b, (list, tuple)):
        return list(a or []) != list(b or [])
    return a != b


def _show(value: Any) -> str:
    return " ".join(map(str, value)) if isinstance(value, (list, tuple)) else str(value)


def _trainer(args: argparse.Namespace, out: Path, callbacks: list[Any]) -> Any:
    """The Lightning trainer of the run; options Lightning refuses are input errors."""
    import lightning as L
    from lightning.fabric.utilities.exceptions import MisconfigurationException
    from lightning.pytorch.loggers import CSVLogger, TensorBoardLogger

    try:
        return L.Trainer(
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
            callbacks=callbacks,
        )
    except (MisconfigurationException, ValueError, TypeError, ImportError) as err:
        flags = "--accelerator, --devices, --strategy, --precision, --num-nodes"
        raise InputError(f"Lightning refuses the trainer options ({flags}): {err}") from None


def _module(kwargs: dict[str, Any], source: str) -> Any:
    from m2r.pretrain import M2CURLModule

    try:
        return M2CURLModule(**kwargs)
    except (TypeError, ValueError, KeyError) as err:
        raise InputError(f"{source}: {err}") from None


def run(args: argparse.Namespace) -> int:
    import lightning as L
    from lightning.pytorch.callbacks import LearningRateMonitor

    from m2r.augment import modality_shifts
    from m2r.checkpoint import save_encoder
    from m2r.config import atomic_write_text, effective_config, save_effective_config
    from m2r.pretrain import LastCheckpoint, RolloutDataModule
    from m2r.runtime import configure_torch

    if not args.modalities:  # argparse and presets check each value; only an empty list is left
        raise InputError(f"--modalities needs one or more of {MODALITIES}")
    _limit_val_batches(args.limit_val_batches)
    out = Path(args.out)
    resume = _resume_path(args, out)
    replace = _check_out(args, out, resume)
    ckpt = _read_checkpoint(resume) if resume is not None else None
    if ckpt is not None:  # the model and data are the checkpoint's; only trainer options may change
        _adopt_checkpoint(args, ckpt, resume)
    configure_torch(args.threads)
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
    datamodule.setup()
    args.val_batch_size = datamodule.hparams.val_batch_size  # shrunk to the held-out frames, if it had to be
    if ckpt is not None:
        module = _module(ckpt["hyper_parameters"], f"--resume {resume}")
        print(f"m2r pretrain: resuming {resume} (model and data options come from the checkpoint)")
    else:
        encoder_config = encoder_config_for(args, datamodule)
        sizes = {m: spec["image_size"] for m, spec in encoder_config["modalities"].items()}
        shifts = modality_shifts(sizes, visual=args.crop_padding, tactile=args.tactile_crop_padding)
        _check_shifts(shifts, sizes)
        args.crop_padding, args.tactile_crop_padding = shifts.get("visual"), shifts.get("tactile")
        module = _module(module_kwargs(args, encoder_config), "the model options")
    checkpoint = LastCheckpoint(dirpath=out / "checkpoints", every_n_train_steps=args.ckpt_every)
    trainer = _trainer(args, out, [checkpoint, LearningRateMonitor(logging_interval="step")])
    if replace:  # every option checked: only now is the old run replaced
        shutil.rmtree(out)
        print(f"m2r pretrain: --overwrite: replaced the run in {out}")
    out.mkdir(parents=True, exist_ok=True)
    save_effective_config({k: v for k, v in effective_config(args).items() if k not in ("resume", "overwrite")}, out)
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


def _check_shifts(shifts: dict[str, int], sizes: dict[str, int]) -> None:
    """A crop shift is at most the image size (the window would leave the padded image)."""
    for m, shift in shifts.items():
        if shift > sizes[m]:
            flag = "--crop-padding" if m == "visual" else "--tactile-crop-padding"
            raise InputError(f"{flag} {shift}: expected at most the {m} image size, {sizes[m]} px")


def _validate(trainer: Any, module: Any, datamodule: Any) -> dict[str, float]:
    """Validation metrics now (empty without held-out episodes)."""
    datamodule.setup("validate")
    if datamodule.val_set is None:
        return {}
    results = trainer.validate(module, datamodule=datamodule, verbose=False)
    return {k: float(v) for k, v in (results[0] if results else {}).items()}
