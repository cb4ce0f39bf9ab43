"""``pretrain``: one M2CURL pretraining run with Lightning (what ``m2r pretrain`` runs).

The run folder holds ``config.yaml`` (the effective options), ``checkpoints/`` (Lightning's, with
``last.ckpt``), ``tensorboard/`` and ``csv/`` logs, ``encoder.pt`` (the m2r encoder export that
:func:`m2r.load_encoder` reads) and ``summary.json`` (final validation metrics). A resume continues
from ``<out>/checkpoints/last.ckpt`` (or a given ``.ckpt``) with the checkpoint's model and data options,
and with the run's own ``config.yaml`` values (``--data``, ``--max-steps``, ...) for the options not given.
"""

from __future__ import annotations

import dataclasses
import json
import signal
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from m2r.errors import InputError, Interrupted
from m2r.pretrain.resume import (
    adopt_checkpoint,
    check_out,
    is_launched_rank,
    read_checkpoint,
    resume_path,
    run_config,
    with_saved_options,
)
from m2r.pretrain.settings import MODALITIES, PretrainSettings
from m2r.run_folder import RunLock, clear_folder


def module_kwargs(args: PretrainSettings, encoder_config: dict[str, Any], datamodule: Any = None) -> dict[str, Any]:
    """The :class:`M2CURLModule` arguments from the run's settings (the state's statistics from ``datamodule``'s
    training frames when ``args.state_weight`` > 0)."""
    state = {}
    if args.state_weight > 0:
        from m2r.pretrain.state_head import state_stats

        mean, std = state_stats(datamodule.train_states())
        state = {"state_weight": args.state_weight, "state_mean": mean, "state_std": std}
        if args.state_readout:
            state.update(state_readout=True, state_names=datamodule.train_set.info.state_names)
    return {
        **state,
        "encoder_config": encoder_config,
        "m2curl": args.m2curl(),
        "shift_padding": args.shift_padding,
        "tactile_shift_padding": args.tactile_shift_padding,
        "lr": args.lr,
        "weight_decay": args.weight_decay,
        "lr_schedule": args.lr_schedule,
        "warmup_steps": args.warmup_steps,
        "seed": args.seed,
        "channels_last": args.channels_last,
    }


def encoder_config_for(args: PretrainSettings, datamodule: Any) -> dict[str, Any]:
    """Encoder config from the data (channels, image size, statistics) and the model options."""
    from m2r.nn import MultimodalEncoder
    from m2r.nn.encoders import min_image_size

    spec = datamodule.image_spec()
    smallest = min_image_size(args.architecture)
    for m, s in spec.items():
        if s["image_size"] < smallest:
            raise InputError(
                f"--data {args.data}: its {m} images are {s['image_size']}x{s['image_size']}, and the "
                f"{args.architecture!r} encoder needs at least {smallest}x{smallest}; expected another --architecture "
                f"or a dataset of larger images (m2r collect --image-size {smallest} or more)"
            )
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


def _trainer(args: PretrainSettings, out: Path, callbacks: list[Any]) -> Any:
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
    from m2r.pretrain.module import M2CURLModule

    try:
        return M2CURLModule(**kwargs)
    except (TypeError, ValueError, KeyError) as err:
        raise InputError(f"{source}: {err}") from None


def pretrain(
    settings: PretrainSettings | Mapping[str, Any] | None = None, /, *, given: set[str] | None = None, **options: Any
) -> Path:
    """Pretrain the M2CURL encoders (see ``m2r pretrain --help``); returns the run folder.

    ``pretrain(data="data/edge.h5", out="data/pretrain/edge", max_steps=500)``: the options of
    :class:`~m2r.pretrain.settings.PretrainSettings`, as settings, a dict and/or keyword arguments (which
    win); unset ones take its defaults, or on a resume the run's config.yaml values. ``given``: the options
    the user set (a resume warns about those of them that the checkpoint overrides, all differing ones when
    ``None``, and takes the others from the run).
    """
    cls = type(settings) if isinstance(settings, PretrainSettings) else PretrainSettings
    values = settings.config() if isinstance(settings, PretrainSettings) else dict(settings or {})
    values = {**values, **options}
    saved = run_config(values)
    values = with_saved_options(values, saved, given, cls)
    if not values.get("data"):
        raise InputError("needs --data (the HDF5 dataset), or --resume with an --out run whose config.yaml names it")
    args = cls.from_config(values).validate()  # the run's settings: built and checked once, then passed whole
    if not args.modalities:  # argparse and presets check each value; only an empty list is left
        raise InputError(f"--modalities needs one or more of {MODALITIES}")
    if args.state_readout and not args.state_weight:
        raise InputError(
            f"--state-readout needs --state-weight > 0 (the readout is the state loss's head), got {args.state_weight}"
        )
    _limit_val_batches(args.limit_val_batches)
    out = Path(args.out)
    resume, args = resume_path(args, out)
    replace = check_out(args, out, resume)
    lock = None if is_launched_rank() else RunLock(out)  # rank 0 holds it for the run
    if lock is not None and out.is_dir():
        lock.acquire()  # not while another process trains in it (a second --resume)
    try:
        return _run(args, out, resume, replace, saved, given, lock)
    finally:
        if lock is not None:
            lock.release()


def _run(
    args: PretrainSettings,
    out: Path,
    resume: Path | None,
    replace: bool,
    saved: Mapping[str, Any],
    given: set[str] | None,
    lock: RunLock | None,
) -> Path:
    """The checked run of :func:`pretrain`, its folder locked (``lock``, taken here for a new folder)."""
    import lightning as L
    from lightning.pytorch.callbacks import LearningRateMonitor
    from lightning.pytorch.utilities.exceptions import SIGTERMException

    from m2r.atomic import atomic_write_text
    from m2r.augment import modality_shifts
    from m2r.checkpoint import save_encoder
    from m2r.config import save_effective_config
    from m2r.pretrain.datamodule import RolloutDataModule
    from m2r.pretrain.module import LastCheckpoint
    from m2r.runtime import configure_torch

    ckpt = read_checkpoint(resume) if resume is not None else None
    if ckpt is not None:  # the model and data are the checkpoint's; only trainer options may change
        args = adopt_checkpoint(args, ckpt, saved, given)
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
        state=args.state_weight > 0,
    )
    datamodule.setup()
    # shrunk to the held-out frames, if it had to be
    args = dataclasses.replace(args, val_batch_size=datamodule.hparams.val_batch_size)
    if ckpt is not None:
        module = _module(ckpt["hyper_parameters"], f"--resume {resume}")
        print(f"m2r pretrain: resuming {resume} (model and data options come from the checkpoint)")
    else:
        encoder_config = encoder_config_for(args, datamodule)
        sizes = {m: spec["image_size"] for m, spec in encoder_config["modalities"].items()}
        shifts = modality_shifts(sizes, visual=args.shift_padding, tactile=args.tactile_shift_padding)
        _check_shifts(shifts, sizes)
        visual, tactile = shifts.get("visual"), shifts.get("tactile")
        args = dataclasses.replace(args, shift_padding=visual, tactile_shift_padding=tactile)
        module = _module(module_kwargs(args, encoder_config, datamodule), "the model options")
    checkpoint = LastCheckpoint(dirpath=out / "checkpoints", every_n_train_steps=args.ckpt_every)
    trainer = _trainer(args, out, [checkpoint, LearningRateMonitor(logging_interval="step")])
    if replace:  # every option checked: only now is the old run replaced
        clear_folder(out)
        print(f"m2r pretrain: replaced the run in {out} (what it held is removed)")
    out.mkdir(parents=True, exist_ok=True)
    if lock is not None:
        lock.acquire()
    save_effective_config(args.saved(), out)
    # RolloutDataModule resumes mid-epoch itself (its sampler skips the batches already trained on).
    warnings.filterwarnings("ignore", message=".*resuming from a checkpoint that ended before the epoch ended")
    summary_path = out / "summary.json"
    try:
        if resume is None:  # the starting point of the curves (step 0) and of summary.json
            initial = _validate(trainer, module, datamodule)
        else:
            initial = json.loads(summary_path.read_text()).get("initial", {}) if summary_path.is_file() else {}
        trainer.fit(module, datamodule=datamodule, ckpt_path=resume, weights_only=True)
        final = _validate(trainer, module, datamodule)
    except SIGTERMException:  # Lightning ends its loops on SIGTERM with a SystemExit of status 0
        raise _stopped(out, checkpoint, args) from None
    if trainer.is_global_zero:
        summary = {
            "global_step": trainer.global_step,
            "data": args.data,
            "split": {"val_fraction": args.val_fraction, "seed": args.seed},  # m2r probe scores the same held-out
            "initial": initial,
            "final": final,
        }
        save_encoder(out / "encoder.pt", module.trained_encoder(), metadata=summary)
        atomic_write_text(summary_path, json.dumps(summary, indent=2) + "\n")
        print(f"m2r pretrain: {trainer.global_step} steps; encoder -> {out / 'encoder.pt'}")
        for key, value in final.items():
            start = f"  (step 0: {initial[key]:.4f})" if key in initial else ""
            print(f"  {key}: {value:.4f}{start}")
    return out


def _stopped(out: Path, checkpoint: Any, args: PretrainSettings) -> Interrupted:
    """What a SIGTERM left: the checkpoint it saved (the run continues with ``--resume``), or none yet."""
    if checkpoint.path.is_file():
        step = f" at step {checkpoint.saved_step}" if checkpoint.saved_step > 0 else ""
        what = (f"{checkpoint.path} holds it{step} of {args.max_steps}; no encoder.pt yet: continue with m2r pretrain "
                f"--out {out} --resume")  # fmt: skip
    else:
        what = f"it saved no checkpoint yet: start it again with m2r pretrain --out {out} --overwrite"
    return Interrupted(f"stopped by SIGTERM before the end of the run; {what}", 128 + signal.SIGTERM)


def _check_shifts(shifts: dict[str, int], sizes: dict[str, int]) -> None:
    """A crop shift is at most the image size (the window would leave the padded image)."""
    for m, shift in shifts.items():
        if shift > sizes[m]:
            flag = "--shift-padding" if m == "visual" else "--tactile-shift-padding"
            raise InputError(f"{flag} {shift}: expected at most the {m} image size, {sizes[m]} px")


def _validate(trainer: Any, module: Any, datamodule: Any) -> dict[str, float]:
    """Validation metrics now (empty without held-out episodes)."""
    datamodule.setup("validate")
    if datamodule.val_set is None:
        return {}
    results = trainer.validate(module, datamodule=datamodule, verbose=False)
    return {k: float(v) for k, v in (results[0] if results else {}).items()}
