"""The settings of one pretraining run (``m2r pretrain``), with the library's defaults; light to import.

Each field of :class:`PretrainSettings` is one ``m2r pretrain`` flag (type, default, choices, help beside
it: :func:`m2r.settings.option`), one preset key and one key of the run's ``config.yaml``;
:func:`m2r.pretrain.pretrain` takes the settings, or the same options as keyword arguments.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

from m2r.checks import COUNT, FRACTION, NON_NEGATIVE, POSITIVE, POSITIVE_INT, SEED, THREADS, UNIT, WIDTH, Number
from m2r.choices import ARCHITECTURES
from m2r.settings import LAMBDA_KEYS, M2CURLSettings, StageSettings, as_text, lambda_option, option

MODALITIES = ("visual", "tactile")
_M2CURL = M2CURLSettings()


def devices_value(value: str) -> int | str:
    """``--devices``: a number of devices, or Lightning's text (``auto``, ``0,1``)."""
    return int(value) if value.lstrip("-").isdigit() else value


def int_or_float(value: str) -> int | float:
    """``--limit-val-batches``: a whole number of batches, or a fraction."""
    return float(value) if any(c in value for c in ".eE") else int(value)


@dataclass(frozen=True)
class PretrainSettings(StageSettings):
    """Everything ``m2r pretrain`` takes (see its ``--help``); ``data`` and ``out`` are required."""

    STAGE = "pretrain"

    data: str | list[str] = option(  # several: one dataset of them all
        group="data", type=str, nargs="+",
        help="HDF5 dataset: a file, a folder of shards or a glob; several: one dataset of them all (a --resume: "
        "the run's)",
    )  # fmt: skip
    out: str = option(required=True, help="run folder (checkpoints, logs, encoder.pt)")
    modalities: list[str] = option(list(MODALITIES), choices=MODALITIES, help="image modalities to encode (visual, "
                                   "tactile); one alone is single-modality CURL")  # fmt: skip
    frame_stack: int = option(1, type=POSITIVE_INT, help="stack k consecutive frames as channels")
    val_fraction: float = option(0.1, type=FRACTION, help="fraction of episodes held out")
    batch_size: int = option(128, type=POSITIVE_INT)
    val_batch_size: int = option(64, type=POSITIVE_INT, help="held-out batch size (chance = 1/B)")
    num_workers: int = option(0, type=Number(int, 0, 256), help="DataLoader worker processes")
    cache: bool = option(False, help="load the frames into RAM first")
    # model
    architecture: str = option("nature", group="model", choices=ARCHITECTURES, help="encoder conv stack")
    features_dim: int = option(512, type=WIDTH, help="features per modality")
    proj_dim: int = option(_M2CURL.proj_dim, type=WIDTH, help="output size of the projection heads")
    hidden_dim: int = option(_M2CURL.hidden_dim, type=WIDTH, help="hidden size of the projection heads")
    normalize: str = option("dataset", choices=("dataset", "none"),
                            help="per-channel mean/std from the training frames, or none (pixels/255)")  # fmt: skip
    norm_frames: int = option(2048, type=POSITIVE_INT, help="frames sampled for the statistics")
    channels_last: bool = option(True, help="channels-last conv weights")
    # loss (flat, as config.yaml stores them)
    lambda_vv: float = lambda_option("vv", group="loss (the paper's L_MM)", type=NON_NEGATIVE)
    lambda_tt: float = lambda_option("tt", type=NON_NEGATIVE)
    lambda_vt: float = lambda_option("vt", type=NON_NEGATIVE)
    lambda_tv: float = lambda_option("tv", type=NON_NEGATIVE)
    temperature: float = option(_M2CURL.temperature, type=POSITIVE, help="InfoNCE temperature τ")
    momentum: float = option(_M2CURL.momentum, type=UNIT, help="EMA coefficient α of the momentum side")
    state_weight: float = option(
        0.0, type=NON_NEGATIVE,
        help="weight of an auxiliary loss beside L_MM: a linear head regresses the dataset's privileged state "
        "(standardised) from the features, so they hold it linearly; the policy still sees only images (0: L_MM alone)",
    )  # fmt: skip
    state_readout: bool = option(
        False,
        help="the encoder keeps the state loss's head: it appends its estimate of the moving state fields "
        "(standardised) to the image features, so a policy sees the state as read off its own images "
        "(needs --state-weight > 0)",
    )  # fmt: skip
    shift_padding: int | None = option(  # None: image size / 16
        None, type=COUNT, renamed=("--crop-padding",),
        help="random shift of the visual images (random crop of the two views), in pixels (default: image size / 16)",
    )  # fmt: skip
    tactile_shift_padding: int | None = option(  # None: image size / 64
        None, type=COUNT, renamed=("--tactile-crop-padding",),
        help="random shift of the tactile images, in pixels (default: image size / 64, docs/pretrain.md)",
    )  # fmt: skip
    # optimisation
    lr: float = option(1e-3, group="optimisation", type=POSITIVE)
    weight_decay: float = option(0.0, type=NON_NEGATIVE)
    lr_schedule: str = option("constant", choices=("constant", "cosine"))
    warmup_steps: int = option(0, type=COUNT)
    seed: int = option(0, type=SEED)
    threads: int | None = option(None, type=THREADS, help="torch CPU threads (default: all usable)")
    # trainer (lightning.Trainer's)
    max_steps: int = option(10_000, group="trainer (passed to lightning.Trainer)", type=POSITIVE_INT)
    accelerator: str = option("auto")
    devices: int | str = option("auto", type=devices_value)
    strategy: str = option("auto")
    precision: str = option("32-true")
    num_nodes: int = option(1, type=POSITIVE_INT)
    accumulate_grad_batches: int = option(1, type=POSITIVE_INT)
    gradient_clip_val: float | None = option(None, type=POSITIVE)
    log_every_n_steps: int = option(50, type=POSITIVE_INT)
    val_every: int = option(500, type=POSITIVE_INT, help="validate every N training steps")
    limit_val_batches: int | float = option(1.0, type=int_or_float, help="int: batches; float: fraction")
    ckpt_every: int = option(1000, type=POSITIVE_INT, help="save checkpoints/last.ckpt every N steps")
    progress_bar: bool = option(True)
    # "last": <out>/checkpoints/last.ckpt, or a .ckpt path
    resume: str | None = option(None, nargs="?", const="last", metavar="CKPT",
                                help="continue a run: <out>/checkpoints/last.ckpt, or the given .ckpt")  # fmt: skip
    overwrite: bool = option(False, action="store_true", help="replace the run already in --out")

    def __post_init__(self) -> None:
        if isinstance(self.data, (list, tuple)):  # several datasets (m2r pretrain --data A B); one stays a path
            data = [os.fspath(d) for d in self.data]
            object.__setattr__(self, "data", data[0] if len(data) == 1 else data)
        as_text(self, "data", "out", "resume")

    def m2curl(self) -> M2CURLSettings:
        """The loss's settings."""
        keys = (*LAMBDA_KEYS, "temperature", "momentum", "proj_dim", "hidden_dim")
        return M2CURLSettings.from_flat({k: getattr(self, k) for k in keys})
