"""``finetune``: one straight-line RL run (envs → model → learn with evaluation → run folder).

The run folder's layout is :mod:`m2r.run_folder`'s (``config.yaml``, ``eval.csv``, ``status.json``,
``model.zip``, ...). A resume rebuilds the model from ``config.yaml`` and loads only tensors, arrays and plain
values into it: nothing is unpickled (:mod:`m2r.rl.sb3_zip`, :mod:`m2r.rl.replay`). With the checkpoint's
:mod:`~m2r.rl.resume_state` it then continues as the uninterrupted run would have, step for step.
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from m2r.checkpoint import load_encoder, save_encoder
from m2r.config import save_effective_config
from m2r.rl.build import FinetuneError, build_model, caches_features, make_run_env, resolve_mode
from m2r.rl.checks import check_config
from m2r.rl.evaluation import RunLogger
from m2r.rl.loading import check_model_config, load_run_checkpoint
from m2r.rl.resume_state import load_resume_state
from m2r.rl.run_dir import prepare_run_dir, with_saved_options
from m2r.rl.sb3_zip import read_model_zip, run_identity
from m2r.rl.settings import FinetuneSettings
from m2r.rl.training_log import training_logger
from m2r.run_folder import (
    CONFIG_FILE,
    ENCODER_FILE,
    MODEL_FILE,
    RESUME_FILE,
    TB_DIR,
    clear_folder,
    default_run_dir,
    drop_evaluations_after,
)
from m2r.scores import format_score
from m2r.tasks import check_env_module, trusting

__all__ = ["FinetuneError", "finetune"]


def finetune(
    cfg: FinetuneSettings | Mapping[str, Any] | None = None, /, *, given: set[str] | None = None, **options: Any
) -> Path:
    """Train one run (see ``m2r finetune --help``); returns its folder.

    ``finetune(env="m2r/EdgeFollow-v0", algo="sac", obs_mode="state", steps=2000)``: the options of
    :class:`~m2r.rl.settings.FinetuneSettings`, as settings, a dict (``cfg``) and/or keyword arguments
    (which win); unset ones take its defaults. ``given``: the options the user set (a resume warns about
    those it ignores, and takes ``steps`` only from them); by default the keys of ``cfg`` (all of them
    for settings) and the keywords. The module of a ``module:EnvId`` env is imported when the caller gives the
    env, not when a resume takes it from the run's config.yaml (:func:`m2r.tasks.check_env_module`).
    """
    cls = type(cfg) if isinstance(cfg, FinetuneSettings) else FinetuneSettings
    values = cfg.config() if isinstance(cfg, FinetuneSettings) else dict(cfg or {})
    if given is None:  # what the caller set: the keys of cfg and the keywords
        given = set(values) | set(options)
    values = with_saved_options({**values, **options}, given)
    if "env" in given or not (values.get("resume") and values.get("out")):
        with trusting(values.get("env")):  # the caller named it
            return _finetune(cls, values, given)
    # a resume's env from the run's config.yaml: its module is imported only when trusted
    check_env_module(values.get("env") or "", str(Path(values["out"]) / CONFIG_FILE))
    return _finetune(cls, values, given)


def _finetune(cls: type[FinetuneSettings], values: dict[str, Any], given: set[str]) -> Path:
    from m2r.runtime import configure_torch

    missing = [f"--{k}" for k in ("env", "algo") if not values.get(k)]
    if missing and values.get("resume") and values.get("out"):  # no run to take them from there: say so and where
        blank = {"env": values.get("env") or "", "algo": values.get("algo") or ""}
        prepare_run_dir(cls.from_config({**values, **blank}), given)[3].release()
    if missing:
        raise FinetuneError(f"needs {' and '.join(missing)} (or --resume --out RUN, which takes --env and --algo "
                            "from the run's config.yaml)")  # fmt: skip
    s = cls.from_config(values).resolved()  # the run's settings: built once, then passed whole
    s = dataclasses.replace(s, mode=resolve_mode(s))
    check_config(s)  # numbers, env kwargs, encoder against the env: before anything is written
    # One torch thread by default: the envs step on the other core, and OpenMP threads that wait on a
    # busy core cost far more than they give (a 64x64 conv batch measured 4 ms on 1 thread, 120 ms on 2).
    configure_torch(s.threads or 1)
    made = not (Path(s.out) if s.out else default_run_dir(s.config())).exists()
    run_dir, s, resuming, lock = prepare_run_dir(s, given)
    try:
        if not resuming and values.get("resume"):  # started again from its config: checked as a new run
            check_config(s)
        return _train(s, run_dir, resuming)
    except BaseException:
        lock.release()
        if made and not resuming:  # a new run that could not start: its (emptied) folder goes too
            with contextlib.suppress(OSError):
                run_dir.rmdir()
        raise
    finally:
        lock.release()


def _train(s: FinetuneSettings, run_dir: Path, resuming: bool) -> Path:
    """The run in its prepared (and locked) folder: envs, model, training with evaluations and checkpoints.
    A new run that fails before its first step leaves its folder empty."""
    from tqdm import tqdm

    venv = eval_env = None
    try:
        if resuming:  # before the env (and its encoder.pt) is built
            check_model_config(read_model_zip(run_dir / MODEL_FILE, tensors=False), s)
        save_effective_config(s.saved(), run_dir)
        if caches_features(s) and not resuming:  # the run keeps its own copy of the frozen encoder
            save_encoder(run_dir / ENCODER_FILE, load_encoder(s.encoder), {"source": str(s.encoder)})
        venv = make_run_env(s, run_dir, s.n_envs, s.seed, s.subproc)
        eval_env = make_run_env(s, run_dir, 1, s.seed + 10_000, subproc=False, training=False)
        resume = None
        if resuming:
            model = load_run_checkpoint(run_dir, s, venv)
            drop_evaluations_after(run_dir, model.num_timesteps)
            resume = load_resume_state(run_dir / RESUME_FILE, model.num_timesteps)
        else:
            model = build_model(s, venv)
    except BaseException:
        for env in (venv, eval_env):
            if env is not None:
                env.close()
        if not resuming:
            clear_folder(run_dir)
        raise
    model.m2r_run = run_identity(s.config())
    done = model.num_timesteps
    model.set_logger(training_logger(run_dir / TB_DIR, done if resuming else None))
    progress = tqdm(total=s.steps, initial=done, unit="step", desc=run_dir.name, dynamic_ncols=True)
    logger = RunLogger(
        eval_env, run_dir, s.steps, s.eval_freq, s.eval_episodes, s.seed + 10_000, s.save_freq or s.eval_freq,
        s.save_replay_buffer, progress, env_id=s.env, stop_at_score=s.stop_at_score, final_episodes=s.final_episodes,
        resume=resume,
    )  # fmt: skip
    try:
        if s.steps > done:
            model.learn(s.steps - done, callback=logger, reset_num_timesteps=not resuming)
        else:
            logger.init_callback(model)
        logger.finish()
    finally:
        progress.close()
        venv.close()
        eval_env.close()
    last = logger.rows[-1]
    print(
        f"{run_dir}: {model.num_timesteps} steps, eval return {last['mean_return']:.2f} ± {last['std_return']:.2f}, "
        f"score {format_score(last['score'])}"
    )
    return run_dir
