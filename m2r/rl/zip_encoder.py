"""The encoder of an SB3 model zip: what :func:`m2r.load_encoder` returns for a ``model.zip``.

:mod:`m2r.checkpoint` names :func:`load_encoder_from_sb3_zip` as its loader for SB3 zips and imports
this module only when it meets one, so the checkpoint layer does not depend on ``m2r.rl``. The zip is
read as tensors (:mod:`m2r.rl.sb3_zip`); a zip m2r wrote before its ``m2r.json`` entry has its model
rebuilt from the run's ``config.yaml`` (:func:`m2r.rl.loading.load_model`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import torch

from m2r.checkpoint import CheckpointError, encoder_from_state, load_encoder
from m2r.nn.encoders import MultimodalEncoder
from m2r.rl.extractor import encoder_spec_from_space
from m2r.rl.loading import load_run_model
from m2r.rl.sb3_zip import M2R_ENTRY, policy_extractor, read_model_zip, run_config
from m2r.run_folder import CONFIG_FILE, ENCODER_FILE

# Where the (first) extractor's encoder sits in the policy's state dict: SAC's actor, or PPO's shared one.
PREFIXES = ("actor.features_extractor.encoder.", "features_extractor.encoder.", "pi_features_extractor.encoder.")
PICKLE_RISK = (
    "unpickling runs any code the file's author put in it: opt in only for a file you trust as much as a "
    "program (m2r.load_encoder(path, allow_pickle=True), m2r probe --trust-pickle)"
)


def _encoder_weights(
    path: Path, state: Mapping[str, torch.Tensor], map_location: str | torch.device
) -> dict[str, torch.Tensor] | MultimodalEncoder:
    """The policy encoder's weights in ``state`` (prefix removed), or the run's own ``encoder.pt`` when
    the policy has none (a frozen run with cached features: the encoder ran in the env)."""
    prefix = next((p for p in PREFIXES if any(str(k).startswith(p) for k in state)), None)
    if prefix is None and (path.parent / ENCODER_FILE).is_file():
        return load_encoder(path.parent / ENCODER_FILE, map_location=map_location)
    if prefix is None:
        raise CheckpointError(
            f"{path}: an SB3 model whose policy has no m2r encoder (was it trained with m2r.rl.M2RExtractor?)"
        )
    return {k[len(prefix) :]: v for k, v in state.items() if str(k).startswith(prefix)}


def load_encoder_from_sb3_zip(
    path: Path, map_location: str | torch.device = "cpu", allow_pickle: bool = False, **_: Any
) -> MultimodalEncoder:
    """The policy's (actor's) image encoder of an SB3 model trained with :class:`M2RExtractor`.

    Read with tensors only: its architecture comes from the zip's ``m2r.json`` (m2r writes it), else
    from the model rebuilt from ``config.yaml`` beside the zip; a frozen run with cached features
    (no encoder in the policy) gives the run's ``encoder.pt``. ``allow_pickle=True`` reads a foreign
    SB3 zip the SB3 way instead, unpickling its ``data`` (see :data:`PICKLE_RISK`).
    """
    path = Path(path)
    if allow_pickle:
        return _load_encoder_unpickling(path)
    z = read_model_zip(path)
    state = z.params.get("policy")
    if not isinstance(state, Mapping):
        raise CheckpointError(f"{path}: policy.pth is a {type(state).__name__}, expected a state dict")
    weights = _encoder_weights(path, state, map_location)
    if isinstance(weights, MultimodalEncoder):
        return weights
    config = None if z.m2r is None else z.m2r.get("encoder_config")
    if config is not None:
        return encoder_from_state(config, weights, str(path))
    if not (path.parent / CONFIG_FILE).is_file():
        raise CheckpointError(
            f"{path}: an SB3 zip with neither m2r's {M2R_ENTRY} entry nor a {CONFIG_FILE} beside it, so its "
            f"encoder's architecture is only in the zip's pickles, which m2r does not load; {PICKLE_RISK}"
        )
    # a model.zip of an m2r run from before m2r.json: rebuild the model from the run's config
    cfg = run_config(path)
    model, env = load_run_model(path, int(cfg.get("seed") or 0), "cpu", cfg)
    env.close()
    encoder = policy_extractor(model).encoder
    return encoder_from_state(encoder.config(), encoder.state_dict(), str(path))


def _load_encoder_unpickling(path: Path) -> MultimodalEncoder:
    """SB3's own reading of the zip (``load_from_zip_file`` unpickles ``data``): trusted files only."""
    from stable_baselines3.common.save_util import load_from_zip_file

    data, params, _ = load_from_zip_file(path, device="cpu", print_system_info=False)
    weights = _encoder_weights(path, params.get("policy", {}), "cpu")
    if isinstance(weights, MultimodalEncoder):
        return weights
    kwargs = ((data or {}).get("policy_kwargs") or {}).get("features_extractor_kwargs") or {}
    config = kwargs.get("encoder_config")
    if config is None:  # built from scratch: the architecture follows from the space and the kwargs
        spec = encoder_spec_from_space(data["observation_space"])
        fresh = MultimodalEncoder.build(
            spec, features_dim=kwargs.get("features_dim", 512), architecture=kwargs.get("architecture", "nature")
        )
        config = fresh.config()
    return encoder_from_state(config, weights, str(path))
