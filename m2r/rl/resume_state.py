"""What a checkpoint holds besides the model and the replay buffer, so that a resumed run continues step for step
as the uninterrupted run would: ``resume_state.npz``.

Saved at each checkpoint (the start of a rollout, see :class:`~m2r.rl.evaluation.RunLogger`):

- the random generators: Python's, NumPy's global one (replay sampling), torch's (CUDA's too when the model is
  there), the action space's (SAC's random actions before learning starts) and the image shift's;
- SB3's current observation: ``_last_obs``, ``_last_episode_starts`` (and ``_last_original_obs`` under a
  VecNormalize);
- the VecEnv wrappers' state: frame and feature stacks, reward shaping's last reward, the normalisation's
  running return and last raw observation and reward, the monitor's episode sums;
- each env's episode so far: what its reset drew from (the seed, or its generator's state) and the actions
  since (:class:`~m2r.rl.envs.EpisodeRecorder`).

:func:`restore_resume_state` puts them back after SB3 has reset the envs of the resumed run, and replays each
env's episode in its fresh env: an m2r env rebuilds its simulation at every reset, so the same draw and the same
actions give the same states. Arrays only, read with ``allow_pickle=False``; the rest is JSON.
"""

from __future__ import annotations

import json
import random
import warnings
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.vec_env import VecEnv, VecFrameStack, VecMonitor, VecNormalize

from m2r.atomic import atomic_file
from m2r.checkpoint import CheckpointError
from m2r.errors import M2RWarning
from m2r.rl.envs import generator_from_state
from m2r.rl.normalize import ShapeReward

FORMAT, FORMAT_VERSION = "m2r-resume-state", 1
WRAPPER_STATE: dict[type, tuple[str, ...]] = {  # what each VecEnv wrapper carries from one step to the next
    VecNormalize: ("returns", "old_obs", "old_reward"),
    VecMonitor: ("episode_returns", "episode_lengths", "episode_count"),
    ShapeReward: ("previous",),
}


def _chain(venv: VecEnv) -> list[VecEnv]:
    """``venv`` and the VecEnvs it wraps, outermost first."""
    chain = [venv]
    while hasattr(chain[-1], "venv"):
        chain.append(chain[-1].venv)
    return chain


def _stack(wrapper: VecFrameStack) -> Any:
    """A frame stack's buffer: an array, or one per key of a Dict observation."""
    stacked = wrapper.stacked_obs
    if hasattr(stacked, "sub_stacked_observations"):
        return {key: sub.stacked_obs for key, sub in stacked.sub_stacked_observations.items()}
    return stacked.stacked_obs


def _set_stack(wrapper: VecFrameStack, value: Any) -> None:
    if isinstance(value, dict):
        for key, array in value.items():
            wrapper.stacked_obs.sub_stacked_observations[key].stacked_obs = array
    else:
        wrapper.stacked_obs.stacked_obs = value


def _generator_state(space: Any) -> Any:
    rng = getattr(space, "_np_random", None)
    return None if rng is None else rng.bit_generator.state


class _Arrays:
    """Arrays under slash-separated names; a value that is a dict of arrays is kept as ``name/key`` arrays."""

    def __init__(self, arrays: dict[str, np.ndarray] | None = None) -> None:
        self.arrays = {} if arrays is None else arrays

    def put(self, name: str, value: Any) -> None:
        if isinstance(value, dict):
            for key, item in value.items():
                self.arrays[f"{name}/{key}"] = np.asarray(item)
        else:
            self.arrays[name] = np.asarray(value)

    def get(self, name: str, like: Any) -> Any:
        """The value saved under ``name`` in the form of ``like``, the live value it replaces (a dict of arrays, or
        an array): its keys, and its memory layout (SB3's observations are transposed views, and a convolution
        over another layout rounds differently)."""
        if isinstance(like, dict):
            return {key: _as_laid_out(self.arrays[f"{name}/{key}"], like[key]) for key in like}
        return _as_laid_out(self.arrays[name], like)


def _as_laid_out(saved: np.ndarray, live: Any) -> np.ndarray:
    """A copy of ``saved`` with the strides of ``live`` where the two agree in shape and dtype."""
    if isinstance(live, np.ndarray) and live.shape == saved.shape and live.dtype == saved.dtype:
        out = np.empty_like(live)  # the same order of strides as live
        out[...] = saved
        return out
    return saved.copy()


def capture(model: Any) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """``(meta, arrays)``: the model's training state now, beyond its zip and replay buffer (module docstring)."""
    out = _Arrays()
    numpy_state = np.random.get_state()
    out.put("rng/numpy", numpy_state[1])
    out.put("rng/torch", torch.get_rng_state().numpy())
    cuda = torch.cuda.get_rng_state_all() if model.device.type == "cuda" else []
    for i, state in enumerate(cuda):
        out.put(f"rng/cuda/{i}", state.numpy())
    shift = getattr(model, "augmentation", None)
    if shift is not None:
        out.put("rng/image_shift", shift.generator.get_state().numpy())
    out.put("last_obs", model._last_obs)
    # SB3 keeps the unnormalised observation apart only under a VecNormalize (else it is _last_obs)
    original = model._last_original_obs if model._vec_normalize_env is not None else None
    if original is not None:
        out.put("last_original_obs", original)
    out.put("last_episode_starts", model._last_episode_starts)
    chain = _chain(model.get_env())
    for depth, wrapper in enumerate(chain):
        for attr in WRAPPER_STATE.get(type(wrapper), ()):
            out.put(f"vec/{depth}/{attr}", getattr(wrapper, attr))
        if isinstance(wrapper, VecFrameStack):
            out.put(f"vec/{depth}/stack", _stack(wrapper))
    episodes = model.get_env().env_method("m2r_episode")
    for i, episode in enumerate(episodes):
        out.put(f"env/{i}/actions", episode["actions"])
    meta = {
        "format": FORMAT, "format_version": FORMAT_VERSION, "num_timesteps": int(model.num_timesteps),
        "rng": {"python": _python_state(random.getstate()), "numpy": [int(numpy_state[2]), int(numpy_state[3]),
                float(numpy_state[4])], "cuda": len(cuda), "action_space": _generator_state(model.action_space)},
        "has_last_original_obs": original is not None,
        "wrappers": [type(w).__name__ for w in chain],
        "episodes": [{"seed": e["seed"], "rng": e["rng"], "options": e["options"]} for e in episodes],
    }  # fmt: skip
    return meta, out.arrays


def _python_state(state: tuple) -> list[Any]:
    version, internal, gauss = state
    return [version, list(internal), gauss]


def _plain(value: Any) -> Any:
    """JSON for the NumPy values a generator's state may hold (MT19937's key, NumPy integers)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


def save_resume_state(model: Any, path: str | Path) -> Path | None:
    """Write :func:`capture`'s state of ``model`` to ``path`` (temporary file + rename). A model that has not
    stepped in this process (a finished run resumed with nothing left to learn) has no current observation:
    the file is left as it is, still the state at the model's step; returns None."""
    if model._last_obs is None:
        return None
    meta, arrays = capture(model)
    with atomic_file(path) as fh:
        np.savez(fh, meta=np.array(json.dumps(meta, default=_plain)), **{f"array/{k}": v for k, v in arrays.items()})
    return Path(path)


def load_resume_state(path: str | Path, num_timesteps: int) -> tuple[dict[str, Any], dict[str, np.ndarray]] | None:
    """The state saved at ``path`` for a model at step ``num_timesteps``; None (with a warning) when there is
    none or it was saved at another step (a checkpoint interrupted between its writes, or a run made by an older
    m2r): the run then resumes with its envs starting new episodes."""
    path = Path(path)
    if not path.exists():
        warnings.warn(f"{path}: no such file (a run made by an older m2r, or the file deleted); the run resumes from "
                      "its checkpoint with its envs starting new episodes", M2RWarning, stacklevel=2)  # fmt: skip
        return None
    try:
        with np.load(path, allow_pickle=False) as npz:
            meta = json.loads(npz["meta"].item())
            arrays = {k[len("array/") :]: npz[k] for k in npz.files if k.startswith("array/")}
    except (OSError, ValueError, KeyError, zipfile.BadZipFile, EOFError) as err:
        raise CheckpointError(f"{path}: not a readable m2r resume state ({err.__class__.__name__}: {err})") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT or meta.get("format_version") != FORMAT_VERSION:
        raise CheckpointError(f"{path}: not an m2r resume state of format version {FORMAT_VERSION}")
    if meta["num_timesteps"] != num_timesteps:
        warnings.warn(f"{path} was saved at step {meta['num_timesteps']}, the model at step {num_timesteps} (a run "
                      "stopped between the writes of a checkpoint); the run resumes with its envs starting new "
                      "episodes", M2RWarning, stacklevel=2)  # fmt: skip
        return None
    return meta, arrays


def restore_resume_state(model: Any, state: tuple[dict[str, Any], dict[str, np.ndarray]], where: str = "") -> None:
    """Put :func:`capture`'s state back into ``model`` and its envs, replaying each env's episode; call it after
    SB3 has reset the envs (at the training start). ``where`` names the file in errors: a state that does not fit
    the run is a :class:`CheckpointError`."""
    try:
        _restore(model, state, where)
    except (KeyError, IndexError, TypeError, ValueError, RuntimeError) as err:
        if isinstance(err, CheckpointError):
            raise
        raise CheckpointError(
            f"{where}: does not fit this run's model and envs ({err.__class__.__name__}: "
            f"{err}); delete it to resume with the envs starting new episodes"
        ) from None


def _restore(model: Any, state: tuple[dict[str, Any], dict[str, np.ndarray]], where: str) -> None:
    meta, arrays = state
    saved = _Arrays(arrays)
    venv = model.get_env()
    chain = _chain(venv)
    if meta["wrappers"] != [type(w).__name__ for w in chain] or len(meta["episodes"]) != venv.num_envs:
        raise CheckpointError(f"{where}: saved for envs {meta['wrappers']} x {len(meta['episodes'])}, the run has "
                              f"{[type(w).__name__ for w in chain]} x {venv.num_envs}")  # fmt: skip
    for i, episode in enumerate(meta["episodes"]):
        venv.env_method("m2r_replay", {**episode, "actions": arrays[f"env/{i}/actions"]}, indices=[i])
    for depth, wrapper in enumerate(chain):
        for attr in WRAPPER_STATE.get(type(wrapper), ()):
            value = saved.get(f"vec/{depth}/{attr}", getattr(wrapper, attr))
            setattr(wrapper, attr, value.item() if np.ndim(value) == 0 and not isinstance(value, dict) else value)
        if isinstance(wrapper, VecFrameStack):
            _set_stack(wrapper, saved.get(f"vec/{depth}/stack", _stack(wrapper)))
    model._last_obs = saved.get("last_obs", model._last_obs)  # SB3 has just reset the envs: the live form
    if meta["has_last_original_obs"]:
        model._last_original_obs = saved.get("last_original_obs", model._last_original_obs)
    model._last_episode_starts = saved.arrays["last_episode_starts"].copy()
    rng = meta["rng"]
    version, internal, gauss = rng["python"]
    random.setstate((version, tuple(internal), gauss))
    pos, has_gauss, cached = rng["numpy"]
    np.random.set_state(("MT19937", arrays["rng/numpy"], pos, has_gauss, cached))
    torch.set_rng_state(torch.from_numpy(arrays["rng/torch"].copy()))
    if rng["cuda"] and model.device.type == "cuda":
        torch.cuda.set_rng_state_all([torch.from_numpy(arrays[f"rng/cuda/{i}"].copy()) for i in range(rng["cuda"])])
    if rng["action_space"] is not None:
        model.action_space._np_random = generator_from_state(rng["action_space"])
    shift = getattr(model, "augmentation", None)
    if shift is not None and "rng/image_shift" in arrays:
        shift.generator.set_state(torch.from_numpy(arrays["rng/image_shift"].copy()))
