"""A saved run's model: ``model.zip`` rebuilt from the ``config.yaml`` beside it and given the zip's tensors,
with nothing unpickled (:mod:`m2r.rl.sb3_zip`, :mod:`m2r.rl.replay`). Light: it does not import the trainer,
so evaluation, rollouts and plots load runs through it.
"""

from __future__ import annotations

import dataclasses
import os
import warnings
from pathlib import Path
from typing import Any

import torch
from stable_baselines3.common.base_class import BaseAlgorithm

from m2r.checkpoint import CheckpointError
from m2r.errors import one_line
from m2r.rl.algorithms import FAMILIES, algorithm
from m2r.rl.build import Config, FinetuneError, build_model, caches_features, make_run_env
from m2r.rl.sb3_zip import ModelZip, read_model_zip, restore, run_config, run_identity
from m2r.rl.settings import FinetuneSettings
from m2r.run_folder import BUFFER_FILE, CONFIG_FILE, MODEL_FILE, OLD_BUFFER_FILE
from m2r.tasks import check_env_module


def check_model_config(z: ModelZip, cfg: Config) -> None:
    """The run config ``cfg`` (the config.yaml beside ``z``) is the one the model was trained with: the same
    algorithm family, and (for zips whose m2r.json records it) the same task, episode limit, observations and
    networks; a :class:`CheckpointError` naming the first difference otherwise, before any env is built."""
    where, s = z.path.parent / CONFIG_FILE, FinetuneSettings.coerce(cfg)
    own = z.m2r or {}
    want = algorithm(s.algo).base
    trained = own.get("algorithm")
    have = next((f for f in FAMILIES.values() if isinstance(trained, str) and f.class_path.endswith(f":{trained}")),
                None)  # fmt: skip
    if not isinstance(trained, str):  # a zip without m2r.json: its plain SB3 values tell the family
        have = next((f for f in FAMILIES.values() if f.zip_marker and f.zip_marker in z.data), None)
    if have is not None and have.name != want.name:
        raise CheckpointError(
            f"{z.path} holds a {have.display} model, but {where} says algo {s.algo!r} ({want.display}): the "
            "model and config.yaml are of different runs; put the model back beside its own config.yaml"
        )
    run = own.get("run")
    if not isinstance(run, dict):
        return
    mine = run_identity(s.config())
    differ = [k for k in mine if k in run and run[k] != mine[k]]
    if differ:
        k = differ[0]
        more = f" (and {', '.join(differ[1:])})" if differ[1:] else ""
        raise CheckpointError(
            f"{where} says {k} {mine[k]!r}, but {z.path} was trained with {k} {run[k]!r}{more}: its scores would be "
            "of another task, episode limit or observation than the model's; restore the run's own config.yaml"
        )


def load_model(
    path: str | os.PathLike,
    env: Any,
    cfg: Config | None = None,
    device: str | torch.device = "auto",
    training: bool = False,
) -> BaseAlgorithm:
    """The :class:`~m2r.rl.M2RSAC` / :class:`~m2r.rl.M2RPPO` of an m2r run's ``model.zip``, on ``env``.

    Rebuilt with :func:`build_model` from ``cfg`` (default: the run's ``config.yaml`` beside the zip),
    then given the zip's tensors and training progress (:func:`m2r.rl.sb3_zip.restore`); nothing in
    the zip is unpickled. ``training=False`` (evaluation) gives SAC a one-transition replay buffer;
    ``m2r finetune --resume`` loads the saved one with :func:`m2r.rl.replay.load_replay_buffer`.
    """
    path = Path(path)
    cfg = run_config(path) if cfg is None else cfg
    z = read_model_zip(path)
    try:
        s = FinetuneSettings.coerce(cfg)
    except ValueError as err:
        raise CheckpointError(
            f"{path}: cannot rebuild its model from {path.parent / CONFIG_FILE}: {one_line(err)}"
        ) from None
    check_model_config(z, s)
    try:
        # evaluation stores no transitions (PPO has no replay buffer to size)
        build = dataclasses.replace(s, device=device, buffer_size=s.buffer_size if training else 1)
        encoder_config = None
        if s.encoder and not caches_features(s) and z.m2r is not None:
            encoder_config = z.m2r.get("encoder_config")  # the pretraining file itself is not needed any more
        with warnings.catch_warnings():
            if not training:  # SB3's PPO warns when one env's rollout is smaller than the batch: never filled here
                warnings.filterwarnings("ignore", "You have specified a mini-batch size", UserWarning)
            model = build_model(build, env, encoder_config=encoder_config)
    except (ValueError, KeyError, FileNotFoundError) as err:  # FinetuneError, CheckpointError, InputError
        what = f"no option {err}" if isinstance(err, KeyError) else one_line(err)
        raise CheckpointError(f"{path}: cannot rebuild its model from {path.parent / CONFIG_FILE}: {what}") from None
    model = restore(model, z)
    model.m2r_run = run_identity(s.config())
    return model


def load_run_model(
    path: str | os.PathLike, seed: int = 0, device: str | torch.device = "cpu", cfg: Config | None = None
) -> tuple[BaseAlgorithm, Any]:
    """``(model, env)``: a run's ``model.zip`` (:func:`load_model`) on a one-env VecEnv built like its
    evaluation env (the run's observation normalisation, frozen; raw rewards). Close the env when done."""
    path = Path(path)
    cfg = run_config(path) if cfg is None else cfg
    try:
        cfg = FinetuneSettings.coerce(cfg)
    except ValueError as err:
        raise CheckpointError(
            f"{path}: cannot rebuild its model from {path.parent / CONFIG_FILE}: {one_line(err)}"
        ) from None
    check_env_module(cfg.env or "", str(path.parent / CONFIG_FILE))  # never a module the folder names
    check_model_config(read_model_zip(path, tensors=False), cfg)  # before the env (and its encoder.pt) is built
    env = make_run_env(cfg, path.parent, 1, seed, subproc=False, training=False)
    try:
        return load_model(path, env, cfg, device=device), env
    except BaseException:
        env.close()
        raise


def load_run_checkpoint(run_dir: Path, cfg: Config, venv: Any) -> BaseAlgorithm:
    """The model of an interrupted run, as its last checkpoint left it, without unpickling anything.

    Rebuilt from ``cfg``; ``model.zip``'s tensors (policy, optimizers, M2CURL heads and momentum
    encoders, the entropy coefficient), step and update counts, and ``replay_buffer.npz``, loaded in.
    """
    from m2r.rl.replay import load_replay_buffer

    if (run_dir / OLD_BUFFER_FILE).exists() and not (run_dir / BUFFER_FILE).exists():
        raise FinetuneError(
            f"{run_dir / OLD_BUFFER_FILE}: a pickled replay buffer (SB3's format, which m2r wrote before "
            f"{BUFFER_FILE}); m2r does not unpickle files (a pickle runs any code in it). Delete it to resume "
            "with an empty replay buffer (the model, optimizers and step count still resume)"
        )
    model = load_model(run_dir / MODEL_FILE, venv, cfg, device=FinetuneSettings.coerce(cfg).device, training=True)
    if getattr(model, "replay_buffer", None) is not None and (run_dir / BUFFER_FILE).exists():
        load_replay_buffer(model.replay_buffer, run_dir / BUFFER_FILE, model.num_timesteps)
    return model
