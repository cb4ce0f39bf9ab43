"""Names of the RL algorithms and modes (light: the CLI imports this to build its parser)."""

ALGOS = ("sac", "ppo", "rad_sac", "rad_ppo", "m2curl_sac", "m2curl_ppo")
MODES = ("scratch", "frozen", "finetune", "joint")
OBS_MODES = ("visuotactile", "visual", "tactile", "state")


def family(algo: str) -> str:
    """``sac`` or ``ppo``: the base algorithm an m2r algorithm extends."""
    return "sac" if algo.endswith("sac") else "ppo"
