"""m2r's task ids and their Gymnasium registration, without importing pybullet (``import m2r`` runs it),
and :func:`make_env`, the one way every stage (collection, RL, rendering) builds an env from an id.

Entry points are strings, so registering costs nothing: ``gymnasium.make("m2r/EdgeFollow-v0")`` and
SB3's ``make_vec_env("m2r/EdgeFollow-v0")`` work after ``import m2r``; pybullet loads on the first make.
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import os
import sys
from collections.abc import Callable, Iterator, Mapping
from typing import TYPE_CHECKING, Any, TypeVar

from m2r.errors import InputError, env_error

if TYPE_CHECKING:
    import gymnasium as gym
    from gymnasium.envs.registration import EnvSpec

# id -> (entry point, max episode steps: Tactile Gym 2's M2CURL settings)
TASKS: dict[str, tuple[str, int]] = {
    "m2r/EdgeFollow-v0": ("m2r.envs.edge_follow:EdgeFollowEnv", 200),
    "m2r/ObjectPush-v0": ("m2r.envs.object_push:ObjectPushEnv", 350),
    "m2r/SurfaceFollowVert-v0": ("m2r.envs.surface_follow:SurfaceFollowVertEnv", 350),
}


def register_tasks() -> None:
    """Register m2r's tasks with Gymnasium (idempotent)."""
    from gymnasium.envs.registration import register, registry

    for env_id, (entry, steps) in TASKS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry, max_episode_steps=steps)


T = TypeVar("T")
# The modules of ``module:EnvId`` ids the user named (on the command line, to a Python function, or all of them
# with --trust-env-module), separated by commas; an environment variable, so that spawned workers see it too.
TRUSTED_ENV = "M2R_TRUSTED_ENV_MODULES"
ALL_MODULES = "*"


def env_module(env_id: str) -> str | None:
    """The module of a ``module:EnvId`` id (``None`` for a registered id such as ``m2r/EdgeFollow-v0``)."""
    return env_id.split(":", 1)[0] if isinstance(env_id, str) and ":" in env_id else None


def _trusted() -> set[str]:
    return {m for m in os.environ.get(TRUSTED_ENV, "").split(",") if m}


def is_trusted(module: str) -> bool:
    """Whether m2r may import ``module`` for an env id: the user named it, or it is imported already."""
    trusted = _trusted()
    return module in sys.modules or module in trusted or ALL_MODULES in trusted


@contextlib.contextmanager
def trusting(*env_ids: str | None, all_modules: bool = False) -> Iterator[None]:
    """Within the block, the modules of ``env_ids`` (``module:EnvId``; others are ignored), or every module
    (``all_modules``, what ``--trust-env-module`` gives), may be imported to build an env; as before afterwards."""
    before = os.environ.get(TRUSTED_ENV)
    named = {m for m in map(env_module, env_ids) if m}
    if all_modules:
        named.add(ALL_MODULES)
    os.environ[TRUSTED_ENV] = ",".join(sorted(_trusted() | named))
    try:
        yield
    finally:
        if before is None:
            os.environ.pop(TRUSTED_ENV, None)
        else:
            os.environ[TRUSTED_ENV] = before


def trusts_env_argument(func: Callable[..., T]) -> Callable[..., T]:
    """A function whose first argument is an env id its caller names (or a stage's settings, whose ``env`` it is):
    within a call, its module may be imported."""

    @functools.wraps(func)
    def wrapper(env_id: Any, *args: Any, **kwargs: Any) -> T:
        with trusting(env_id if isinstance(env_id, str) else getattr(env_id, "env", None)):
            return func(env_id, *args, **kwargs)

    return wrapper


def trust_env_module(env_id: str) -> None:
    """Let m2r import the module of ``env_id`` (``module:EnvId``) from now on in this process and its workers,
    e.g. for a run folder of one's own whose config.yaml names it (importing a module runs its code)."""
    module = env_module(env_id)
    if module is None:
        return
    os.environ[TRUSTED_ENV] = ",".join(sorted(_trusted() | {module}))


def check_env_module(env_id: str, source: str | None = None) -> None:
    """Refuse an env id whose module m2r would have to import when the user did not name it; ``source`` is
    the file that names it (a preset, a run's config.yaml)."""
    module = env_module(env_id)
    if module is None or is_trusted(module):
        return
    where = source or f"--env {env_id}"
    raise InputError(
        f"{where}: the env {env_id!r} names the Python module {module!r}; importing it would run its code, and m2r "
        "imports a module only when you name it yourself (--env MODULE:ENV on the command line) or pass "
        f"--trust-env-module, if you trust {source or 'the file that names it'} as much as a program "
        "(in Python: m2r.tasks.trust_env_module)"
    )


def _import_outside_cwd(module: str) -> None:
    """Import ``module`` without looking in the current folder (``python -m`` puts it first on sys.path): a
    file lying in the folder a command runs in is never imported for an env id; PYTHONPATH entries stay."""
    cwd = os.getcwd()
    explicit = {os.path.abspath(p) for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p}
    path = [p for p in sys.path if os.path.abspath(p or ".") != cwd or (p and os.path.abspath(p) in explicit)]
    saved, sys.path[:] = list(sys.path), path
    try:
        importlib.import_module(module)
    finally:
        sys.path[:] = saved


def env_spec(env_id: str) -> EnvSpec:
    """The registered spec of ``env_id``; ``module:EnvId`` (Gymnasium's syntax) imports ``module`` first, when
    the user named it (:func:`check_env_module`), and never from the current folder."""
    import gymnasium as gym

    if not isinstance(env_id, str) or not env_id:
        raise InputError(f"--env {env_id!r}: expected a task id such as m2r/EdgeFollow-v0 (or module:EnvId)")
    name = env_id
    module = env_module(env_id)
    if module is not None:
        name = env_id.split(":", 1)[1]
        check_env_module(env_id)
        try:
            _import_outside_cwd(module)
        except ImportError as err:
            raise InputError(
                f"--env {env_id}: cannot import module {module!r}: {err} (m2r does not look in the current folder: "
                "install the module or put its folder on PYTHONPATH)"
            ) from None
    try:
        return gym.spec(name)
    except gym.error.Error as err:
        raise InputError(f"--env {env_id}: {err}") from None


def make_env(
    env: str | EnvSpec, env_kwargs: Mapping[str, Any] | None = None, max_episode_steps: int | None = None
) -> gym.Env:
    """One env of ``env`` (an id or a spec); an unknown id, env kwarg or bad value is an InputError naming it."""
    import gymnasium as gym

    spec = env_spec(env) if isinstance(env, str) else env
    kwargs = dict(env_kwargs or {})
    if max_episode_steps:
        kwargs["max_episode_steps"] = max_episode_steps
    try:
        return gym.make(spec, **kwargs)
    except (TypeError, ValueError, gym.error.Error) as err:  # an unknown kwarg, a bad value
        raise InputError(env_error(spec.id, kwargs, err)) from None
