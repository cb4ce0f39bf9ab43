"""Helpers of the tests that compare trained runs: their model.zip tensors."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from m2r.rl.sb3_zip import read_model_zip
from m2r.run_folder import MODEL_FILE


def tensors(state: Any, prefix: str = "") -> Iterator[tuple[str, np.ndarray]]:
    """(name, array) of every tensor in a (nested) state dict, in order."""
    if isinstance(state, dict):
        for key, value in state.items():
            yield from tensors(value, f"{prefix}{key}.")
    elif isinstance(state, (list, tuple)):
        for i, value in enumerate(state):
            yield from tensors(value, f"{prefix}{i}.")
    elif hasattr(state, "numpy"):
        yield prefix, state.numpy()


def assert_same_weights(a: Path, b: Path) -> None:
    """The model.zip of run folders ``a`` and ``b`` hold the same step count and bit-identical tensors (policy,
    optimizers, M2CURL heads and momentum encoders)."""
    first, second = read_model_zip(a / MODEL_FILE), read_model_zip(b / MODEL_FILE)
    assert first.data["num_timesteps"] == second.data["num_timesteps"]
    assert first.params.keys() == second.params.keys()
    for name, state in first.params.items():
        other = dict(tensors(second.params[name]))
        assert [key for key, _ in tensors(state)] == list(other), name
        for key, value in tensors(state):
            assert np.array_equal(value, other[key]), f"{a / MODEL_FILE} and {b / MODEL_FILE}: {name} {key} differs"
