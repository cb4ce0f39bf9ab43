"""RL on Stable-Baselines3: m2r's encoders as features, RAD and the paper's online M2CURL.

``M2RExtractor`` plugs the encoders into any SB3 policy; ``M2RSAC`` / ``M2RPPO`` add augmentation
and the contrastive loss; :func:`m2r.rl.train.finetune` is what ``m2r finetune`` runs.
:mod:`m2r.rl.sb3_zip` reads and writes SB3 model zips without unpickling; :mod:`m2r.rl.zip_encoder`
gives :func:`m2r.load_encoder` the encoder of one.

:mod:`m2r.rl.algorithms` is the registry of the ``--algo`` names and :mod:`m2r.rl.settings` a run's
options with their defaults. Attributes are imported on first use, so that both stay light for the CLI.
"""

from __future__ import annotations

import importlib
from typing import Any

_LAZY = {
    "M2RExtractor": "m2r.rl.extractor",
    "M2RSAC": "m2r.rl.sac",
    "M2RPPO": "m2r.rl.ppo",
    "FinetuneSettings": "m2r.rl.settings",
    "finetune": "m2r.rl.train",
}

__all__ = ["M2RPPO", "M2RSAC", "FinetuneSettings", "M2RExtractor", "finetune"]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'm2r.rl' has no attribute {name!r}")
