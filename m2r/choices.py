"""Names the parts share and the command line offers as choices; light to import (no torch, h5py,
pybullet or SB3), so that building the CLI's parsers stays fast."""

from __future__ import annotations

OBS_MODES = ("visuotactile", "visual", "tactile", "state")  # observation modes of m2r's tasks
ARCHITECTURES = ("nature", "curl")  # image encoders (m2r.nn.encoders)
COMPRESSIONS = ("gzip-1", "gzip-4", "gzip-9", "lzf", "none")  # image chunks of datasets (m2r.data.format)
DEFAULT_COMPRESSION = "gzip-1"
