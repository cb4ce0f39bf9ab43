"""m2r: visuotactile reinforcement learning with M2CURL.

Pipeline: ``m2r collect`` (pybullet tasks -> HDF5), ``m2r pretrain`` (Lightning, the M2CURL loss),
``m2r finetune`` (SB3 SAC/PPO with frozen, fine-tuned or jointly trained encoders), ``m2r report``.
"""

from __future__ import annotations

from typing import Any

__version__ = "0.1.0"

__all__ = ["__version__", "load_encoder", "load_policy"]

from m2r.tasks import register_tasks as _register_tasks

_register_tasks()  # m2r's tasks become gymnasium.make-able; string entry points: pybullet loads on first make


_SUBPACKAGES = ("data", "envs", "export", "nn", "pretrain", "report", "rl", "viz")


def __getattr__(name: str) -> Any:
    """``m2r.rl``, ``m2r.data``, ...: subpackages import on first use (``m2r.rl.M2RExtractor`` after ``import m2r``)."""
    if name in _SUBPACKAGES:
        import importlib

        return importlib.import_module(f"m2r.{name}")
    raise AttributeError(f"module 'm2r' has no attribute {name!r}")


def load_encoder(path: str, **kwargs: Any):
    """Load an encoder from an m2r checkpoint, a Lightning ``.ckpt`` or an SB3 model zip.

    Returns a ``torch.nn.Module`` with a ``features_dim`` attribute (see :mod:`m2r.checkpoint`).
    Nothing is unpickled unless ``allow_pickle=True``, for a foreign SB3 zip you trust as much as a
    program (unpickling runs any code in the file).
    """
    from m2r.checkpoint import load_encoder as _load

    return _load(path, **kwargs)


def load_policy(run_dir: str, **kwargs: Any):
    """The policy of an ``m2r finetune`` run folder; ``.predict(obs, deterministic=True)`` takes the env's own
    observation and applies what the run's env did in training (frame stack, frozen encoder, feature stack,
    saved normalisation). The way to act with a trained model: its ``model.zip`` alone, loaded by SB3, takes
    the frozen encoder's features of a run that cached them, not the env's observation. See
    :func:`m2r.rl.run_policy.load_policy` (``device``, ``trust_env_module``)."""
    from m2r.rl.run_policy import load_policy as _load

    return _load(run_dir, **kwargs)
