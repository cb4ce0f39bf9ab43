"""Names the parts share and the command line offers as choices; light to import (no torch, h5py,
pybullet or SB3), so that building the CLI's parsers stays fast."""

from __future__ import annotations

BASIC_OBS_MODES = ("visuotactile", "visual", "tactile", "state")  # observation modes every m2r task offers
# The ``*_and_feature`` modes add Tactile Gym 2's ``extended_feature`` vector (TCP and goal pose) to the
# images, on the tasks that define one (``TactileEnv.obs_modes()``).
FEATURE_SUFFIX = "_and_feature"
OBS_MODES = (*BASIC_OBS_MODES, *(m + FEATURE_SUFFIX for m in BASIC_OBS_MODES if m != "state"))
ARCHITECTURES = ("nature", "curl")  # image encoders (m2r.nn.encoders)
# RL learning rates: constant, or falling linearly to 0 over the run's --steps (m2r.rl.build)
LR_SCHEDULES = ("constant", "linear")
COMPRESSIONS = ("gzip-1", "gzip-4", "gzip-9", "lzf", "none")  # image chunks of datasets (m2r.data.format)
DEFAULT_COMPRESSION = "gzip-1"
