"""Encoder checkpoints: the m2r export format and loading from every file m2r writes.

An m2r export (``save_encoder``) is a ``torch.save`` of primitives and tensors only, so that
``torch.load(path, weights_only=True)`` reads it::

    {"format": "m2r-encoder", "format_version": 1, "m2r_version": "...",
     "config": {"modalities": {name: {"in_channels", "image_size", "features_dim",
                                      "architecture", "mean", "std"}}},
     "features_dim": int, "state_dict": {...}, "metadata": {...}}

:func:`load_encoder` dispatches on the file: an m2r export, a Lightning ``.ckpt`` written by
``m2r pretrain`` (the encoder config is in its hyperparameters), or an SB3 model zip, whose loader
(:func:`m2r.rl.zip_encoder.load_encoder_from_sb3_zip`) is named here as ``"module:function"`` and
imported on the first zip, like a Gymnasium entry point: this module imports nothing of ``m2r.rl``,
which builds on it; an encoder folder of ``m2r export`` is read the same way, by
:func:`m2r.export.load_pretrained` named here (``m2r.export`` builds on this module's
:func:`encoder_from_state` and :class:`CheckpointError`). :func:`register_loader` adds file types.

Nothing is unpickled: exports and Lightning checkpoints are read with ``torch.load(...,
weights_only=True)``; an SB3 zip's ``.pth`` entries the same way, its architecture from m2r's own
``m2r.json`` entry or the run's ``config.yaml``, never from the cloudpickles in its ``data``
(:mod:`m2r.rl.sb3_zip`). ``allow_pickle=True`` lets SB3 unpickle a foreign zip: it runs any code the
file holds, so only for files trusted as much as a program.
"""

from __future__ import annotations

import importlib
import os
import zipfile
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import torch

from m2r.atomic import atomic_path
from m2r.nn.encoders import MultimodalEncoder

FORMAT = "m2r-encoder"
FORMAT_VERSION = 1
# Key of the encoder config in the hyperparameters of m2r's LightningModule, and its weights' prefix.
LIGHTNING_CONFIG_KEY = "encoder_config"
LIGHTNING_ENCODER_PREFIX = "model.encoder."

FOLDER_CONFIG = "config.json"  # what makes a folder an encoder folder of `m2r export` (m2r.export's CONFIG_JSON)
# What load_encoder reads, files first (a file is never a folder, so a message about one names its kinds first).
EXPECTED = (
    "an m2r encoder export (m2r.checkpoint.save_encoder, e.g. <run>/encoder.pt), "
    "a Lightning checkpoint from `m2r pretrain` (<run>/checkpoints/*.ckpt), "
    "an SB3 model zip from `m2r finetune`, "
    f"or an encoder folder from `m2r export` ({FOLDER_CONFIG} + model.safetensors)"
)


class CheckpointError(ValueError):
    """A file that is not (or not a valid) checkpoint: an encoder, a model zip, a replay buffer."""


def save_encoder(
    path: str | os.PathLike, encoder: MultimodalEncoder, metadata: Mapping[str, Any] | None = None
) -> Path:
    """Write ``encoder`` as an m2r export (atomic: through a temporary file and a rename)."""
    from m2r import __version__

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "m2r_version": __version__,
        "config": encoder.config(),
        "features_dim": encoder.features_dim,
        "state_dict": {k: v.detach().cpu().contiguous() for k, v in encoder.state_dict().items()},
        "metadata": dict(metadata or {}),
    }
    with atomic_path(path) as tmp:
        torch.save(payload, tmp)
    return path


def encoder_from_state(
    config: Mapping[str, Any], state_dict: Mapping[str, torch.Tensor], source: str
) -> MultimodalEncoder:
    """Rebuild a :class:`MultimodalEncoder` from its config and weights (errors name ``source``)."""
    try:
        encoder = MultimodalEncoder.from_config(config)
    except (KeyError, TypeError, ValueError) as err:
        raise CheckpointError(f"{source}: invalid encoder config {dict(config)!r}: {err}") from None
    try:
        encoder.load_state_dict(state_dict)
    except RuntimeError as err:
        raise CheckpointError(f"{source}: weights do not match the encoder config: {err}") from None
    return encoder


def _from_export(obj: dict[str, Any], source: str) -> MultimodalEncoder:
    version = obj.get("format_version")
    if version != FORMAT_VERSION:
        raise CheckpointError(
            f"{source}: m2r encoder format_version {version!r} is not supported "
            f"(this m2r reads version {FORMAT_VERSION})"
        )
    return encoder_from_state(obj["config"], obj["state_dict"], source)


def _from_lightning(obj: dict[str, Any], source: str) -> MultimodalEncoder:
    hparams = obj.get("hyper_parameters") or {}
    config = hparams.get(LIGHTNING_CONFIG_KEY)
    if config is None:
        raise CheckpointError(
            f"{source}: a Lightning checkpoint without '{LIGHTNING_CONFIG_KEY}' in its hyperparameters; "
            f"expected one written by `m2r pretrain`"
        )
    n = len(LIGHTNING_ENCODER_PREFIX)
    state = {k[n:]: v for k, v in obj["state_dict"].items() if k.startswith(LIGHTNING_ENCODER_PREFIX)}
    encoder = encoder_from_state(config, state, source)
    if not hparams.get("state_readout"):
        return encoder
    try:
        return readout_from_state_head(encoder, obj["state_dict"], hparams.get("state_names"))
    except (KeyError, ValueError, RuntimeError) as err:
        raise CheckpointError(f"{source}: a state_readout checkpoint whose state head does not load: {err}") from None


def readout_from_state_head(
    encoder: MultimodalEncoder, module_state: Mapping[str, torch.Tensor], names: Sequence[str] | None
) -> MultimodalEncoder:
    """``encoder`` followed by the rows of the pretraining module's state head (``state_head.linear.*``) for the
    fields its ``state_head.mask`` keeps; ``names`` name the state's fields (``state[i]`` without them)."""
    mask = module_state["state_head.mask"] > 0
    names = list(names) if names else [f"state[{i}]" for i in range(len(mask))]
    if len(names) != len(mask):
        raise ValueError(f"{len(names)} state names for a head of {len(mask)} fields")
    fields = [name for name, keep in zip(names, mask.tolist()) if keep]
    weight, bias = module_state["state_head.linear.weight"], module_state["state_head.linear.bias"]
    return encoder.with_state_readout(fields, weight[mask], bias[mask])


def is_encoder_folder(path: str | os.PathLike) -> bool:
    """A folder with an encoder folder's ``config.json`` (:mod:`m2r.export`)."""
    return Path(path).is_dir() and (Path(path) / FOLDER_CONFIG).is_file()


def is_sb3_zip(path: Path) -> bool:
    """A zip with SB3's ``policy.pth`` entry."""
    if not zipfile.is_zipfile(path):
        return False
    with zipfile.ZipFile(path) as zf:
        return "policy.pth" in zf.namelist()


Loader = Callable[..., torch.nn.Module]

# name -> (sniff(path) -> bool, load(path, **kwargs) -> module, or its "module:function"). Tried in
# order before the torch-file formats. Named by string, the loaders of the layers above (m2r.export's encoder
# folders, m2r.rl's model zips) are imported on first use: this module imports neither (both build on it).
_LOADERS: dict[str, tuple[Callable[[Path], bool], Loader | str]] = {
    "folder": (is_encoder_folder, "m2r.export:load_pretrained"),
    "sb3": (is_sb3_zip, "m2r.rl.zip_encoder:load_encoder_from_sb3_zip"),
}


def register_loader(name: str, sniff: Callable[[Path], bool], load: Loader | str) -> None:
    """Teach :func:`load_encoder` a file type: ``sniff(path)`` spots it, ``load(path, **kw)`` loads it
    (``load`` may be the ``"module:function"`` of one, imported when a file needs it)."""
    _LOADERS[name] = (sniff, load)


def _loader(path: Path, load: Loader | str) -> Loader:
    if callable(load):
        return load
    module, _, name = load.partition(":")
    try:
        return getattr(importlib.import_module(module), name)
    except ImportError as err:
        raise CheckpointError(
            f"{path}: its loader {load} is not available in this installation ({err.__class__.__name__}: {err})"
        ) from None


def load_encoder(
    path: str | os.PathLike,
    map_location: str | torch.device = "cpu",
    freeze: bool = False,
    allow_pickle: bool = False,
) -> torch.nn.Module:
    """The encoder in ``path`` as a :class:`MultimodalEncoder` (``features_dim``, obs dict → features).

    Accepts an encoder folder from ``m2r export`` (:mod:`m2r.export`), an m2r export, a Lightning
    ``.ckpt`` from ``m2r pretrain`` or an SB3 model zip from
    ``m2r finetune``, all read as tensors and plain values only. The module is returned in eval mode;
    ``freeze=True`` also turns off its gradients. ``allow_pickle=True`` also reads a foreign SB3 zip
    (one m2r did not write) by letting SB3 unpickle it: that runs any code the file's author put in
    it, so pass it only for a file you trust as much as a program.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file; expected {EXPECTED}")
    encoder: torch.nn.Module | None = None
    for sniff, load in _LOADERS.values():
        if sniff(path):
            options = {"allow_pickle": True} if allow_pickle and not path.is_dir() else {}
            encoder = _loader(path, load)(path, map_location=map_location, **options)
            break
    if encoder is None and path.is_dir():
        raise CheckpointError(f"{path}: a folder without {FOLDER_CONFIG}; expected {EXPECTED}")
    if encoder is None:
        encoder = _load_torch_file(path, map_location)
    encoder = encoder.to(map_location).eval()
    if freeze:
        encoder.requires_grad_(False)
    return encoder


def _load_torch_file(path: Path, map_location: str | torch.device) -> MultimodalEncoder:
    try:
        obj = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises several types for non-torch or unsafe files
        raise CheckpointError(
            f"{path}: cannot be read as a torch checkpoint ({err.__class__.__name__}); expected {EXPECTED}"
        ) from None
    source = str(path)
    if isinstance(obj, dict) and obj.get("format") == FORMAT:
        return _from_export(obj, source)
    if isinstance(obj, dict) and "pytorch-lightning_version" in obj:
        return _from_lightning(obj, source)
    found = f"a dict with keys {sorted(map(str, obj))[:8]}" if isinstance(obj, dict) else type(obj).__name__
    raise CheckpointError(f"{path}: not an encoder checkpoint (found {found}); expected {EXPECTED}")


def _torch_dict(path: Path) -> dict[str, Any]:
    """A torch file's top-level dict (empty for an SB3 zip, a folder, or a file torch cannot read)."""
    if is_sb3_zip(path) or path.is_dir():
        return {}
    try:
        obj = torch.load(path, map_location="cpu", weights_only=True)
    except Exception:  # not a torch file: load_encoder reports that properly
        return {}
    return obj if isinstance(obj, dict) else {}


def pretraining_metadata(path: str | os.PathLike) -> dict[str, Any]:
    """What ``m2r pretrain`` recorded in the export ``path`` (its ``summary.json``: ``global_step``, ``data``,
    ``split``, the ``initial`` and ``final`` validation metrics); empty for other files."""
    obj = _torch_dict(Path(path))
    metadata = obj.get("metadata") if obj.get("format") == FORMAT else None
    return dict(metadata) if isinstance(metadata, Mapping) else {}


def pretraining_split(path: str | os.PathLike) -> dict[str, Any] | None:
    """``{"val_fraction", "seed"}`` of the episode split ``m2r pretrain`` trained ``path`` with, if it says.

    Read from an export's metadata or a Lightning checkpoint's datamodule hyperparameters; None for
    other files (an SB3 zip, an export made elsewhere), which carry no pretraining split.
    """
    obj = _torch_dict(Path(path))
    if obj.get("format") == FORMAT:
        split = obj.get("metadata", {}).get("split")
    else:
        split = obj.get("datamodule_hyper_parameters")
    if not isinstance(split, Mapping) or not {"val_fraction", "seed"} <= set(split):
        return None
    return {"val_fraction": float(split["val_fraction"]), "seed": int(split["seed"])}
