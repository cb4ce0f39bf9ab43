"""Names the parts share and the command line offers as choices; light to import (no torch, h5py,
pybullet or SB3), so that building the CLI's parsers stays fast."""

from __future__ import annotations

# Observation modes of m2r's tasks; the ``*_and_feature`` ones add Tactile Gym 2's ``extended_feature``
# vector (TCP and goal pose) to the images, on the tasks that define one.
OBS_MODES = (
    "visuotactile", "visual", "tactile", "state",
    "visuotactile_and_feature", "visual_and_feature", "tactile_and_feature",
)  # fmt: skip
FEATURE_SUFFIX = "_and_feature"
ARCHITECTURES = ("nature", "curl")  # image encoders (m2r.nn.encoders)
COMPRESSIONS = ("gzip-1", "gzip-4", "gzip-9", "lzf", "none")  # image chunks of datasets (m2r.data.format)
DEFAULT_COMPRESSION = "gzip-1"
