"""What ``m2r pretrain`` checks of its run folder before training, and what a resume continues: ``--out`` new,
replaced (``--overwrite``) or resumed, never silently reused; the checkpoint a ``--resume`` continues from, and
the model and data options it fixes, with the run's own ``config.yaml`` values for the options not given."""

from __future__ import annotations

import dataclasses
import os
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from m2r.errors import InputError, M2RWarning
from m2r.pretrain.settings import PretrainSettings
from m2r.run_folder import folder_entries
from m2r.settings import upgrade_keys

# Options a resume takes from the checkpoint: they define the model, its loss and the data it sees.
MODEL_OPTIONS = ("proj_dim", "hidden_dim", "momentum", "temperature", "lambda_vv", "lambda_tt", "lambda_vt",
                 "lambda_tv", "shift_padding", "tactile_shift_padding", "lr", "weight_decay", "lr_schedule",
                 "warmup_steps", "seed", "channels_last", "state_weight", "state_readout")  # fmt: skip
DATA_OPTIONS = ("modalities", "frame_stack", "batch_size", "val_batch_size", "val_fraction", "seed")


def _where(path: Path, given: str) -> str:
    """``path`` absolute, saying when a relative one was taken from the current folder."""
    note = "" if Path(given).is_absolute() else f" (--out {given} taken from the current folder {Path.cwd()})"
    return f"{path.absolute()}{note}"


def resume_path(args: PretrainSettings, out: Path) -> tuple[Path | None, PretrainSettings]:
    """The checkpoint ``--resume`` continues from, and the run's settings; nothing to resume is an error, never a
    fresh run. A run folder that saved no checkpoint yet is started again from step 0 with its config (the
    settings returned say so: no resume, overwrite)."""
    if args.resume is None:
        return None, args
    if args.overwrite:
        raise InputError("--resume and --overwrite exclude each other")
    if args.resume != "last":
        path = Path(args.resume)
        if not path.is_file():
            raise InputError(f"--resume {args.resume}: no such checkpoint file ({path.absolute()})")
        return path, args
    path = out / "checkpoints" / "last.ckpt"
    if path.is_file():
        return path, args
    if out.is_dir() and (out / "config.yaml").is_file() and is_run_folder(out):  # stopped before a checkpoint
        warnings.warn(f"--resume: {out} has saved no checkpoint yet (it stopped before its first one): starting it "
                      "again from step 0 with its config.yaml", M2RWarning, stacklevel=3)  # fmt: skip
        return None, dataclasses.replace(args, resume=None, overwrite=True)  # replaced by itself, from step 0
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


def run_config(values: Mapping[str, Any]) -> dict[str, Any]:
    """The ``config.yaml`` of the run a ``--resume`` continues (``{}`` for a new run or none readable): that of
    ``--out``, or of the run whose ``checkpoints/`` holds a given ``.ckpt``."""
    if not (values.get("resume") and values.get("out")):
        return {}
    import yaml

    from m2r.run_folder import read_config

    ckpt = Path(str(values["resume"]))  # "last", or a .ckpt
    run = ckpt.parent.parent if ckpt.parent.name == "checkpoints" else Path(values["out"])
    try:
        saved = read_config(run)
    except (OSError, yaml.YAMLError):  # nothing to take: resume_path and check_out say what is wrong
        return {}
    return upgrade_keys(saved) if isinstance(saved, dict) else {}


def with_saved_options(
    values: dict[str, Any], saved: Mapping[str, Any], given: set[str] | None, cls: type = PretrainSettings
) -> dict[str, Any]:
    """On ``--resume``, the options the user did not set (``--data``, ``--max-steps``, ...) from the run's
    ``config.yaml`` (``saved``), as ``m2r finetune --resume`` does: the run continues to its own target, not
    to the default. ``given``: the options the user set (``None``: those in ``values``)."""
    known = {f.name for f in dataclasses.fields(cls)} - {"resume", "overwrite", "out"}
    given = set(values) if given is None else given
    return {**values, **{k: v for k, v in saved.items() if k in known and k not in given}}


def check_out(args: PretrainSettings, out: Path, resume: Path | None) -> bool:
    """Whether ``out`` holds a run that ``--overwrite`` replaces; refuses to replace anything silently."""
    if is_launched_rank():
        return False
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out} is a file; expected a run folder (new, empty, or one of m2r pretrain)")
    if not out.is_dir() or not folder_entries(out):
        return False
    if not is_run_folder(out):
        names = [p.name for p in folder_entries(out)]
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


def read_checkpoint(path: Path) -> dict[str, Any]:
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
    hparams, data = upgrade_keys(ckpt["hyper_parameters"]), ckpt.get("datamodule_hyper_parameters") or {}
    encoders = hparams["encoder_config"]["modalities"]
    first = next(iter(encoders.values()))
    plain = all(set(e.get("mean", [0])) == {0} and set(e.get("std", [1])) == {1} for e in encoders.values())
    options = {k: hparams[k] for k in MODEL_OPTIONS if k in hparams}
    options |= {k: data[k] for k in DATA_OPTIONS if k in data}
    options["modalities"] = list(data.get("modalities", encoders))
    options |= {"features_dim": first["features_dim"], "architecture": first["architecture"]}
    options["normalize"] = "none" if plain else "dataset"
    return options


def adopt_checkpoint(
    args: PretrainSettings, ckpt: dict[str, Any], saved: Mapping[str, Any], given: set[str] | None
) -> PretrainSettings:
    """``args`` with the run options of the checkpoint (what the run is); warns about flags that differ.
    ``saved``: the run's config.yaml (:func:`run_config`), where alone norm_frames is."""
    options = _checkpoint_options(ckpt)
    if "norm_frames" in saved:
        options.setdefault("norm_frames", saved["norm_frames"])
    given = set(options) if given is None else given
    ignored = []
    for key, value in options.items():
        if key in given and _differs(getattr(args, key, None), value):
            ignored.append(f"--{key.replace('_', '-')} {_show(getattr(args, key))} (the run has {_show(value)})")
    if ignored:
        warnings.warn(f"--resume keeps the checkpoint's model and data options; ignored: {'; '.join(ignored)}",
                      M2RWarning, stacklevel=2)  # fmt: skip
    return dataclasses.replace(args, **{k: list(v) if isinstance(v, tuple) else v for k, v in options.items()})


def _differs(a: Any, b: Any) -> bool:
    if isinstance(a, (list, tuple)) or isinstance(b, (list, tuple)):
        return list(a or []) != list(b or [])
    return a != b


def _show(value: Any) -> str:
    return " ".join(map(str, value)) if isinstance(value, (list, tuple)) else str(value)
