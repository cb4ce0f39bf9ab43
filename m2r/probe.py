"""Linear probes: how much of the privileged state do frozen encoder features carry?

Features of every frame are regressed onto ``state`` with ridge regression (standardised
features, closed form). The ridge strength is picked on a held-out part of the *training*
episodes, the probe is refitted on all training episodes and scored — R² per state field — on
episodes it never saw. With the default split (``val_fraction=0.1, seed=0``, as ``m2r pretrain``
uses) the scored episodes are also ones the encoder was not pretrained on.

The mean R² leaves out the fields the env declares ``unscored_state`` (held fixed by the task, so
only solver jitter moves them, or angles that wrap at ±π); they are fitted alike (one ridge
strength for all fields) and reported, and ``mean_r2_all`` averages over every field.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
from torch import nn
from torch.utils.data import DataLoader

from m2r.errors import InputError

DEFAULT_ALPHAS = (1e-2, 1e-1, 1.0, 10.0, 1e2, 1e3, 1e4, 1e5)
SELECT_MIN_SPREAD = 0.1  # on m2r's 100-episode expert sets the lowest select/train std ratio is 0.68
DEFAULT_SPLIT = {"val_fraction": 0.1, "seed": 0}  # m2r pretrain's default split


@torch.no_grad()
def extract_features(
    encoder: nn.Module, dataset: Any, batch_size: int = 256, device: str | torch.device = "cpu"
) -> tuple[np.ndarray, np.ndarray]:
    """``(features, states)`` of every frame of a dataset yielding dicts with images and ``state``."""
    encoder = encoder.to(device).eval()
    feats, states = [], []
    for batch in DataLoader(dataset, batch_size=batch_size, shuffle=False):
        feats.append(encoder({k: v.to(device) for k, v in batch.items() if k != "state"}).cpu().double())
        states.append(batch["state"].double())
    return torch.cat(feats).numpy(), torch.cat(states).numpy()


def moving_columns(std: np.ndarray, min_relative: float = 1e-2) -> np.ndarray:
    """Which columns move: a std above ``min_relative`` of the median nonzero std (none if every std is 0)."""
    active = std[std > 0]
    if not active.size:
        return np.zeros(std.shape, dtype=bool)
    return std > min_relative * float(np.median(active))


@dataclass
class Ridge:
    """A fitted ridge regression ``y = ((x - mean) / std) @ coef + intercept``."""

    mean: np.ndarray
    std: np.ndarray
    coef: np.ndarray
    intercept: np.ndarray

    @classmethod
    def fit(cls, x: np.ndarray, y: np.ndarray, alpha: float) -> Ridge:
        """Features whose training std is below 1% of the median feature's are left out (their
        standardised value is 0): a unit that fired in one training frame would otherwise be scaled
        up by 1e6 and blow up every held-out frame it fires in."""
        mean, std = x.mean(0), x.std(0)
        std = np.where(moving_columns(std), std, np.inf)
        z = (x - mean) / std
        y_mean = y.mean(0)
        coef = np.linalg.solve(z.T @ z + alpha * np.eye(z.shape[1]), z.T @ (y - y_mean))
        return cls(mean, std, coef, y_mean)

    def predict(self, x: np.ndarray) -> np.ndarray:
        return ((x - self.mean) / self.std) @ self.coef + self.intercept


def r2_scores(y_true: np.ndarray, y_pred: np.ndarray) -> np.ndarray:
    """R² per column; NaN where the true column is constant (R² undefined)."""
    ss_res = ((y_true - y_pred) ** 2).sum(0)
    ss_tot = ((y_true - y_true.mean(0)) ** 2).sum(0)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(ss_tot > 1e-12, 1.0 - ss_res / ss_tot, np.nan)


def mean_r2(r2: np.ndarray, clip: bool = False) -> float:
    """Mean R² over the fields where it is defined; ``clip`` counts a negative R² (worse than
    predicting the held-out mean) as 0, so one badly extrapolated field cannot dominate the mean."""
    defined = r2[~np.isnan(r2)]
    if clip:
        defined = np.clip(defined, 0.0, None)
    return float(defined.mean()) if defined.size else math.nan


@dataclass
class ProbeResult:
    """R² per state field on held-out episodes, and how the probe was fitted."""

    fields: list[str]
    r2: list[float]
    alpha: float
    n_train: int
    n_test: int
    features_dim: int
    selection: dict[str, float] = field(default_factory=dict)
    std: list[float] = field(default_factory=list)  # of each field over the held-out frames
    unscored: dict[str, str] = field(default_factory=dict)  # fields left out of the mean, and why

    def _scored(self) -> np.ndarray:
        return np.array([r for f, r in zip(self.fields, self.r2) if f not in self.unscored], dtype=float)

    @property
    def mean_r2(self) -> float:
        """Mean R² over the scored fields (all but ``unscored``) where it is defined."""
        return mean_r2(self._scored())

    @property
    def mean_r2_clipped(self) -> float:
        return mean_r2(self._scored(), clip=True)

    @property
    def mean_r2_all(self) -> float:
        """Mean R² over every field where it is defined, the unscored ones included."""
        return mean_r2(np.asarray(self.r2, dtype=float))

    def as_dict(self) -> dict[str, Any]:
        return {
            "mean_r2": self.mean_r2,
            "mean_r2_clipped": self.mean_r2_clipped,
            "mean_r2_all": self.mean_r2_all,
            "unscored": self.unscored,
            "r2": dict(zip(self.fields, self.r2)),
            "std": dict(zip(self.fields, self.std)),
            "alpha": self.alpha,
            "n_train_frames": self.n_train,
            "n_test_frames": self.n_test,
            "features_dim": self.features_dim,
            "alpha_selection": self.selection,
        }


def fit_probe(
    train: tuple[np.ndarray, np.ndarray],
    select: tuple[np.ndarray, np.ndarray],
    test: tuple[np.ndarray, np.ndarray],
    alphas: Sequence[float] = DEFAULT_ALPHAS,
    fields: Sequence[str] | None = None,
    unscored: Mapping[str, str] | None = None,
) -> ProbeResult:
    """Pick α on ``select`` (fitting on ``train``) by the mean R² over every field that varies there
    (std at least ``SELECT_MIN_SPREAD`` of its training std), refit on both, score on ``test``;
    ``unscored`` fields are fitted alike and left out of ``mean_r2`` only."""
    names = list(fields) if fields else [f"state[{i}]" for i in range(train[1].shape[1])]
    # A field that barely varies over the selection episodes (a per-episode value two of them
    # happen to share) divides its error by ~0 there and would pick α alone: it is left out.
    varied = select[1].std(0) >= SELECT_MIN_SPREAD * train[1].std(0)
    scores = {}
    for alpha in alphas:
        r2 = r2_scores(select[1], Ridge.fit(*train, alpha).predict(select[0]))
        scores[alpha] = mean_r2(np.where(varied, r2, np.nan))
    best = max(alphas, key=lambda a: -math.inf if math.isnan(scores[a]) else scores[a])
    x = np.concatenate([train[0], select[0]])
    y = np.concatenate([train[1], select[1]])
    r2 = r2_scores(test[1], Ridge.fit(x, y, best).predict(test[0]))
    return ProbeResult(
        fields=names,
        r2=[float(v) for v in r2],
        alpha=float(best),
        n_train=len(x),
        n_test=len(test[0]),
        features_dim=int(x.shape[1]),
        selection={str(a): s for a, s in scores.items()},
        std=[float(v) for v in test[1].std(0)],
        unscored={f: why for f, why in (unscored or {}).items() if f in names},
    )


def frame_stack_of(encoder: nn.Module, base_channels: dict[str, int]) -> int:
    """The frame stack an encoder was built for: its input channels over the dataset's channels."""
    for m, enc in encoder.encoders.items():
        if enc.in_channels % base_channels[m]:
            raise InputError(f"the encoder's {m} input has {enc.in_channels} channels, the dataset's {m} images "
                             f"{base_channels[m]}: expected a multiple (frames stacked)")  # fmt: skip
    stacks = {m: enc.in_channels // base_channels[m] for m, enc in encoder.encoders.items()}
    if len(set(stacks.values())) != 1:
        raise InputError(f"modalities disagree on the frame stack: {stacks}")
    return next(iter(stacks.values()))


def check_encoder_fits(encoder: nn.Module, info: Any) -> None:
    """The dataset has the images ``encoder`` takes, at its image size; errors name both."""
    space = info.observation_space
    where = ", ".join(map(str, info.paths[:2])) + (", ..." if len(info.paths) > 2 else "")
    missing = [m for m in encoder.modalities if m not in space.spaces]
    if missing:
        raise InputError(f"the encoder takes {', '.join(encoder.modalities)} images but {where} has no "
                         f"{', '.join(missing)} (it has {', '.join(sorted(space.spaces))})")  # fmt: skip
    for m, enc in encoder.encoders.items():
        size = tuple(space[m].shape[:2])
        if size != (enc.image_size, enc.image_size):
            raise InputError(f"the encoder takes {m} images of {enc.image_size}x{enc.image_size}, {where} holds "
                             f"{size[0]}x{size[1]}")  # fmt: skip


def check_finite(dataset: Any, features: np.ndarray, states: np.ndarray, names: Sequence[str] | None) -> None:
    """Every state and feature finite; else an error naming the frame (the R² would be nan)."""
    for what, values in (("state", states), ("features", features)):
        bad = np.argwhere(~np.isfinite(values))
        if not len(bad):
            continue
        i, j = (int(v) for v in bad[0])
        ref, t = dataset.episode_index(i)
        where = f"{ref.path} [{ref.name}/observations/state frame {t}]"
        if what == "state":
            field = names[j] if names and j < len(names) else f"state[{j}]"
            raise InputError(f"{where}: {field} is {values[i, j]}; expected finite numbers (a damaged or edited "
                             f"file? {len(bad)} non-finite value(s)): the probe's R² would be nan")  # fmt: skip
        raise InputError(
            f"the encoder gives non-finite features ({values[i, j]}) for {ref.path} {ref.name} frame {t}; expected "
            "finite ones (do its weights or normalisation statistics hold nan or inf?)"
        )


def stack_features(features: np.ndarray, frame_index: np.ndarray, k: int) -> np.ndarray:
    """Each frame's features after those of the ``k - 1`` frames before it in its episode, oldest first, zeros
    before the episode's first frame: what ``m2r finetune --feature-stack k`` hands the policy. ``frame_index``
    is each row's frame number within its episode (rows in episode order)."""
    parts = []
    for lag in range(k - 1, -1, -1):
        shifted = np.zeros_like(features)
        shifted[lag:] = features[: len(features) - lag]
        shifted[frame_index < lag] = 0
        parts.append(shifted)
    return np.concatenate(parts, axis=1)


def probe_encoder(
    encoder: nn.Module,
    data: Any,
    val_fraction: float = DEFAULT_SPLIT["val_fraction"],
    seed: int = DEFAULT_SPLIT["seed"],
    select_fraction: float = 0.2,
    alphas: Sequence[float] = DEFAULT_ALPHAS,
    batch_size: int = 256,
    device: str | torch.device = "cpu",
    all_fields: bool = False,
    feature_stack: int = 1,
    test_data: Any = None,
) -> ProbeResult:
    """Fit and score a ridge probe of ``encoder`` on an m2r dataset (see the module docstring);
    ``all_fields`` scores every state field, ignoring the env's ``unscored_state``; ``feature_stack`` k > 1
    probes each frame's features beside those of the k - 1 frames before it (:func:`stack_features`);
    ``test_data``: score the probe fitted on ``data``'s training episodes on every episode of this dataset
    instead of ``data``'s held-out ones (e.g. the states a trained policy visits, ``m2r collect --policy``)."""
    from m2r.data import FrameDataset, read_info, split_episodes
    from m2r.envs import unscored_state

    info = read_info(data)
    check_encoder_fits(encoder, info)
    test_info = None if test_data is None else read_info(test_data)
    if test_info is not None:
        check_encoder_fits(encoder, test_info)
        for what, ours, theirs in (("env", info.env_id, test_info.env_id),
                                   ("state fields", info.state_names, test_info.state_names)):  # fmt: skip
            if ours != theirs:
                raise InputError(f"--test-data {test_data} has {what} {theirs}, --data {data} {ours}: expected the "
                                 "same (a probe of one task's state scored on another's)")  # fmt: skip
    modalities = list(encoder.modalities)
    base = {m: int(info.observation_space[m].shape[-1]) for m in modalities}
    stack = frame_stack_of(encoder, base)
    train_refs, test_refs = split_episodes(info, val_fraction=val_fraction, seed=seed)
    if not test_refs:
        raise InputError(f"the probe needs held-out episodes: --val-fraction {val_fraction} leaves none of the "
                         f"{len(train_refs)} episodes")  # fmt: skip
    if len(train_refs) < 2:
        raise InputError(f"the probe needs at least two training episodes (one to choose the ridge strength); "
                         f"--val-fraction {val_fraction} leaves {len(train_refs)}")  # fmt: skip
    order = np.random.default_rng(seed).permutation(len(train_refs))
    n_sel = min(len(train_refs) - 1, max(1, round(len(train_refs) * select_fraction)))
    sel_refs = [train_refs[i] for i in sorted(order[:n_sel])]
    fit_refs = [train_refs[i] for i in sorted(order[n_sel:])]

    def features(refs: list, source: Any = data) -> tuple[np.ndarray, np.ndarray]:
        ds = FrameDataset(source, keys=(*modalities, "state"), episodes=refs, frame_stack=stack)
        x, y = extract_features(encoder, ds, batch_size, device)
        check_finite(ds, x, y, info.state_names)
        if feature_stack > 1:
            x = stack_features(x, np.array([ds.episode_index(i)[1] for i in range(len(ds))]), feature_stack)
        return x, y

    unscored = {} if all_fields else unscored_state(info.env_id)
    test = features(test_refs) if test_info is None else features(test_info.episodes, test_data)
    splits = features(fit_refs), features(sel_refs), test
    return fit_probe(*splits, alphas, info.state_names, unscored)
