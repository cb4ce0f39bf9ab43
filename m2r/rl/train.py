"""``finetune``: one straight-line RL run (envs → model → learn with evaluation → run folder).

The run folder's layout is :mod:`m2r.run_folder`'s (``config.yaml``, ``eval.csv``, ``status.json``,
``model.zip``, ...). A resume rebuilds
the model from ``config.yaml`` and loads only tensors and plain values into it: nothing is unpickled
(:mod:`m2r.rl.sb3_zip`, :mod:`m2r.rl.replay`).
"""

from __future__ import annotations

import contextlib
import dataclasses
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

from m2r.checkpoint import CheckpointError, load_encoder, save_encoder
from m2r.config import read_yaml, save_effective_config
from m2r.errors import M2RWarning, one_line
from m2r.rl.algorithms import ALGOS, FAMILIES, MODES, algorithm
from m2r.rl.checks import check_config
from m2r.rl.envs import make_vec_env
from m2r.rl.evaluation import RunLogger
from m2r.rl.extractor import M2RExtractor
from m2r.rl.features import FrozenFeatures
from m2r.rl.normalize import load_normalization, uses_normalization, wrap_normalization
from m2r.rl.sb3_zip import ModelZip, read_model_zip, restore, run_config, run_identity
from m2r.rl.settings import FinetuneSettings
from m2r.rl.training_log import training_logger
from m2r.run_folder import (
    BUFFER_FILE,
    CONFIG_FILE,
    ENCODER_FILE,
    MODEL_FILE,
    NORMALIZE_FILE,
    OLD_BUFFER_FILE,
    RUN_FILES,
    TB_DIR,
    RunLock,
    clear_folder,
    default_run_dir,
    drop_evaluations_after,
    folder_entries,
    read_config,
)
from m2r.scores import format_score
from m2r.tasks import check_env_module, trusting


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


# Options that locate a run or say how this command treats it: a resume may see them differ.
RESUME_FREE = ("steps", "resume", "overwrite", "out", "runs_dir")


def _where(run_dir: Path, s: FinetuneSettings) -> str:
    """``run_dir`` absolute, saying when a relative one was taken from the current folder."""
    given = s.out or s.runs_dir or ""
    note = "" if Path(given).is_absolute() else f" (relative: taken from the current folder {Path.cwd()})"
    return f"{run_dir.absolute()}{note}"


def _resumed_config(cfg: FinetuneSettings, prev: FinetuneSettings, run_dir: Path, given: set[str]) -> FinetuneSettings:
    """The run's saved settings with the new step count; warns about the options a resume ignores (of
    those in ``given``, the ones the user set). A ``steps`` in ``given`` is the new target, even below
    the saved one; without one the run keeps its own."""
    new, old = cfg.config(), prev.config()
    keys = sorted(set(given) & set(new))
    ignored = [f"--{k.replace('_', '-')} {new[k]!r} (the run has {old[k]!r})" for k in keys
               if k not in RESUME_FREE and new[k] != old[k]]  # fmt: skip
    # a run already past a lowered target stops at once; one not given keeps the run's own, not the default
    steps = int(cfg.steps if "steps" in given else prev.steps)
    if ignored:
        warnings.warn(f"--resume continues {run_dir} with its saved config; ignored: {'; '.join(ignored)}",
                      M2RWarning, stacklevel=3)  # fmt: skip
    return dataclasses.replace(prev, steps=steps, resume=True)


def _with_saved_options(values: dict[str, Any], given: set[str]) -> dict[str, Any]:
    """On ``--resume --out RUN``, the options the user did not set (``--env`` and ``--algo`` too) from
    the run's ``config.yaml``, so that the run is checked as what it is; other values unchanged."""
    if not (values.get("resume") and values.get("out")):
        return values
    try:
        prev = read_config(values["out"])
    except FileNotFoundError:  # nothing to resume: _prepare_run_dir says so
        return values
    if not isinstance(prev, dict):  # not a run's config: _prepare_run_dir says so
        return values
    return {**values, **{k: v for k, v in prev.items() if k not in given}}


def _saved_run_config(saved: Path) -> FinetuneSettings:
    prev = read_yaml(saved, "the run config")
    if not isinstance(prev, dict) or "steps" not in prev:
        raise FinetuneError(f"--resume: {saved} is not the config of an m2r finetune run")
    return FinetuneSettings.from_config(prev)  # an older run's keys as today's, defaults for newer options


def _prepare_run_dir(cfg: FinetuneSettings, given: set[str]) -> tuple[Path, FinetuneSettings, bool, RunLock]:
    """(run dir, effective settings, resuming?, the folder's lock, held) — never silently reuses or overwrites a
    run folder, nor one another process trains in. A ``--resume`` of a run killed before its first checkpoint
    (a config.yaml, no model.zip) starts it again from step 0 with its config."""
    run_dir = Path(cfg.out) if cfg.out else default_run_dir(cfg.config())
    saved = run_dir / CONFIG_FILE
    if cfg.resume:
        if cfg.overwrite:
            raise FinetuneError("--resume and --overwrite exclude each other")
        if not saved.is_file():
            raise FinetuneError(f"--resume: nothing to resume at {_where(run_dir, cfg)}: no {MODEL_FILE} and "
                                f"{CONFIG_FILE} there; start it without --resume")  # fmt: skip
        prev = _saved_run_config(saved)
        lock = RunLock(run_dir).acquire()
        resumed = _resumed_config(cfg, prev, run_dir, given)
        if (run_dir / MODEL_FILE).exists():
            return run_dir, resumed, True, lock
        warnings.warn(f"--resume: {run_dir} has saved no checkpoint yet (it stopped before its first one): "
                      f"starting it again from step 0 with its {CONFIG_FILE}", M2RWarning, stacklevel=3)  # fmt: skip
        clear_folder(run_dir, keep=(CONFIG_FILE,))
        return run_dir, dataclasses.replace(resumed, resume=False), False, lock
    if run_dir.exists() and not run_dir.is_dir():
        raise FinetuneError(f"--out {run_dir} is a file; expected a run folder")
    lock = None
    if run_dir.exists() and folder_entries(run_dir):
        if not any((run_dir / name).exists() for name in RUN_FILES):
            names = ", ".join(p.name for p in folder_entries(run_dir)[:5])
            raise FinetuneError(f"{run_dir} holds files that are not an m2r finetune run ({names}); refusing to "
                                "use or replace it: give a new or empty folder")  # fmt: skip
        if not cfg.overwrite:
            if not (run_dir / MODEL_FILE).exists() and saved.is_file():
                raise FinetuneError(f"{run_dir} holds a run that saved no checkpoint yet; pass --resume to start it "
                                    "again from step 0 with its config.yaml, or --overwrite to start over with these "
                                    "options")  # fmt: skip
            raise FinetuneError(
                f"{run_dir} already holds a run; pass --resume to continue it or --overwrite to start over"
            )
        lock = RunLock(run_dir).acquire()  # not while another process trains in it
        clear_folder(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    return run_dir, cfg, False, lock or RunLock(run_dir).acquire()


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
    values = _with_saved_options({**values, **options}, given)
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
        _prepare_run_dir(cls.from_config({**values, **blank}), given)[3].release()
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
    run_dir, s, resuming, lock = _prepare_run_dir(s, given)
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
        if resuming:
            model = load_run_checkpoint(run_dir, s, venv)
            drop_evaluations_after(run_dir, model.num_timesteps)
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
        s.save_replay_buffer, progress, env_id=s.env, stop_at_score=s.stop_at_score,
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
