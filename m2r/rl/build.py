"""A run's envs and SB3 model from its settings: the mode checked against the algorithm and the encoder, the
envs as the model sees them (frame stack, cached frozen features, normalisation), the model with its pretrained
weights. Training (:mod:`m2r.rl.train`) and loading a saved run (:mod:`m2r.rl.loading`) both build on it.
"""

from __future__ import annotations

import inspect
import os
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.utils import LinearSchedule
from stable_baselines3.common.vec_env import VecFrameStack

from m2r.checkpoint import load_encoder
from m2r.errors import M2RWarning
from m2r.rl.algorithms import ALGOS, MODES, algorithm
from m2r.rl.envs import make_vec_env
from m2r.rl.extractor import M2RExtractor
from m2r.rl.features import FrozenFeatures
from m2r.rl.normalize import load_normalization, uses_normalization, wrap_normalization
from m2r.rl.settings import FinetuneSettings
from m2r.run_folder import ENCODER_FILE, NORMALIZE_FILE


class FinetuneError(ValueError):
    """Options that do not make a valid run."""


Config = FinetuneSettings | Mapping[str, Any]  # a run's settings, or its options (a config.yaml, a caller's dict)


def resolve_mode(cfg: Config) -> str:
    """The run's mode, checked against the algorithm, the encoder and the observation mode."""
    s = FinetuneSettings.coerce(cfg)
    name, mode, encoder = s.algo, s.mode, s.encoder
    if name not in ALGOS:
        raise FinetuneError(f"unknown algo {name!r}; expected one of {ALGOS}")
    algo = algorithm(name)
    if mode is None:
        mode = algo.default_mode(encoder)
    if mode not in MODES:
        raise FinetuneError(f"unknown mode {mode!r}; expected one of {MODES}")
    if algo.contrastive != (mode == "joint"):
        joint = " / ".join(a for a in ALGOS if algorithm(a).contrastive)
        raise FinetuneError(
            f"mode {mode!r} with algo {name!r}: joint mode (L_MM trained online with the RL loss) is what "
            f"{joint} do, and they only run in it"
        )
    if mode in ("frozen", "finetune") and not encoder:
        raise FinetuneError(f"mode {mode!r} needs --encoder PATH (an m2r pretrain export or checkpoint)")
    if mode == "scratch" and encoder:
        raise FinetuneError("--encoder given with mode 'scratch'; use --mode frozen or finetune")
    if s.obs_mode == "state" and (mode != "scratch" or algo.image_only):
        plain = " or ".join(a for a in ALGOS if not algorithm(a).image_only)
        raise FinetuneError(f"state observations have no images: use --algo {plain} in mode scratch")
    return mode


def _algo_kwargs(s: FinetuneSettings) -> dict[str, Any]:
    """The arguments of the run's SB3 algorithm (those of its family that are set, and m2r's additions)."""
    algo = algorithm(s.algo)
    kwargs = {k: getattr(s, k) for k in algo.base.hyperparameters if getattr(s, k) is not None}
    if s.lr_schedule == "linear":  # SB3 calls it with the progress left, 1 -> 0 at steps
        kwargs["learning_rate"] = LinearSchedule(kwargs.get("learning_rate", _sb3_default(algo.cls, "learning_rate")),
                                                 0.0, 1.0)  # fmt: skip
    if algo.augment:
        kwargs["augment"] = True
        kwargs["aug_padding"] = s.shift_padding
        kwargs["tactile_aug_padding"] = s.tactile_shift_padding
    if algo.contrastive:
        kwargs["contrastive"] = s.m2curl()
        kwargs |= {k: getattr(s, k) for k in algo.base.contrastive_options}
    return kwargs


def _sb3_default(cls: type, name: str) -> Any:
    """The default of argument ``name`` in the first ``__init__`` of ``cls``'s classes that declares one."""
    for klass in cls.__mro__:
        parameter = inspect.signature(klass.__init__).parameters.get(name)
        if parameter is not None and parameter.default is not inspect.Parameter.empty:
            return parameter.default
    raise ValueError(f"{cls.__name__} has no default {name}")


def available_memory() -> int | None:
    """Bytes of RAM available to a new allocation (``MemAvailable``), ``None`` where it cannot be read."""
    try:
        with open("/proc/meminfo") as fh:
            return next(int(line.split()[1]) * 1024 for line in fh if line.startswith("MemAvailable"))
    except (OSError, StopIteration, ValueError):
        return None


def check_replay_memory(env: Any, buffer_size: int) -> int:
    """Bytes SB3's replay buffer of ``buffer_size`` takes (observations and next observations, actions, rewards):
    a :class:`FinetuneError` before anything is allocated when they exceed the available RAM, a warning above 80%."""
    per = sum(int(np.prod(s.shape)) * np.dtype(s.dtype).itemsize for s in env.observation_space.spaces.values())
    per = 2 * per + int(np.prod(env.action_space.shape)) * 4 + 3 * 4  # float32 actions; reward, done, timeout
    need = per * int(buffer_size)  # SB3 splits the transitions over the envs
    available = available_memory()
    if available is None:
        return need
    what = f"the replay buffer of --buffer-size {buffer_size} needs {need / 2**30:.1f} GiB ({per} bytes a transition)"
    if need > available:
        fits = max(1, int(0.8 * available) // per)
        raise FinetuneError(f"{what}, but only {available / 2**30:.1f} GiB of memory are available; expected "
                            f"--buffer-size {fits} or less (80% of it)")  # fmt: skip
    if need > 0.8 * available:
        warnings.warn(f"{what}, {100 * need / available:.0f}% of the {available / 2**30:.1f} GiB available; lower "
                      "--buffer-size to leave room for the rest", M2RWarning, stacklevel=2)  # fmt: skip
    return need


def caches_features(cfg: Config) -> bool:
    """Frozen runs encode observations once, in the env (:mod:`m2r.rl.features`), unless told not to."""
    s = FinetuneSettings.coerce(cfg)
    return s.mode == "frozen" and bool(s.cache_features)


def make_run_env(cfg: Config, run_dir: Path, n_envs: int, seed: int, subproc: bool, training: bool = True) -> Any:
    """The envs of a run as its model sees them: frame stack, frozen features when cached, and the
    run's normalisation (``training=False``: raw rewards, saved observation statistics, no updates)."""
    s = FinetuneSettings.coerce(cfg)
    venv = make_vec_env(s.env, run_env_kwargs(s), n_envs, seed, s.frame_stack, subproc)
    return wrap_run_env(venv, s, run_dir, training)


def run_env_kwargs(cfg: Config) -> dict[str, Any]:
    """The env kwargs of a run: its observation mode and image size, and its ``env_kwargs``."""
    s = FinetuneSettings.coerce(cfg)
    return {"obs_mode": s.obs_mode, "image_size": s.image_size, **(s.env_kwargs or {})}


def wrap_run_env(venv: Any, cfg: Config, run_dir: str | os.PathLike, training: bool = True) -> Any:
    """``venv`` (frame-stacked) as the run's model sees it: frozen features when cached (and stacked), and the
    run's normalisation with its saved statistics (see :func:`make_run_env`)."""
    s = FinetuneSettings.coerce(cfg)
    if caches_features(s):
        venv = FrozenFeatures(venv, load_encoder(Path(run_dir) / ENCODER_FILE))
        if int(s.feature_stack or 1) > 1:
            venv = VecFrameStack(venv, int(s.feature_stack), channels_order="last")
    venv = wrap_normalization(venv, s, training)
    if (Path(run_dir) / NORMALIZE_FILE).exists() and uses_normalization(s):
        load_normalization(venv, Path(run_dir) / NORMALIZE_FILE)
    return venv


def build_model(cfg: Config, venv: Any, encoder_config: dict[str, Any] | None = None) -> BaseAlgorithm:
    """The SB3 model of a run's settings (or config: an older run's keys are read as today's), with
    pretrained weights in every extractor when given.

    With cached frozen features the env already applies the encoder: the policy gets none.
    ``encoder_config``: the pretrained encoder's architecture, when a saved model is rebuilt (its
    weights come from the model's own file, so the pretraining file is not read).
    """
    s = FinetuneSettings.coerce(cfg)
    mode = resolve_mode(s)
    pretrained = bool(s.encoder) and not caches_features(s)
    encoder = load_encoder(s.encoder) if pretrained and encoder_config is None else None
    if encoder is not None:
        encoder_config = encoder.config()
    extractor_kwargs = {
        "encoder_config": encoder_config if pretrained else None,
        "freeze": mode == "frozen",
        "features_dim": s.features_dim,
        "architecture": s.architecture,
    }
    policy_kwargs: dict[str, Any] = {
        "features_extractor_class": M2RExtractor,
        "features_extractor_kwargs": extractor_kwargs,
        "net_arch": list(s.net_arch),
        # fused Adam: one kernel over all parameters; measured 1.2-1.4x faster updates on CPU (docs/benchmarks.md)
        "optimizer_kwargs": {"fused": True},
    }
    algo = algorithm(s.algo)
    if algo.base.off_policy:  # SAC: its replay buffer is held in memory
        check_replay_memory(venv, s.buffer_size)
    policy: Any = "MultiInputPolicy"
    if caches_features(s):  # says how to act on the env's own observations when given one
        policy = algo.base.features_policy
    model = algo.cls(
        policy, venv, policy_kwargs=policy_kwargs, seed=s.seed, device=s.device,
        tensorboard_log=None, verbose=0, **_algo_kwargs(s),
    )  # fmt: skip
    if encoder is not None:
        load_pretrained_encoders(model, encoder.state_dict())
    return model


def extractors(model: BaseAlgorithm) -> list[M2RExtractor]:
    """Every distinct M2RExtractor of a model's policy (SAC: actor, critic, critic target)."""
    seen: dict[int, M2RExtractor] = {}
    for module in model.policy.modules():
        if isinstance(module, M2RExtractor):
            seen.setdefault(id(module), module)
    return list(seen.values())


def load_pretrained_encoders(model: BaseAlgorithm, state: dict[str, torch.Tensor]) -> None:
    """Pretrained weights into every extractor (after SB3's init), and the momentum copy reset to them."""
    for extractor in extractors(model):
        extractor.load_pretrained(state)
    m2curl = getattr(model, "m2curl", None)
    if m2curl is not None:
        m2curl.momentum_encoder.load_state_dict(m2curl.encoder.state_dict())
