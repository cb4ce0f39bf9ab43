"""Names of the RL algorithms and modes: the registry's (:mod:`m2r.rl.algorithms`), under their old import path."""

from m2r.choices import OBS_MODES
from m2r.rl.algorithms import ALGOS, MODES, family

__all__ = ["ALGOS", "MODES", "OBS_MODES", "family"]
