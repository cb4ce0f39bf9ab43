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
- the model itself is rebuilt from the run's ``config.yaml`` (:func:`m2r.rl.loading.load_model`) and
  the tensors are loaded into it strictly (:func:`restore`): every entry the model has, of its
  shapes, and no other.

This module reads and writes the file; it builds nothing, so it imports no other part of ``m2r.rl``
(the model of a zip is :func:`m2r.rl.loading.load_model`'s, its encoder :mod:`m2r.rl.zip_encoder`'s).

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

from m2r.checkpoint import CheckpointError
from m2r.nn.encoders import MultimodalEncoder
from m2r.run_folder import CONFIG_FILE

M2R_ENTRY = "m2r.json"
M2R_FORMAT, M2R_FORMAT_VERSION = "m2r-sb3-model", 1
VARIABLES_ENTRY = "pytorch_variables.pth"
# Plain values of ``data`` that a rebuilt model takes over: the training progress (whole numbers >= 0).
RESTORED = ("num_timesteps", "_n_updates", "_episode_num")
# The options that say what a model's numbers mean (its task, episode limit, observations, networks): m2r.json
# records them as :func:`run_identity`, and a config.yaml that differs in one is not the model's.
RUN_IDENTITY = ("env", "env_kwargs", "obs_mode", "image_size", "frame_stack", "feature_stack", "algo", "mode",
                "cache_features", "normalize_obs", "architecture", "features_dim", "net_arch")  # fmt: skip
# Plain values of ``data`` that must equal the rebuilt model's: a config.yaml that is not the zip's is refused.
COMPARED = ("seed", "learning_rate", "gamma", "batch_size", "tau", "learning_starts", "gradient_steps",
            "target_update_interval", "ent_coef", "target_entropy", "n_steps", "n_epochs", "gae_lambda", "vf_coef",
            "max_grad_norm", "target_kl", "augment", "aug_padding", "tactile_aug_padding", "contrastive",
            "critic_encoder_copy_interval")  # fmt: skip


@dataclass
class ModelZip:
    """What m2r reads of an SB3 zip: plain ``data`` values, tensors, and m2r's own entry."""

    path: Path
    data: dict[str, Any]  # the plain (not serialized) values of ``data``
    serialized: list[str]  # the names of the values m2r leaves unread
    params: dict[str, Any]  # ``<name>.pth`` -> state dict
    variables: dict[str, Any] | None  # ``pytorch_variables.pth``
    m2r: dict[str, Any] | None  # ``m2r.json``


def _json_entry(archive: zipfile.ZipFile, name: str, path: Path) -> Any:
    try:
        return json.loads(archive.read(name).decode("utf-8"))
    except (ValueError, UnicodeDecodeError, RecursionError, zipfile.BadZipFile, zlib.error) as err:
        raise CheckpointError(f"{path}: its '{name}' entry is not valid JSON ({type(err).__name__}: {err})") from None


def read_model_zip(path: str | os.PathLike, tensors: bool = True) -> ModelZip:
    """Read ``path`` without unpickling: ``.pth`` entries weights-only, ``data`` as plain JSON values
    (``tensors=False``: the JSON entries alone, ``params`` empty)."""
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
            if not name.endswith(".pth") or not tensors:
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
def run_identity(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The :data:`RUN_IDENTITY` options of a complete run config, as JSON gives them back."""
    values = {k: cfg.get(k) for k in RUN_IDENTITY}
    values["env_kwargs"] = dict(values["env_kwargs"] or {})
    return json.loads(json.dumps(values, default=str))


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
        "run": getattr(model, "m2r_run", None),  # run_identity of the config it was trained with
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
    from m2r.config import ConfigError, read_yaml

    path = Path(path)
    cfg_path = path.parent / CONFIG_FILE
    if not cfg_path.is_file():
        raise CheckpointError(
            f"{path}: no {CONFIG_FILE} beside it, so not (a copy of) an m2r finetune run folder; m2r rebuilds a "
            f"model from its run's config and loads only its tensors, never the zip's pickles"
        )
    try:
        cfg = read_yaml(cfg_path, "the run config")
    except ConfigError as err:
        raise CheckpointError(str(err)) from None
    if not isinstance(cfg, dict) or not {"algo", "env", "obs_mode"} <= set(cfg):
        raise CheckpointError(f"{cfg_path}: not the config of an m2r finetune run (no algo, env, obs_mode)")
    return cfg
