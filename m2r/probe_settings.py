"""The settings of ``m2r probe`` (its flags are generated from them, :mod:`m2r.cli.probe`); light to import."""

from __future__ import annotations

from dataclasses import dataclass

from m2r.checks import OPEN_FRACTION, POSITIVE, POSITIVE_INT, SEED, THREADS
from m2r.settings import StageSettings, option

PROBE_FILE = "probe.json"  # what --out FOLDER holds, beside config.yaml


def stack_label(feature_stack: int) -> str:
    """What a probe's name adds for its feature stack (``", 3-step feature stack"``; nothing for one frame)."""
    return f", {feature_stack}-step feature stack" if feature_stack > 1 else ""


@dataclass(kw_only=True)
class ProbeSettings(StageSettings):
    """Everything ``m2r probe`` takes (see its ``--help``)."""

    STAGE = "probe"

    encoder: str = option(required=True, help="encoder.pt, a pretrain .ckpt or an SB3 zip")
    trust_pickle: bool = option(
        False,
        action="store_true",
        help="also read a foreign SB3 zip (not from m2r finetune) by unpickling it: this RUNS ANY CODE the file "
        "holds, so only for a file you trust as much as a program (m2r's own files never need it)",
    )
    data: str = option(required=True, help="HDF5 dataset with the state in it")
    test_data: str | None = option(
        None,
        help="score the probe fitted on --data's training episodes on every episode of this dataset instead of "
        "--data's held-out ones (e.g. the states a trained policy visits: m2r collect --policy RUN/model.zip)",
    )
    val_fraction: float | None = option(
        None, type=OPEN_FRACTION, help="held-out episodes (default: the encoder's pretraining split, else 0.1)"
    )
    seed: int | None = option(
        None, type=SEED, help="episode split seed (default: the encoder's pretraining split, else 0)"
    )
    random_init: bool = option(
        False, action="store_true", help="probe a fresh encoder of the same config instead (baseline)"
    )
    init_seed: int = option(0, type=SEED, help="torch seed of --random-init")
    all_fields: bool = option(
        False,
        action="store_true",
        help="average R² over every state field (default: leave out the env's unscored_state)",
    )
    feature_stack: int = option(
        1,
        type=POSITIVE_INT,
        help="probe each frame's features beside those of the K-1 frames before it in its episode (zeros before "
        "its first), as m2r finetune --feature-stack K gives them to the policy: what motion they hold",
    )
    alphas: list[float] | None = option(None, type=POSITIVE, nargs="+", help="ridge strengths to choose from")
    batch_size: int = option(256, type=POSITIVE_INT)
    device: str = option("cpu")
    threads: int | None = option(None, type=THREADS, help="torch CPU threads")
    out: str | None = option(
        None, help="write the result as JSON here: FILE.json, or a folder (its probe.json and config.yaml)"
    )
