"""The settings of one collection (``m2r collect``), with the command's defaults; light to import.

Each field of :class:`CollectSettings` is one ``m2r collect`` flag (:func:`m2r.settings.option`), one
preset key and one key of the ``config.yaml`` written beside the dataset; :func:`m2r.data.collect` takes
the settings whole.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from m2r.checks import COUNT, NON_NEGATIVE, POSITIVE_INT, SEED, Number, env_kwargs_of
from m2r.choices import COMPRESSIONS, DEFAULT_COMPRESSION, OBS_MODES
from m2r.settings import StageSettings, as_text, option

MAX_EPISODES = 10_000_000  # far beyond any dataset; a guard against a typo that would list 1e12 episodes
EPISODES = Number(int, 0, MAX_EPISODES)


@dataclass(frozen=True, kw_only=True)
class CollectSettings(StageSettings):
    """Everything ``m2r collect`` takes (see its ``--help``); ``env`` and ``out`` are required."""

    STAGE = "collect"

    env: str = option(required=True, help="Gymnasium id: m2r/EdgeFollow-v0, or module:EnvId for any env")
    # "expert", "random", a path to an SB3 zip, or (from Python) a picklable factory(env) -> policy
    policy: Any = option("expert", type=str, help="expert | random | PATH to an SB3 model .zip")
    trust_pickle: bool = option(
        False,
        action="store_true",
        help="--policy: also load an SB3 zip that is not an m2r finetune model by unpickling it: this RUNS ANY "
        "CODE the file holds, so only for a file you trust as much as a program (m2r's models never need it)",
    )
    episodes: int = option(10, type=EPISODES, help="episodes in the whole dataset (all shards)")
    out: str = option(required=True, help="a .h5 file (one worker), or a folder that gets one shard per worker")
    workers: int = option(1, type=POSITIVE_INT, help="parallel processes, one shard file each")
    seed: int = option(0, type=SEED, help="episode e is seeded from (seed, e) alone")
    # text from the command line, a mapping from a preset or Python
    env_kwargs: str | dict[str, Any] | None = option(None, help='env constructor kwargs: JSON or "key=value,key=value"')
    obs_mode: str | None = option(None, choices=OBS_MODES, help="shortcut for env kwarg obs_mode")
    image_size: int | None = option(None, type=POSITIVE_INT, help="shortcut for env kwarg image_size")
    max_episode_steps: int | None = option(None, type=POSITIVE_INT, help="override the env's step limit")
    expert_noise: float = option(0.0, type=NON_NEGATIVE, help="action noise of --policy expert")
    deterministic: bool = option(False, action="store_true", help="SB3 policies: deterministic actions")
    shard_index: int = option(0, type=COUNT, help="this machine's slice: episodes e %% n == i")
    num_shards: int = option(1, type=POSITIVE_INT, help="number of machines collecting slices")
    compression: str = option(
        DEFAULT_COMPRESSION,
        choices=COMPRESSIONS,
        help="image compression (lossless); gzip is readable by every HDF5 tool",
    )
    resume: bool = option(False, action="store_true", help="continue an existing dataset (same options)")
    overwrite: bool = option(False, action="store_true", help="replace an existing dataset")
    no_progress: bool = option(False, action="store_true", help="no progress bar")

    def __post_init__(self) -> None:
        as_text(self, "out", "policy")

    def env_options(self) -> dict[str, Any]:
        """The env kwargs of ``env_kwargs``, ``obs_mode`` and ``image_size`` (the last two win)."""
        return env_kwargs_of(self)

    def dataset_config(self) -> dict[str, Any]:
        """What the ``config.yaml`` beside the dataset holds: the set options (``None`` is the default, and a
        preset cannot say it to a choices option), less how this command treated what was there."""
        return {k: v for k, v in self.saved().items() if v is not None}
