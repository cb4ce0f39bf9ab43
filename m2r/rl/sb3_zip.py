"""Read the encoder of an SB3 model zip (what ``m2r.load_encoder`` does with ``m2r finetune``'s models)."""

from __future__ import annotations

import zipfile
from pathlib import Path
from typing import Any

import torch
from stable_baselines3.common.save_util import load_from_zip_file

from m2r.checkpoint import CheckpointError, encoder_from_state, register_loader
from m2r.nn.encoders import MultimodalEncoder
from m2r.rl.extractor import encoder_spec_from_space

# Where the (first) extractor's encoder sits in the policy's state dict: SAC's actor, or PPO's shared one.
PREFIXES = ("actor.features_extractor.encoder.", "features_extractor.encoder.", "pi_features_extractor.encoder.")


def is_sb3_zip(path: Path) -> bool:
    if not zipfile.is_zipfile(path):
        return False
    with zipfile.ZipFile(path) as zf:
        return "policy.pth" in zf.namelist()


def load_encoder_from_sb3_zip(path: Path, map_location: str | torch.device = "cpu", **_: Any) -> MultimodalEncoder:
    """The policy's (actor's) image encoder of an SB3 model trained with :class:`M2RExtractor`."""
    data, params, _ = load_from_zip_file(path, device="cpu", print_system_info=False)
    state = params.get("policy", {})
    prefix = next((p for p in PREFIXES if any(k.startswith(p) for k in state)), None)
    if prefix is None and (Path(path).parent / "encoder.pt").is_file():
        # a frozen run with cached features: the encoder ran in the env, and the run folder keeps it
        from m2r.checkpoint import load_encoder

        return load_encoder(Path(path).parent / "encoder.pt", map_location=map_location)
    if prefix is None:
        raise CheckpointError(
            f"{path}: an SB3 model whose policy has no m2r encoder (was it trained with m2r.rl.M2RExtractor?)"
        )
    weights = {k[len(prefix) :]: v for k, v in state.items() if k.startswith(prefix)}
    kwargs = (data.get("policy_kwargs") or {}).get("features_extractor_kwargs") or {}
    config = kwargs.get("encoder_config")
    if config is None:  # built from scratch: the architecture follows from the space and the kwargs
        spec = encoder_spec_from_space(data["observation_space"])
        fresh = MultimodalEncoder.build(
            spec, features_dim=kwargs.get("features_dim", 512), architecture=kwargs.get("architecture", "nature")
        )
        config = fresh.config()
    return encoder_from_state(config, weights, str(path))


register_loader("sb3", is_sb3_zip, load_encoder_from_sb3_zip)
