"""m2r's visuotactile pybullet tasks (Tactile Gym 2 semantics), registered with Gymnasium.

import gymnasium, m2r.envs
env = gymnasium.make("m2r/EdgeFollow-v0", obs_mode="visuotactile", image_size=64)
"""

from __future__ import annotations

import contextlib
import inspect
import sys
from collections.abc import Mapping
from typing import Any

from gymnasium.envs.registration import EnvSpec, registry

from m2r.envs.base import FEATURE_KEY, OBS_MODES, REWARD_MODES, TactileEnv, modalities
from m2r.envs.experts import expert_policy
from m2r.tasks import TASKS, register_tasks

register_tasks()


def _spec(env_id: str) -> EnvSpec | None:
    """The registration of ``env_id``, also in gymnasium's ``module:EnvId`` form once that module is imported
    (it is never imported here: a name read from a file must not run code)."""
    module, sep, name = env_id.rpartition(":")
    if sep and module in sys.modules:
        return registry.get(name)
    return registry.get(env_id)


def env_class(env_id: str) -> type | None:
    """The class (or creator) registered as ``env_id``, without building an env; ``None`` if unregistered."""
    spec = _spec(env_id)
    return None if spec is None else _creator(spec)


def _creator(spec: EnvSpec) -> Any:
    from gymnasium.envs.registration import load_env_creator

    entry = spec.entry_point
    return load_env_creator(entry) if isinstance(entry, str) else entry


def effective_kwargs(env_id: str, kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """``kwargs`` with every keyword default of ``env_id``'s constructor and registration filled in, so that
    ``{}`` and ``{"image_size": 64}`` compare equal for an env whose default size is 64; ``kwargs`` as given
    for an env that is not registered."""
    spec = _spec(env_id)
    if spec is None:
        return dict(kwargs)
    defaults: dict[str, Any] = {}
    creator = _creator(spec)
    with contextlib.suppress(TypeError, ValueError):  # a creator without a readable signature: no defaults
        for name, param in inspect.signature(creator).parameters.items():
            if isinstance(param.default, (str, int, float, bool, type(None))) and param.kind is not param.VAR_KEYWORD:
                defaults[name] = param.default  # a default that is not a plain value (or none) is left out
    return {**defaults, **(spec.kwargs or {}), **kwargs}


def unscored_state(env_id: str) -> dict[str, str]:
    """The state fields a probe leaves out of its mean for ``env_id``, with why (``{}`` for an env
    that is not registered or declares none); reads the env class without building it."""
    return dict(getattr(env_class(env_id), "unscored_state", {}))


__all__ = [
    "FEATURE_KEY", "OBS_MODES", "REWARD_MODES", "TASKS", "TactileEnv", "effective_kwargs", "env_class",
    "expert_policy", "modalities", "unscored_state",
]  # fmt: skip
