"""SB3 model zips, read without unpickling anything: what m2r loads from ``model.zip`` and how.

An SB3 zip holds ``data`` (JSON whose values JSON cannot hold -- spaces, schedules, ``policy_kwargs``,
the last observation, the policy class -- are base64 cloudpickles under ``":serialized:"`` keys),
``policy.pth`` and one ``<name>.pth`` per optimizer or extra module (state dicts),
``pytorch_variables.pth`` (SAC's ``log_ent_coef``) and two text entries. SB3's own loaders
(``BaseAlgorithm.load``, ``load_from_zip_file``) unpickle ``data``, and a pickle runs whatever code
its author put in it, so m2r never calls them on a file it reads. Instead:

- every ``.pth`` entry is read with ``torch.load(..., weights_only=True)`` (tensors, numbers, lists);
- ``data`` is parsed with ``json.loads``; only a few plain values are taken from it, by name and
  type-checked (:data:`RESTORED`, and :data:`COMPARED` to check the model against), and no
  ``":serialized:"`` value is ever decoded;
- ``m2r.json`` is m2r's own entry (plain JSON, added by :meth:`AuxiliaryLosses.save
  <m2r.rl.auxiliary.AuxiliaryLosses.save>`): the policy's encoder config and the episode statistics
  of the logs -- what the pickles would otherwise have given;
- the model itself is rebuilt from the run's ``config.yaml`` (:func:`m2r.rl.train.build_model`) and
  the tensors are loaded into it strictly: every entry the model has, of its shapes, and no other.

A zip that cannot be read that way is refused with a :class:`~m2r.checkpoint.CheckpointError` naming
it. Loading a foreign SB3 zip the SB3 way takes an explicit opt-in (``allow_pickle=True`` of
:func:`m2r.load_encoder`, ``m2r probe --trust-pickle``), for files one trusts as much as code.
"""

from __future__ import annotations

import io
import json
import math
import os
import zipfile
import zlib
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch

from m2r.checkpoint import CheckpointError, encoder_from_state, register_loader
from m2r.nn.encoders import MultimodalEncoder
from m2r.run_folder import CONFIG_FILE, ENCODER_FILE

M2R_ENTRY = "m2r.json"
M2R_FORMAT, M2R_FORMAT_VERSION = "m2r-sb3-model", 1
VARIABLES_ENTRY = "pytorch_variables.pth"
# Where the (first) extractor's encoder sits in the policy's state dict: SAC's actor, or PPO's shared one.
PREFIXES = ("actor.features_extractor.encoder.", "features_extractor.encoder.", "pi_features_extractor.encoder.")
# Plain values of ``data`` that a rebuilt model takes over: the training progress (whole numbers >= 0).
RESTORED = ("num_timesteps", "_n_updates", "_episode_num")
# Plain values of ``data`` that must equal the rebuilt model's: a config.yaml that is not the zip's is refused.
COMPARED = ("seed", "learning_rate", "gamma", "batch_size", "tau", "learning_starts", "gradient_steps",
            "target_update_interval", "ent_coef", "n_steps", "n_epochs", "gae_lambda", "vf_coef", "max_grad_norm",
            "target_kl", "augment", "aug_padding", "tactile_aug_padding", "contrastive",
            "critic_encoder_copy_interval")  # fmt: skip
PICKLE_RISK = (
    "unpickling runs any code the file's author put in it: opt in only for a file you trust as much as a "
    "program (m2r.load_encoder(path, allow_pickle=True), m2r probe --trust-pickle)"
)


@dataclass
class ModelZip:
    """What m2r reads of an SB3 zip: plain ``data`` values, tensors, and m2r's own entry."""

    path: Path
    data: dict[str, Any]  # the plain (not serialized) values of ``data``
    serialized: list[str]  # the names of the values m2r leaves unread
    params: dict[str, Any]  # ``<name>.pth`` -> state dict
    variables: dict[str, Any] | None  # ``pytorch_variables.pth``
    m2r: dict[str, Any] | None  # ``m2r.json``


def is_sb3_zip(path: Path) -> bool:
    if not zipfile.is_zipfile(path):
        return False
    with zipfile.ZipFile(path) as zf:
        return "policy.pth" in zf.namelist()


def _json_entry(archive: zipfile.ZipFile, name: str, path: Path) -> Any:
    try:
        return json.loads(archive.read(name).decode("utf-8"))
    except (ValueError, UnicodeDecodeError, RecursionError, zipfile.BadZipFile, zlib.error) as err:
        raise CheckpointError(f"{path}: its '{name}' entry is not valid JSON ({type(err).__name__}: {err})") from None


def read_model_zip(path: str | os.PathLike) -> ModelZip:
    """Read ``path`` without unpickling: ``.pth`` entries weights-only, ``data`` as plain JSON values."""
    path = Path(path)
    try:
        archive = zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError) as err:
        raise CheckpointError(f"{path}: not a readable zip file ({err}); expected an SB3 model.zip") from None
    with archive:
        names = archive.namelist()
        if "policy.pth" not in names:
            raise CheckpointError(f"{path}: a zip without policy.pth, not an SB3 model (entries: {sorted(names)[:8]})")
        data, serialized = {}, []
        if "data" in names:
            doc = _json_entry(archive, "data", path)
            if not isinstance(doc, dict):
                raise CheckpointError(f"{path}: its 'data' entry is {type(doc).__name__}, expected a JSON object")
            for key, value in doc.items():
                if isinstance(value, dict) and ":serialized:" in value:
                    serialized.append(key)  # a cloudpickle: never decoded
                else:
                    data[key] = value
        params, variables = {}, None
        for name in names:
            if not name.endswith(".pth"):
                continue
            try:
                obj = torch.load(io.BytesIO(archive.read(name)), map_location="cpu", weights_only=True)
            except Exception as err:  # torch raises many types for unsafe or damaged payloads
                raise CheckpointError(
                    f"{path}: its '{name}' entry is not a weights-only torch file ({err.__class__.__name__}: "
                    f"{str(err).splitlines()[0] if str(err) else ''}); m2r loads tensors only"
                ) from None
            if name == VARIABLES_ENTRY:
                variables = obj
            else:
                params[name[: -len(".pth")]] = obj
        own = _json_entry(archive, M2R_ENTRY, path) if M2R_ENTRY in names else None
    if own is not None and (not isinstance(own, dict) or own.get("format") != M2R_FORMAT):
        raise CheckpointError(f"{path}: its '{M2R_ENTRY}' entry is not m2r's ({M2R_FORMAT!r} format)")
    if own is not None and own.get("format_version") != M2R_FORMAT_VERSION:
        raise CheckpointError(
            f"{path}: '{M2R_ENTRY}' format_version {own.get('format_version')!r} is not supported "
            f"(this m2r reads version {M2R_FORMAT_VERSION})"
        )
    return ModelZip(path, data, serialized, params, variables, own)


# --- writing m2r's entry -------------------------------------------------------------------------------
def policy_extractor(model: Any) -> Any:
    """The extractor whose encoder :func:`m2r.load_encoder` returns: SAC's actor's, PPO's (shared) one."""
    actor = getattr(model, "actor", None)
    if actor is not None:
        return actor.features_extractor
    return getattr(model.policy, "pi_features_extractor", None) or model.policy.features_extractor


def _episode_stats(buffer: Any) -> list[Any]:
    if buffer is None:
        return []
    out = []
    for item in buffer:
        if isinstance(item, Mapping):
            out.append({str(k): v.item() if hasattr(v, "item") else v for k, v in item.items()})
        else:
            out.append(item.item() if hasattr(item, "item") else item)
    return json.loads(json.dumps(out, default=float))


def m2r_entry(model: Any) -> dict[str, Any]:
    """m2r's ``m2r.json`` for ``model``: the policy encoder's config and the logs' episode statistics."""
    from m2r import __version__

    encoder = getattr(policy_extractor(model), "encoder", None)
    return {
        "format": M2R_FORMAT,
        "format_version": M2R_FORMAT_VERSION,
        "m2r_version": __version__,
        "algorithm": type(model).__name__,
        "encoder_config": encoder.config() if isinstance(encoder, MultimodalEncoder) else None,
        "ep_info_buffer": _episode_stats(getattr(model, "ep_info_buffer", None)),
        "ep_success_buffer": _episode_stats(getattr(model, "ep_success_buffer", None)),
    }


def add_m2r_entry(path: str | os.PathLike, model: Any) -> None:
    """Append ``m2r.json`` to the zip SB3 just saved at ``path``."""
    with zipfile.ZipFile(path, "a") as archive:
        archive.writestr(M2R_ENTRY, json.dumps(m2r_entry(model), indent=1))


# --- loading into a rebuilt model ------------------------------------------------------------------------
def _attr(model: Any, name: str) -> Any:
    obj = model
    for part in name.split("."):
        obj = getattr(obj, part)
    return obj


def _plain(value: Any) -> Any:
    """``value`` as JSON would give it back, or a marker when it is not JSON."""
    try:
        return json.loads(json.dumps(value))
    except (TypeError, ValueError):
        return _plain


def _check_optimizer_state(optimizer: torch.optim.Optimizer, name: str, path: Path) -> None:
    for group in optimizer.param_groups:
        for param in group["params"]:
            for key, value in optimizer.state.get(param, {}).items():
                if torch.is_tensor(value) and value.dim() > 0 and value.shape != param.shape:
                    raise CheckpointError(
                        f"{path}: {name}.pth holds {key} of shape {tuple(value.shape)} for a parameter of shape "
                        f"{tuple(param.shape)} (is config.yaml beside it that of this model?)"
                    )


def restore(model: Any, z: ModelZip) -> Any:
    """Load ``z``'s tensors and training progress into ``model``, rebuilt from the zip's run config.

    Strict: the zip must hold exactly the state dicts and variables the model saves, of its shapes,
    and its plain hyperparameters must be the model's.
    """
    from m2r.errors import one_line

    where = f"{z.path} (with {z.path.parent / CONFIG_FILE})"
    for key in COMPARED:
        if key in z.data and hasattr(model, key):
            mine = _plain(getattr(model, key))
            if mine is not _plain and mine != z.data[key]:
                raise CheckpointError(
                    f"{where}: the zip has {key} {z.data[key]!r} but the config gives {mine!r}; "
                    "is config.yaml beside it that of this model?"
                )
    names, variables = model._get_torch_save_params()
    if set(z.params) != set(names):
        missing, extra = sorted(set(names) - set(z.params)), sorted(set(z.params) - set(names))
        raise CheckpointError(
            f"{where}: {type(model).__name__} of this config saves {sorted(f'{n}.pth' for n in names)}; the zip "
            f"lacks {[f'{n}.pth' for n in missing]} and has {[f'{n}.pth' for n in extra]} besides"
        )
    for name in names:  # names from the model, never from the file
        target, state = _attr(model, name), z.params[name]
        try:
            if not isinstance(state, Mapping):
                raise TypeError(f"a {type(state).__name__}, expected a state dict")
            if isinstance(target, torch.optim.Optimizer):
                target.load_state_dict(state)
                _check_optimizer_state(target, name, z.path)
            else:
                target.load_state_dict(state, strict=True)
        except (RuntimeError, ValueError, KeyError, TypeError, IndexError) as err:
            raise CheckpointError(f"{where}: {name}.pth does not fit the model: {one_line(err)}") from None
    saved = z.variables if isinstance(z.variables, Mapping) else {}
    for name in variables:
        target, value = _attr(model, name), saved.get(name)
        if target is None and value is None:
            continue
        if not (torch.is_tensor(target) and torch.is_tensor(value) and value.shape == target.shape):
            got = f"a tensor of shape {tuple(value.shape)}" if torch.is_tensor(value) else type(value).__name__
            want = f"a tensor of shape {tuple(target.shape)}" if torch.is_tensor(target) else repr(target)
            raise CheckpointError(f"{where}: {VARIABLES_ENTRY} has {name} as {got}, the model {want}")
        with torch.no_grad():
            target.copy_(value)
    for key in RESTORED:
        if key in z.data:
            value = z.data[key]
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise CheckpointError(f"{z.path}: data has {key} {value!r}, expected a whole number >= 0")
            setattr(model, key, value)
    progress = z.data.get("_current_progress_remaining")
    if isinstance(progress, float) and math.isfinite(progress):
        model._current_progress_remaining = progress
    if z.m2r is not None:
        window = getattr(model, "_stats_window_size", 100)
        for key in ("ep_info_buffer", "ep_success_buffer"):
            items = z.m2r.get(key) or []
            if not isinstance(items, list) or not all(isinstance(i, (dict, int, float)) for i in items):
                raise CheckpointError(f"{z.path}: {M2R_ENTRY} has a {key} that is not a list of episode statistics")
            setattr(model, key, deque(items, maxlen=window))
    return model


def run_config(path: str | os.PathLike) -> dict[str, Any]:
    """The ``config.yaml`` beside an m2r run's ``model.zip`` (the run's effective options)."""
    import yaml

    path = Path(path)
    cfg_path = path.parent / CONFIG_FILE
    if not cfg_path.is_file():
        raise CheckpointError(
            f"{path}: no {CONFIG_FILE} beside it, so not (a copy of) an m2r finetune run folder; m2r rebuilds a "
            f"model from its run's config and loads only its tensors, never the zip's pickles"
        )
    try:
        cfg = yaml.safe_load(cfg_path.read_text())
    except yaml.YAMLError as err:
        raise CheckpointError(f"{cfg_path}: not valid YAML: {' '.join(str(err).split())}") from None
    if not isinstance(cfg, dict) or not {"algo", "env", "obs_mode"} <= set(cfg):
        raise CheckpointError(f"{cfg_path}: not the config of an m2r finetune run (no algo, env, obs_mode)")
    return cfg


def load_model(
    path: str | os.PathLike,
    env: Any,
    cfg: Mapping[str, Any] | None = None,
    device: str | torch.device = "auto",
    training: bool = False,
) -> Any:
    """The :class:`~m2r.rl.M2RSAC` / :class:`~m2r.rl.M2RPPO` of an m2r run's ``model.zip``, on ``env``.

    Rebuilt with :func:`m2r.rl.train.build_model` from ``cfg`` (default: the run's ``config.yaml``
    beside the zip), then given the zip's tensors and training progress (:func:`restore`); nothing in
    the zip is unpickled. ``training=False`` (evaluation) gives SAC a one-transition replay buffer;
    ``m2r finetune --resume`` loads the saved one with :func:`m2r.rl.replay.load_replay_buffer`.
    """
    from m2r.errors import one_line
    from m2r.rl.options import family
    from m2r.rl.train import build_model, caches_features

    path = Path(path)
    cfg = dict(run_config(path) if cfg is None else cfg)
    z = read_model_zip(path)
    build = {**cfg, "device": device}
    if not training and family(cfg["algo"]) == "sac":
        build["buffer_size"] = 1
    encoder_config = None
    if cfg.get("encoder") and not caches_features(cfg) and z.m2r is not None:
        encoder_config = z.m2r.get("encoder_config")  # the pretraining file itself is not needed any more
    try:
        model = build_model(build, env, encoder_config=encoder_config)
    except (ValueError, KeyError, FileNotFoundError) as err:  # FinetuneError, CheckpointError, InputError
        what = f"no option {err}" if isinstance(err, KeyError) else one_line(err)
        raise CheckpointError(f"{path}: cannot rebuild its model from {path.parent / CONFIG_FILE}: {what}") from None
    return restore(model, z)


# --- the encoder of a zip (m2r.load_encoder) -------------------------------------------------------------------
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
    prefix = next((p for p in PREFIXES if any(str(k).startswith(p) for k in state)), None)
    if prefix is None and (path.parent / ENCODER_FILE).is_file():
        # a frozen run with cached features: the encoder ran in the env, and the run folder keeps it
        from m2r.checkpoint import load_encoder

        return load_encoder(path.parent / ENCODER_FILE, map_location=map_location)
    if prefix is None:
        raise CheckpointError(
            f"{path}: an SB3 model whose policy has no m2r encoder (was it trained with m2r.rl.M2RExtractor?)"
        )
    config = None if z.m2r is None else z.m2r.get("encoder_config")
    if config is not None:
        weights = {k[len(prefix) :]: v for k, v in state.items() if k.startswith(prefix)}
        return encoder_from_state(config, weights, str(path))
    if not (path.parent / CONFIG_FILE).is_file():
        raise CheckpointError(
            f"{path}: an SB3 zip with neither m2r's {M2R_ENTRY} entry nor a {CONFIG_FILE} beside it, so its "
            f"encoder's architecture is only in the zip's pickles, which m2r does not load; {PICKLE_RISK}"
        )
    # a model.zip of an m2r run from before m2r.json: rebuild the model from the run's config
    from m2r.rl.train import make_run_env

    cfg = run_config(path)
    env = make_run_env(cfg, path.parent, 1, int(cfg.get("seed") or 0), subproc=False, training=False)
    try:
        model = load_model(path, env, cfg, device="cpu")
    finally:
        env.close()
    encoder = policy_extractor(model).encoder
    return encoder_from_state(encoder.config(), encoder.state_dict(), str(path))


def _load_encoder_unpickling(path: Path) -> MultimodalEncoder:
    """SB3's own reading of the zip (``load_from_zip_file`` unpickles ``data``): trusted files only."""
    from stable_baselines3.common.save_util import load_from_zip_file

    from m2r.rl.extractor import encoder_spec_from_space

    data, params, _ = load_from_zip_file(path, device="cpu", print_system_info=False)
    state = params.get("policy", {})
    prefix = next((p for p in PREFIXES if any(k.startswith(p) for k in state)), None)
    if prefix is None and (path.parent / ENCODER_FILE).is_file():
        from m2r.checkpoint import load_encoder

        return load_encoder(path.parent / ENCODER_FILE)
    if prefix is None:
        raise CheckpointError(
            f"{path}: an SB3 model whose policy has no m2r encoder (was it trained with m2r.rl.M2RExtractor?)"
        )
    weights = {k[len(prefix) :]: v for k, v in state.items() if k.startswith(prefix)}
    kwargs = ((data or {}).get("policy_kwargs") or {}).get("features_extractor_kwargs") or {}
    config = kwargs.get("encoder_config")
    if config is None:  # built from scratch: the architecture follows from the space and the kwargs
        spec = encoder_spec_from_space(data["observation_space"])
        fresh = MultimodalEncoder.build(
            spec, features_dim=kwargs.get("features_dim", 512), architecture=kwargs.get("architecture", "nature")
        )
        config = fresh.config()
    return encoder_from_state(config, weights, str(path))


register_loader("sb3", is_sb3_zip, load_encoder_from_sb3_zip)
