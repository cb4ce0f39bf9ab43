"""A trained run's policy on the env's own observations: :func:`load_policy` (``m2r.load_policy``).

    policy = m2r.load_policy("data/runs/m2r-EdgeFollow-v0__sac__frozen__visuotactile__s0")
    env = gymnasium.make("m2r/EdgeFollow-v0", **policy.env_kwargs)
    obs, info = env.reset(seed=0)
    policy.reset()                      # at each new episode (frame and feature stacks start empty)
    action, _ = policy.predict(obs, deterministic=True)

A run's model does not act on the env's observation alone: in training the env was wrapped (frames stacked,
a frozen encoder's features cached in place of the images and stacked, observations normalised with running
statistics), and SB3 loading ``model.zip`` by itself gets none of that. :class:`RunPolicy` puts the same
wrappers, with the run's saved encoder and statistics, between the observation and the model.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv, VecFrameStack

from m2r.errors import InputError
from m2r.run_folder import CONFIG_FILE, MODEL_FILE


class _Feed(VecEnv):
    """A one-env VecEnv whose observation is what :class:`RunPolicy` is given (no simulation behind it)."""

    def __init__(self, observation_space: spaces.Dict, action_space: spaces.Space) -> None:
        super().__init__(1, observation_space, action_space)
        self.obs: dict[str, np.ndarray] = {}

    def reset(self) -> dict[str, np.ndarray]:
        return self.obs

    def step_async(self, actions: np.ndarray) -> None:
        pass

    def step_wait(self) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray, list[dict[str, Any]]]:
        return self.obs, np.zeros(1, np.float32), np.zeros(1, bool), [{}]

    def close(self) -> None:
        pass

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [None]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        pass

    def env_method(self, method_name: str, *args: Any, indices: Any = None, **kwargs: Any) -> list[Any]:
        return [None]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [False]


class RunPolicy:
    """A run's model behind its env wrappers; :meth:`predict` takes one observation of the env itself.

    ``model`` is the SB3 model (:class:`~m2r.rl.M2RSAC` / :class:`~m2r.rl.M2RPPO`), ``config`` the run's
    config.yaml, ``observation_space`` / ``action_space`` the env's, ``env_id`` and ``env_kwargs`` how to make
    the env (``gymnasium.make(policy.env_id, **policy.env_kwargs)``).
    """

    def __init__(self, model: Any, venv: VecEnv, feed: _Feed, config: dict[str, Any]) -> None:
        self.model, self.config = model, config
        self._venv, self._feed = venv, feed
        self.observation_space: spaces.Dict = feed.observation_space
        self.action_space: spaces.Space = feed.action_space
        self._started = False

    @property
    def env_id(self) -> str:
        return self.config["env"]

    @property
    def env_kwargs(self) -> dict[str, Any]:
        from m2r.rl.build import run_env_kwargs

        return run_env_kwargs(self.config)

    def reset(self) -> None:
        """Start a new episode: the next observation fills the frame and feature stacks afresh."""
        self._started = False

    def predict(
        self,
        observation: dict[str, np.ndarray],
        state: Any = None,
        episode_start: bool | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, None]:
        """``(action, None)`` for one observation of the env (SB3's signature; ``episode_start=True`` is
        :meth:`reset`). Consecutive calls are consecutive steps of one episode."""
        if not isinstance(observation, dict):
            raise InputError(f"expected the env's observation, a dict with keys {sorted(self.observation_space.spaces)}"
                             f", got {type(observation).__name__}")  # fmt: skip
        obs = {}
        for key, space in self.observation_space.spaces.items():
            if key not in observation:
                raise InputError(f"the observation has no {key!r} (it has {sorted(observation)}); expected the env's "
                                 f"observation with keys {sorted(self.observation_space.spaces)}")  # fmt: skip
            value = np.asarray(observation[key], dtype=space.dtype)
            if value.shape != space.shape:
                raise InputError(f"observation {key!r} has shape {value.shape}; expected one observation of the env, "
                                 f"shape {space.shape}")  # fmt: skip
            obs[key] = value[None]
        self._feed.obs = obs
        if episode_start or not self._started:
            model_obs = self._venv.reset()
            self._started = True
        else:
            model_obs = self._venv.step(np.zeros((1, *self.action_space.shape), self.action_space.dtype))[0]
        action, _ = self.model.predict(model_obs, deterministic=deterministic)
        return action[0], None


def load_policy(run_dir: str | os.PathLike, device: str = "cpu", trust_env_module: bool = False) -> RunPolicy:
    """The policy of an ``m2r finetune`` run folder, acting on the env's own observations (see the module
    docstring): the model rebuilt from ``config.yaml`` with ``model.zip``'s tensors (nothing unpickled), behind
    the run's frame stack, frozen encoder (``encoder.pt``), feature stack and saved normalisation. ``run_dir``
    may also be a model ``.zip`` in the run folder (``RUN/model.zip``): that file's tensors are loaded.

    ``trust_env_module``: the run's env is ``module:EnvId`` and you trust the folder to import ``module`` (which
    runs its code); otherwise such a run is refused.
    """
    from m2r.rl.build import run_env_kwargs, wrap_run_env
    from m2r.rl.loading import check_model_config, load_model
    from m2r.rl.sb3_zip import read_model_zip, run_config
    from m2r.rl.settings import complete_config
    from m2r.tasks import check_env_module, make_env, trusting

    run_dir = Path(run_dir)
    model_path = run_dir / MODEL_FILE
    if run_dir.suffix == ".zip" and not run_dir.is_dir():
        run_dir, model_path = run_dir.parent, run_dir
    cfg = run_config(model_path)  # checked as every model loader checks it (CheckpointError)
    if not model_path.is_file():
        raise FileNotFoundError(f"{model_path}: no such file; has the run saved a checkpoint yet?")
    cfg = complete_config(cfg)
    check_model_config(read_model_zip(model_path, tensors=False), cfg)
    with trusting(cfg["env"]) if trust_env_module else contextlib.nullcontext():
        check_env_module(cfg["env"], str(run_dir / CONFIG_FILE))
        env = make_env(cfg["env"], run_env_kwargs(cfg))
    try:
        feed = _Feed(env.observation_space, env.action_space)
    finally:
        env.close()
    venv: VecEnv = feed
    if int(cfg.get("frame_stack") or 1) > 1:
        venv = VecFrameStack(venv, int(cfg["frame_stack"]), channels_order="last")
    venv = wrap_run_env(venv, cfg, run_dir, training=False)
    model = load_model(model_path, venv, cfg, device=device)
    return RunPolicy(model, venv, feed, cfg)
