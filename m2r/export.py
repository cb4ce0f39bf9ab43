"""Encoder folders: the shareable form of an encoder, in the layout of Hugging Face / LeRobot models.

``m2r export RUN --out DIR`` writes::

    DIR/config.json         format, architecture per modality (channels, image size, features,
                            normalisation), the loss's weights, what it was trained on
    DIR/model.safetensors   the weights, and nothing else: nothing executes on load
    DIR/README.md           a model card generated from the run (data, steps, probe and retrieval
                            numbers, the command that made it)

``m2r.load_encoder(DIR)`` (and ``M2RExtractor(encoder=DIR)``) reads it back: the config is checked
against the weights before any weight is used, and the encoder checks each observation it is given.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import torch

from m2r.atomic import atomic_path, atomic_write_text
from m2r.checkpoint import FOLDER_CONFIG, CheckpointError, encoder_from_state, is_encoder_folder  # noqa: F401 (its name here)
from m2r.nn.encoders import MultimodalEncoder

FOLDER_FORMAT = "m2r-encoder-folder"
FOLDER_FORMAT_VERSION = 1
CONFIG_JSON = FOLDER_CONFIG
WEIGHTS = "model.safetensors"
CARD = "README.md"


def save_pretrained(
    encoder: MultimodalEncoder, out: str | os.PathLike, info: Mapping[str, Any] | None = None, card: str | None = None
) -> Path:
    """Write ``encoder`` as a folder (config.json, model.safetensors, README.md); ``info`` goes into config.json."""
    from safetensors.torch import save_file

    from m2r import __version__

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    config = {
        "format": FOLDER_FORMAT,
        "format_version": FOLDER_FORMAT_VERSION,
        "m2r_version": __version__,
        "features_dim": encoder.features_dim,
        "encoder": encoder.config(),
        **dict(info or {}),
    }
    state = {k: v.detach().cpu().contiguous() for k, v in encoder.state_dict().items()}
    with atomic_path(out / WEIGHTS) as tmp:
        save_file(state, str(tmp), metadata={"format": FOLDER_FORMAT})
    # not sorted: the order of the modalities is the order of the features
    atomic_write_text(out / CONFIG_JSON, json.dumps(config, indent=2) + "\n")
    atomic_write_text(out / CARD, card if card is not None else model_card(config))
    return out


def load_pretrained(path: str | os.PathLike, map_location: str | torch.device = "cpu") -> MultimodalEncoder:
    """The encoder of an encoder folder; a config that does not fit its weights is one clear error."""
    from safetensors import SafetensorError
    from safetensors.torch import load_file

    path = Path(path)
    config_path, weights = path / CONFIG_JSON, path / WEIGHTS
    try:
        config = json.loads(config_path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise CheckpointError(f"{config_path}: not a readable JSON encoder config ({err})") from None
    if not isinstance(config, dict) or config.get("format") != FOLDER_FORMAT:
        got = config.get("format") if isinstance(config, dict) else type(config).__name__
        raise CheckpointError(f"{config_path}: format {got!r}, expected {FOLDER_FORMAT!r} (written by m2r export)")
    if config.get("format_version") != FOLDER_FORMAT_VERSION:
        raise CheckpointError(
            f"{config_path}: format_version {config.get('format_version')!r} is not supported "
            f"(this m2r reads version {FOLDER_FORMAT_VERSION})"
        )
    if not weights.is_file():
        raise CheckpointError(f"{path}: no {WEIGHTS} beside {CONFIG_JSON}")
    try:
        state = load_file(str(weights), device="cpu")
    except (SafetensorError, OSError, ValueError) as err:
        raise CheckpointError(f"{weights}: not a readable safetensors file ({err})") from None
    _check_weights(config, state, path)
    encoder = encoder_from_state(config["encoder"], state, str(path))
    if encoder.features_dim != config.get("features_dim", encoder.features_dim):
        raise CheckpointError(
            f"{config_path}: features_dim {config['features_dim']} but the encoder it describes gives "
            f"{encoder.features_dim}"
        )
    return encoder.to(map_location)


def _check_weights(config: Mapping[str, Any], state: Mapping[str, torch.Tensor], source: Path) -> None:
    """The config's encoder has exactly these weights, of these shapes (one line naming the first misfit)."""
    try:
        expected = MultimodalEncoder.from_config(config["encoder"]).state_dict()
    except (KeyError, TypeError, ValueError) as err:
        raise CheckpointError(f"{source / CONFIG_JSON}: invalid encoder config: {err}") from None
    missing, extra = sorted(set(expected) - set(state)), sorted(set(state) - set(expected))
    if missing or extra:
        raise CheckpointError(
            f"{source}: {WEIGHTS} does not match {CONFIG_JSON}: "
            + "; ".join(
                part
                for part in (
                    f"{len(missing)} weight(s) missing, e.g. {missing[0]}" if missing else "",
                    f"{len(extra)} unexpected, e.g. {extra[0]}" if extra else "",
                )
                if part
            )
        )
    for key, tensor in expected.items():
        if tuple(state[key].shape) != tuple(tensor.shape):
            raise CheckpointError(
                f"{source}: {WEIGHTS} does not match {CONFIG_JSON}: {key} has shape {tuple(state[key].shape)}, "
                f"the config expects {tuple(tensor.shape)}"
            )


def _fmt(value: Any, digits: int = 3) -> str:
    return f"{value:.{digits}f}" if isinstance(value, float) else str(value)


def _numbers(values: Any) -> str:
    return "[" + ", ".join(f"{v:.3f}" for v in values) + "]"


def model_card(config: Mapping[str, Any]) -> str:
    """A README.md for an encoder folder, from its config.json."""
    enc = config["encoder"]["modalities"]
    shapes = ", ".join(f"{m} ({c['in_channels']}×{c['image_size']}×{c['image_size']})" for m, c in enc.items())
    arch = sorted({c["architecture"] for c in enc.values()})
    train = config.get("training") or {}
    rows = [
        ("modalities", shapes),
        ("architecture", ", ".join(arch)),
        (
            "features",
            f"{config['features_dim']} ({', '.join(m + ': ' + str(c['features_dim']) for m, c in enc.items())})",
        ),
        (
            "normalisation",
            "; ".join(f"{m}: mean {_numbers(c['mean'])}, std {_numbers(c['std'])}" for m, c in enc.items()),
        ),
    ]
    readout = config["encoder"].get("state_readout")
    if readout:
        rows.append(("state readout", f"the last {len(readout['fields'])} features: {', '.join(readout['fields'])}"))
    loss = config.get("loss") or {}
    if loss:
        rows.append(("loss", ", ".join(f"{k} {_fmt(v)}" for k, v in loss.items())))
    for key, label in (("data", "trained on"), ("env", "task"), ("episodes", "episodes"), ("steps", "steps")):
        if train.get(key) is not None:
            rows.append((label, str(train[key])))
    metrics = config.get("metrics") or {}
    for key, value in metrics.items():
        rows.append((key, _fmt(value)))
    table = "\n".join(f"| {k} | {v} |" for k, v in rows)
    command = train.get("command")
    made = f"\n## How it was made\n\n    {command}\n" if command else ""
    return f"""# m2r encoder

A vision-and-touch encoder for visuotactile RL, trained with {config.get("kind", "M2CURL")} and exported by
`m2r export`. It maps a Dict observation (`uint8` HWC images from the env, or float CHW in [0, 1]) to
one feature vector.

| | |
|---|---|
{table}
{made}
## Use

```python
import m2r
encoder = m2r.load_encoder("path/to/this/folder")      # a torch.nn.Module, in eval mode
features = encoder({{"visual": obs["visual"], "tactile": obs["tactile"]}})
# in SB3: policy_kwargs=dict(features_extractor_class=m2r.rl.M2RExtractor,
#                            features_extractor_kwargs=dict(encoder="path/to/this/folder", freeze=True))
```

`model.safetensors` holds weights only; `config.json` says how to rebuild the network around them.
"""
