"""The registry of m2r's RL algorithms: one entry per ``--algo``, which everything else reads.

Light to import (the SB3 classes are imported on first use of :attr:`Family.cls`), so the CLI can build
its parser from it. What sets the algorithms apart lives here and nowhere else: their SB3 class, the
SB3 options they take, whether they learn off-policy (a replay buffer), augment, add L_MM, their M2CURL
defaults, labels and plot style. A new algorithm is one entry of :data:`ALGORITHMS`; a new base algorithm
also one of :data:`FAMILIES` and the module of its class (docs/rl.md, "Adding an algorithm family").
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from m2r.settings import M2CURLSettings

MODES = ("scratch", "frozen", "finetune", "joint")


@dataclass(frozen=True)
class Family:
    """A base algorithm (SB3's SAC or PPO) as m2r extends it."""

    name: str  # "sac" | "ppo"
    display: str  # "SAC"
    class_path: str  # "module:Class" of m2r's subclass
    hyperparameters: tuple[str, ...]  # the SB3 arguments a preset or flag may set (unset: SB3's default)
    off_policy: bool  # learns from a replay buffer (SAC), not from fresh rollouts (PPO)
    # the paper's M2CURL settings of the family where they differ from M2CURLSettings' defaults (β, temperature)
    m2curl: Mapping[str, float] = field(default_factory=dict)
    contrastive_options: tuple[str, ...] = ()  # run options its M2CURL variant takes besides the M2CURL settings
    line_style: str = "-"  # matplotlib line style of its learning curves (m2r report)
    # "module:Class" of its policy on cached frozen features, which also acts on the env's own observations
    features_policy_path: str = ""
    zip_marker: str = ""  # an SB3 value only this family's model.zip holds (tells the family of a zip without m2r.json)
    # env steps/s a study assumes for a run of the family before it has measured one (CPU, 64 px, one thread)
    typical_steps_per_second: float = 10.0

    @property
    def cls(self) -> type:
        """m2r's SB3 algorithm class (imports SB3 and torch)."""
        return _load(self.class_path)

    @property
    def features_policy(self) -> type:
        """The SB3 policy class of a frozen run with cached features (imports SB3 and torch)."""
        return _load(self.features_policy_path)

    def m2curl_settings(self) -> M2CURLSettings:
        """The family's default M2CURL settings in joint training."""
        return M2CURLSettings.from_flat(self.m2curl, strict=True)

    @property
    def beta(self) -> float:
        """The paper's weight of L_MM in joint training."""
        return self.m2curl_settings().beta

    @property
    def temperature(self) -> float:
        """The paper's InfoNCE temperature in joint training."""
        return self.m2curl_settings().temperature


def _load(path: str) -> type:
    module, name = path.split(":")
    return getattr(importlib.import_module(module), name)


FAMILIES: dict[str, Family] = {
    "sac": Family("sac", "SAC", "m2r.rl.sac:M2RSAC",
                  ("learning_rate", "buffer_size", "learning_starts", "batch_size", "tau", "gamma", "train_freq",
                   "gradient_steps", "ent_coef", "target_entropy", "target_update_interval", "n_steps"),
                  off_policy=True,
                  contrastive_options=("critic_encoder_copy_interval",),
                  features_policy_path="m2r.rl.features:FeaturesSACPolicy", zip_marker="buffer_size",
                  typical_steps_per_second=10.0),
    "ppo": Family("ppo", "PPO", "m2r.rl.ppo:M2RPPO",
                  ("learning_rate", "n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "clip_range",
                   "ent_coef", "vf_coef", "max_grad_norm", "target_kl"), off_policy=False,
                  m2curl={"beta": 1.0, "temperature": 0.05}, line_style="--",
                  features_policy_path="m2r.rl.features:FeaturesPPOPolicy", zip_marker="n_steps",
                  typical_steps_per_second=50.0),
}  # fmt: skip


@dataclass(frozen=True)
class Algorithm:
    """One ``--algo``: its base algorithm and what m2r adds to it.

    ``augment``: random shifts of every batch's images (RAD, and M2CURL's two views); ``contrastive``: the
    online M2CURL loss (runs in ``joint`` mode only).
    """

    name: str
    family: str
    display: str
    augment: bool = False
    contrastive: bool = False

    @property
    def base(self) -> Family:
        return FAMILIES[self.family]

    @property
    def cls(self) -> type:
        return self.base.cls

    @property
    def kind(self) -> int:
        """0 M2CURL, 1 augmentation only (RAD), 2 plain: the paper's order within a family."""
        return 0 if self.contrastive else 1 if self.augment else 2

    @property
    def modes(self) -> tuple[str, ...]:
        """The modes it runs in: joint for the contrastive ones, the others for the rest."""
        return ("joint",) if self.contrastive else tuple(m for m in MODES if m != "joint")

    @property
    def image_only(self) -> bool:
        """It needs image observations (it augments them or learns from them)."""
        return self.augment or self.contrastive

    def default_mode(self, encoder: Any = None) -> str:
        """``joint`` for M2CURL; otherwise ``finetune`` with a pretrained encoder, else ``scratch``."""
        return "joint" if self.contrastive else "finetune" if encoder else "scratch"

    def sort_key(self) -> tuple[int, int]:
        return list(FAMILIES).index(self.family), self.kind


ALGORITHMS: dict[str, Algorithm] = {
    a.name: a
    for a in (
        Algorithm("sac", "sac", "SAC"),
        Algorithm("ppo", "ppo", "PPO"),
        Algorithm("rad_sac", "sac", "RAD-SAC", augment=True),
        Algorithm("rad_ppo", "ppo", "RAD-PPO", augment=True),
        Algorithm("m2curl_sac", "sac", "M2CURL-SAC", augment=True, contrastive=True),
        Algorithm("m2curl_ppo", "ppo", "M2CURL-PPO", augment=True, contrastive=True),
    )
}
ALGOS = tuple(ALGORITHMS)  # the --algo choices


def algorithm(name: str) -> Algorithm:
    """The registry entry of ``name``; an unknown name raises a ``ValueError`` listing the known ones."""
    try:
        return ALGORITHMS[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown algo {name!r}; expected one of {ALGOS}") from None


def family(name: str) -> str:
    """``sac`` or ``ppo``: the base algorithm ``name`` extends."""
    return algorithm(name).family


def find(base: str, augment: bool = False, contrastive: bool = False) -> Algorithm | None:
    """The algorithm of family ``base`` with the given additions (``None`` when there is none)."""
    wanted = (base, augment, contrastive)
    return next((a for a in ALGORITHMS.values() if (a.family, a.augment, a.contrastive) == wanted), None)
