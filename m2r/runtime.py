"""Process-wide runtime settings: torch threads and seeding, set deliberately in one place."""

from __future__ import annotations

import contextlib
import os
import random

import numpy as np


def default_threads() -> int:
    """Threads for torch's intra-op pool: ``M2R_THREADS`` if set, else the usable CPU count."""
    env = os.environ.get("M2R_THREADS")
    if env:
        return max(1, int(env))
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - non-Linux
        return max(1, os.cpu_count() or 1)


def configure_torch(threads: int | None = None) -> int:
    """Set torch's intra-op thread count (and inter-op to 1); returns the count used."""
    import torch

    n = threads or default_threads()
    torch.set_num_threads(n)
    with contextlib.suppress(RuntimeError):  # settable once per process
        torch.set_num_interop_threads(1)
    return n


def seed_everything(seed: int) -> None:
    """Seed python, numpy and torch."""
    import torch

    random.seed(seed)
    np.random.seed(seed % (2**32))
    torch.manual_seed(seed)
