"""Checks of a finetune config before anything is built or written: numbers, env kwargs, the encoder.

Each error names the flag (or file), what was expected and what was given, so ``m2r finetune`` ends
with one line instead of an SB3, Gymnasium or torch traceback from deep inside the run.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from m2r.checks import COUNT, NON_NEGATIVE, POSITIVE, POSITIVE_INT, SEED, THREADS, UNIT, Number, check_values
from m2r.choices import LR_SCHEDULES
from m2r.errors import InputError
from m2r.rl.algorithms import ALGORITHMS
from m2r.run_folder import is_variant

WIDTH = Number(int, 1, 65_536)
NUMBERS: dict[str, Number] = {
    "steps": POSITIVE_INT, "n_envs": Number(int, 1, 256), "frame_stack": POSITIVE_INT, "eval_freq": POSITIVE_INT,
    "feature_stack": POSITIVE_INT, "eval_episodes": POSITIVE_INT, "save_freq": POSITIVE_INT, "image_size": POSITIVE_INT,
    "seed": SEED, "threads": THREADS, "features_dim": WIDTH, "learning_rate": POSITIVE, "batch_size": POSITIVE_INT,
    "gamma": UNIT, "buffer_size": POSITIVE_INT, "learning_starts": COUNT, "tau": UNIT, "train_freq": POSITIVE_INT,
    "target_update_interval": POSITIVE_INT, "n_steps": POSITIVE_INT, "n_epochs": POSITIVE_INT, "gae_lambda": UNIT,
    "clip_range": POSITIVE, "vf_coef": NON_NEGATIVE, "max_grad_norm": POSITIVE, "target_kl": POSITIVE,
    "reward_scale": POSITIVE, "shift_padding": COUNT, "tactile_shift_padding": COUNT, "beta": NON_NEGATIVE,
    "temperature": POSITIVE, "momentum": UNIT, "lambda_vv": NON_NEGATIVE, "lambda_tt": NON_NEGATIVE,
    "lambda_vt": NON_NEGATIVE, "lambda_tv": NON_NEGATIVE, "proj_dim": WIDTH, "hidden_dim": WIDTH,
    "critic_encoder_copy_interval": POSITIVE_INT,
}  # fmt: skip


def check_numbers(cfg: Mapping[str, Any]) -> None:
    """Every numeric option in range (``None``: unset, the default applies)."""
    check_values(dict(cfg), NUMBERS)
    steps = cfg.get("gradient_steps")
    if steps is not None and (isinstance(steps, bool) or not isinstance(steps, int) or (steps < 1 and steps != -1)):
        raise InputError(f"--gradient-steps: expected a whole number >= 1, or -1 (as many as env steps), got {steps!r}")
    ent = cfg.get("ent_coef")
    if ent is not None and not (isinstance(ent, str) and ent.startswith("auto")):
        NON_NEGATIVE.check(ent, "--ent-coef")
    arch = cfg.get("net_arch")
    if arch is not None and (not isinstance(arch, list) or not all(WIDTH._ok(n) for n in arch)):
        raise InputError(f"--net-arch: expected layer sizes, whole numbers from 1 to 65536, got {arch!r}")
    if cfg.get("shape_reward") and cfg.get("gamma") == 1:
        raise InputError("--shape-reward with --gamma 1: the potential is -cost / (1 - gamma); expected gamma < 1")
    if cfg.get("lr_schedule", "constant") not in LR_SCHEDULES:
        raise InputError(f"--lr-schedule: expected one of {', '.join(LR_SCHEDULES)}, got {cfg['lr_schedule']!r}")
    if not is_variant(cfg.get("variant")):
        raise InputError(
            f"--variant: expected a short non-empty text such as 'random-data encoder', got {cfg['variant']!r}"
        )
    if cfg.get("algo") in ALGORITHMS and ALGORITHMS[cfg["algo"]].family == "ppo":
        n_steps, n_envs = cfg.get("n_steps") or 2048, cfg.get("n_envs") or 1
        if n_steps * n_envs < 2:
            raise InputError(f"--n-steps {n_steps} x --n-envs {n_envs}: PPO needs a rollout of 2 or more steps")
        if cfg.get("batch_size") == 1:
            raise InputError("--batch-size 1: PPO normalises advantages over a minibatch; expected 2 or more")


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


def check_config(cfg: Mapping[str, Any]) -> None:
    """All of the above for a new run (a resumed run keeps the config it was checked with)."""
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
