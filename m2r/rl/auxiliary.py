"""What RAD and M2CURL add to an SB3 update: batched image augmentation and the online L_MM term."""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import torch

from m2r.augment import modality_shifts, padding_per_key, random_crop
from m2r.nn.m2curl import M2CURL
from m2r.rl.extractor import M2RExtractor, image_keys
from m2r.settings import M2CURLSettings


class ImageShift:
    """Random shifts (edge-padded crops at full size) of the image keys of an SB3 observation batch.

    Each sample and each key gets its own draw, from a seeded generator; stacked frames of one sample
    move together (they are channels). Works on uint8 (replay buffer) and float (rollout buffer) CHW.
    ``padding``: one shift for every key, or one per key (see :func:`m2r.augment.padding_per_key`).
    """

    def __init__(self, keys: tuple[str, ...], padding: int | Mapping[str, int] = 4, seed: int = 0) -> None:
        self.keys = tuple(keys)
        self.padding = padding_per_key(padding, self.keys)
        self.generator = torch.Generator().manual_seed(int(seed))

    def __call__(self, obs: Mapping[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        return {
            k: random_crop(v, None, self.padding[k], self.generator) if k in self.keys else v for k, v in obs.items()
        }


def build_m2curl(encoder: torch.nn.Module, settings: M2CURLSettings, device: torch.device) -> M2CURL:
    """An :class:`M2CURL` whose online encoder *is* ``encoder`` (the policy's), with its own heads."""
    return M2CURL(encoder, settings).to(device)


def as_unit_float(obs: Mapping[str, torch.Tensor], keys: tuple[str, ...]) -> dict[str, torch.Tensor]:
    """Image keys as float CHW in [0, 1] (buffers hold raw 0-255 values)."""
    return {k: obs[k].float() / 255.0 for k in keys}


def contrastive_loss(
    m2curl: M2CURL,
    view1: Mapping[str, torch.Tensor] | None,
    view2: Mapping[str, torch.Tensor],
    keys: tuple[str, ...],
    online_features: Mapping[str, torch.Tensor] | None = None,
) -> dict[str, torch.Tensor]:
    """L_MM and its terms for two augmented views of one batch (view 1 online, view 2 momentum).

    ``online_features``: the online encoder's output on view 1 when the RL loss has computed it
    already (it is then shared, gradients and all, instead of encoding view 1 twice).
    """
    first = None if view1 is None else as_unit_float(view1, keys)
    return m2curl.loss(first, as_unit_float(view2, keys), online_features)


class AuxiliaryLosses:
    """What :class:`~m2r.rl.sac.M2RSAC` and :class:`~m2r.rl.ppo.M2RPPO` share: options, setup, saving.

    A mixin in front of an SB3 algorithm: ``augment`` turns on random shifts of every batch,
    ``contrastive`` (:class:`~m2r.settings.M2CURLSettings`, or their flat keys) adds L_MM over the
    policy's online encoder with heads and momentum copies of its own, saved in the model zip next to
    the policy (``m2curl.pth``: online and momentum encoders and heads). The augmentation's generator
    is not in the zip: a rebuilt model's restarts from the seed, and ``m2r finetune --resume`` puts back the
    state a checkpoint's ``resume_state.npz`` holds (:mod:`m2r.rl.resume_state`). ``save``
    adds m2r's ``m2r.json`` to the zip (:mod:`m2r.rl.sb3_zip`), with which m2r loads the zip without
    unpickling it.
    """

    def _init_auxiliary(
        self,
        augment: bool,
        aug_padding: int | None,
        tactile_aug_padding: int | None,
        contrastive: M2CURLSettings | Mapping[str, float] | None,
    ) -> None:
        self.augment = bool(augment or contrastive is not None)
        self.aug_padding = None if aug_padding is None else int(aug_padding)
        self.tactile_aug_padding = None if tactile_aug_padding is None else int(tactile_aug_padding)
        # flat: a plain value that SB3 saves in the zip (and m2r compares on load); the object is made from it
        self.contrastive = None if contrastive is None else M2CURLSettings.coerce(contrastive).flat()

    def _setup_auxiliary(self, extractor: M2RExtractor, optimizer: torch.optim.Optimizer) -> None:
        """Build the augmentation and M2CURL (call after SB3's ``_setup_model``)."""
        self.image_keys = tuple(image_keys(self.observation_space))
        seed = 0 if self.seed is None else self.seed
        self.augmentation = None
        if self.augment:
            sizes = {k: self.observation_space[k].shape[-1] for k in self.image_keys}
            shifts = modality_shifts(sizes, visual=self.aug_padding, tactile=self.tactile_aug_padding)
            self.augmentation = ImageShift(self.image_keys, shifts, seed)
        self.m2curl = None
        self.m2curl_settings = None if self.contrastive is None else M2CURLSettings.from_flat(self.contrastive, True)
        if self.contrastive is not None:
            if extractor.encoder is None:
                raise ValueError("M2CURL needs image observations (visual and/or tactile), got a state-only space")
            self.m2curl = build_m2curl(extractor.encoder, self.m2curl_settings, self.device)
            optimizer.add_param_group({"params": [p for p in self.m2curl.heads.parameters() if p.requires_grad]})

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "m2curl", "m2curl_settings", "augmentation", "image_keys", "m2r_run"]

    def save(self, path: Any, exclude: Iterable[str] | None = None, include: Iterable[str] | None = None) -> None:
        """SB3's ``save``, plus ``m2r.json`` (the policy's encoder config, the logs' episode statistics)."""
        super().save(path, exclude=exclude, include=include)
        if isinstance(path, (str, os.PathLike)):
            from m2r.rl.sb3_zip import add_m2r_entry

            path = Path(path)
            add_m2r_entry(path if path.suffix else path.with_suffix(".zip"), self)  # SB3 adds .zip to a bare name

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        state_dicts, variables = super()._get_torch_save_params()
        return ([*state_dicts, "m2curl"] if self.m2curl is not None else state_dicts), variables
