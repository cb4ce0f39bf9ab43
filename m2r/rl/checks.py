"""Checks of a finetune config before anything is built or written: numbers, env kwargs, the encoder.

Each error names the flag (or file), what was expected and what was given, so ``m2r finetune`` ends
with one line instead of an SB3, Gymnasium or torch traceback from deep inside the run.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from m2r.checks import Number
from m2r.errors import InputError
from m2r.rl.algorithms import ALGORITHMS
from m2r.rl.settings import FinetuneSettings
from m2r.settings import check_fields

# the range of each numeric option: the ``check`` of its FinetuneSettings field
NUMBERS: dict[str, Number] = {
    f.name: f.metadata["check"]
    for f in dataclasses.fields(FinetuneSettings)
    if isinstance(f.metadata.get("check"), Number)
}


def check_numbers(cfg: FinetuneSettings | Mapping[str, Any]) -> None:
    """Every option valid alone (its range, choice or check: ``None`` is unset, the default applies), and
    together (shaping needs gamma < 1, PPO a rollout of 2 or more steps)."""
    cfg = cfg.config() if isinstance(cfg, FinetuneSettings) else cfg
    check_fields(FinetuneSettings, cfg)  # each option alone: its range, choices or check
    if cfg.get("shape_reward") and cfg.get("gamma") == 1:
        raise InputError("--shape-reward with --gamma 1: the potential is -cost / (1 - gamma); expected gamma < 1")
    if cfg.get("shape_per_goal") and not cfg.get("shape_reward"):
        raise InputError("--shape-per-goal changes how --shape-reward shapes; expected --shape-reward with it")
    base = ALGORITHMS[cfg["algo"]].base if cfg.get("algo") in ALGORITHMS else None
    if base is not None and not base.off_policy:  # learns from rollouts (PPO)
        n_steps, n_envs = cfg.get("n_steps") or 2048, cfg.get("n_envs") or 1
        if n_steps * n_envs < 2:
            raise InputError(f"--n-steps {n_steps} x --n-envs {n_envs}: {base.display} needs a rollout of 2 or more "
                             "steps")  # fmt: skip
        if cfg.get("batch_size") == 1:
            raise InputError(f"--batch-size 1: {base.display} normalises advantages over a minibatch; expected 2 or "
                             "more")  # fmt: skip


def observation_space(cfg: Mapping[str, Any]) -> Any:
    """The run's env observation space, from one env built and closed (errors name the env kwargs)."""
    from m2r.tasks import make_env

    kwargs = cfg.get("env_kwargs") or {}
    if not isinstance(kwargs, Mapping):
        raise InputError(f"--env-kwargs: expected a JSON object, got {type(kwargs).__name__} {kwargs!r}")
    env = make_env(cfg["env"], {"obs_mode": cfg["obs_mode"], "image_size": cfg["image_size"], **kwargs})
    try:
        return env.observation_space
    finally:
        env.close()


def check_encoder_fits(encoder: Any, source: str, space: Any, cfg: Mapping[str, Any]) -> None:
    """The encoder takes the images the env gives: its modalities, image size and (stacked) channels."""
    images = {k: s.shape for k, s in getattr(space, "spaces", {}).items() if len(s.shape) == 3}
    missing = [m for m in encoder.modalities if m not in images]
    if missing:
        raise InputError(
            f"--encoder {source} encodes {', '.join(encoder.modalities)} but --obs-mode {cfg['obs_mode']} gives "
            f"{', '.join(sorted(images)) or 'no images'}: expected an encoder of {', '.join(sorted(images)) or '-'}"
        )
    stack = int(cfg.get("frame_stack") or 1)
    for m, enc in encoder.encoders.items():
        h, w, c = images[m]
        if (enc.image_size, enc.image_size) != (h, w):
            raise InputError(f"--encoder {source} takes {m} images of {enc.image_size}x{enc.image_size}, "
                             f"--image-size {cfg['image_size']} gives {h}x{w}")  # fmt: skip
        if enc.in_channels != c * stack:
            raise InputError(f"--encoder {source} takes {enc.in_channels} {m} channels, the env gives {c} x "
                             f"--frame-stack {stack} = {c * stack}")  # fmt: skip


def check_config(cfg: FinetuneSettings | Mapping[str, Any]) -> None:
    """All of the above for a new run (a resumed run keeps the config it was checked with)."""
    cfg = cfg.config() if isinstance(cfg, FinetuneSettings) else cfg
    check_numbers(cfg)
    stack = int(cfg.get("feature_stack") or 1)
    if stack > 1 and not (cfg.get("mode") == "frozen" and cfg.get("cache_features", True)):
        raise InputError(
            f"--feature-stack {stack} stacks cached frozen features: expected --mode frozen with --cache-features, "
            f"got --mode {cfg.get('mode')} (for images, use --frame-stack)"
        )
    if cfg.get("resume"):
        return
    space = observation_space(cfg)
    if not cfg.get("encoder"):  # a new encoder of --architecture: the images must be large enough for it
        from m2r.nn.encoders import check_image_size

        for key, s in getattr(space, "spaces", {}).items():
            if len(s.shape) == 3 and key in ("visual", "tactile"):
                check_image_size(min(s.shape[:2]), cfg.get("architecture") or "nature")
    if cfg.get("encoder"):
        from m2r.checkpoint import load_encoder

        check_encoder_fits(load_encoder(cfg["encoder"]), str(cfg["encoder"]), space, cfg)
