"""Shared fixtures: small real datasets collected with the tasks' scripted experts."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def edge_rollouts(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """16 short EdgeFollow episodes (31 frames each), visuotactile at 64x64, from the noisy expert."""
    import m2r.envs  # noqa: F401  (registers the tasks)
    from m2r.data import collect

    out = tmp_path_factory.mktemp("rollouts") / "edge.h5"
    collect(
        "m2r/EdgeFollow-v0",
        {"obs_mode": "visuotactile", "image_size": 64},
        policy="expert",
        episodes=16,
        out=out,
        seed=0,
        max_episode_steps=30,
        expert_noise=0.3,
        progress=False,
        fsync=False,
    )
    return out
