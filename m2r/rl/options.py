"""Names of the RL algorithms and modes (light: the CLI imports this to build its parser)."""

from m2r.choices import OBS_MODES

__all__ = ["ALGOS", "MODES", "OBS_MODES", "family"]

ALGOS = ("sac", "ppo", "rad_sac", "rad_ppo", "m2curl_sac", "m2curl_ppo")
MODES = ("scratch", "frozen", "finetune", "joint")


def family(algo: str) -> str:
    """``sac`` or ``ppo``: the base algorithm an m2r algorithm extends."""
    return "sac" if algo.endswith("sac") else "ppo"
