"""The LightningModule of ``m2r pretrain``: the M2CURL loss on two augmented views of each batch.

Batches are dicts of uint8 channel-last images (``visual``, ``tactile``; other keys are ignored) as
:class:`m2r.data.FrameDataset` yields them. Hyperparameters are primitives only (the checkpoint
loads with ``torch.load(weights_only=True)``); ``encoder_config`` is what :func:`m2r.load_encoder`
rebuilds the encoder from.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import lightning as L
import torch
from lightning.pytorch.callbacks import Checkpoint

from m2r.augment import RandomCrop, modality_shifts
from m2r.checkpoint import readout_from_state_head
from m2r.nn import M2CURL, MultimodalEncoder
from m2r.pretrain.state_head import StateHead
from m2r.settings import M2CURLSettings, upgrade_keys

LR_SCHEDULES = ("constant", "cosine")


def mixed_seed(*parts: int) -> int:
    """A 63-bit seed from integers (SplitMix64-style mixing), so nearby inputs give unrelated seeds."""
    h = 0x9E3779B97F4A7C15
    for part in parts:
        h = (h ^ (int(part) & 0xFFFFFFFFFFFFFFFF)) * 0xBF58476D1CE4E5B9 & 0xFFFFFFFFFFFFFFFF
        h ^= h >> 31
    return h & 0x7FFFFFFFFFFFFFFF


class MomentumUpdate(L.Callback):
    """EMA of the momentum encoders and heads after each optimizer step.

    A callback rather than the module's own hook: Lightning runs callbacks before the module's
    ``on_train_batch_end`` and checkpoint callbacks after all others, so a checkpoint taken at
    step N holds the momentum weights after update N and a resumed run continues exactly. The update is
    skipped on batches that did not step the optimizer (gradient accumulation).
    """

    def __init__(self) -> None:
        self._last_step = -1

    def on_train_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        self._last_step = trainer.global_step  # after a resume: the restored step

    def on_train_batch_end(self, trainer: L.Trainer, pl_module: L.LightningModule, *args: Any) -> None:
        if trainer.global_step > self._last_step:
            pl_module.model.momentum_update()
            self._last_step = trainer.global_step


class LastCheckpoint(Checkpoint):
    """``<dirpath>/last.ckpt`` every ``every_n_train_steps`` optimizer steps, at ``max_steps`` and on SIGTERM.

    Written from ``on_train_batch_end`` (Lightning runs checkpoint callbacks last, so after
    :class:`MomentumUpdate`), through a temporary file and a rename. Every save therefore holds a
    mid-epoch loop state from which ``fit(ckpt_path=...)`` continues exactly; Lightning's
    ``ModelCheckpoint(save_last=True)`` also saves when training stops, with an end-of-epoch state
    that makes a resumed run start a new epoch.
    """

    def __init__(self, dirpath: str | os.PathLike, every_n_train_steps: int = 1000) -> None:
        self.path = Path(dirpath) / "last.ckpt"
        self.every = max(1, int(every_n_train_steps))
        self._saved_step = -1

    @property
    def saved_step(self) -> int:
        """The step of the last checkpoint this callback wrote (-1: none yet)."""
        return self._saved_step

    def on_train_batch_end(self, trainer: L.Trainer, pl_module: L.LightningModule, *args: Any) -> None:
        step = trainer.global_step
        # and on SIGTERM, after which Lightning ends the loop: the run continues from exactly this step
        due = step % self.every == 0 or step >= trainer.max_steps > 0 or trainer.received_sigterm
        if step > 0 and step != self._saved_step and due:
            tmp = self.path.with_name(f".{self.path.name}.tmp")
            trainer.save_checkpoint(tmp, weights_only=False)
            if trainer.is_global_zero:
                os.replace(tmp, self.path)
            trainer.strategy.barrier("m2r-last-checkpoint")
            self._saved_step = step


def _either(value: Any, stored: Any) -> Any:
    return stored if value is None else value


class M2CURLModule(L.LightningModule):
    """Offline M2CURL pretraining. ``self.model`` is the :class:`m2r.nn.M2CURL` being trained."""

    def __init__(
        self,
        encoder_config: dict[str, Any],
        m2curl: M2CURLSettings | None = None,
        shift_padding: int | None = None,
        tactile_shift_padding: int | None = None,
        lr: float = 1e-3,
        weight_decay: float = 0.0,
        lr_schedule: str = "constant",
        warmup_steps: int = 0,
        seed: int = 0,
        channels_last: bool = True,
        state_weight: float = 0.0,
        state_mean: list[float] | None = None,
        state_std: list[float] | None = None,
        state_readout: bool = False,
        state_names: list[str] | None = None,
        **stored: Any,
    ) -> None:
        """``m2curl``: the loss's settings (its β is unused: pretraining has L_MM alone). ``stored``: the
        same settings as a checkpoint holds them (flat: ``lambda_vv``, ..., ``temperature``, ``momentum``,
        ``proj_dim``, ``hidden_dim``), older checkpoints' names (``crop_padding``) included.
        ``state_weight`` > 0 adds the auxiliary state loss (:mod:`m2r.pretrain.state_head`), the state
        standardised with ``state_mean`` and ``state_std`` (the training frames'); with ``state_readout``, the
        encoder it gives (:meth:`trained_encoder`) keeps the head's rows of the moving fields (``state_names``)."""
        super().__init__()
        if lr_schedule not in LR_SCHEDULES:
            raise ValueError(f"lr_schedule must be one of {LR_SCHEDULES}, got {lr_schedule!r}")
        stored = upgrade_keys(stored)
        shift_padding = _either(shift_padding, stored.pop("shift_padding", None))
        tactile_shift_padding = _either(tactile_shift_padding, stored.pop("tactile_shift_padding", None))
        if m2curl is not None and stored:
            raise TypeError(f"M2CURLModule: give the M2CURL settings as m2curl= or as flat keys, not both: {stored}")
        settings = m2curl if m2curl is not None else M2CURLSettings.from_flat(stored, strict=True)
        # primitives only (the checkpoint loads with weights_only=True); "encoder_config" is
        # m2r.checkpoint.LIGHTNING_CONFIG_KEY; the M2CURL settings flat, as they always were
        self.save_hyperparameters({
            "encoder_config": encoder_config, **settings.flat(beta=False), "shift_padding": shift_padding,
            "tactile_shift_padding": tactile_shift_padding, "lr": lr, "weight_decay": weight_decay,
            "lr_schedule": lr_schedule, "warmup_steps": warmup_steps, "seed": seed, "channels_last": channels_last,
            "state_weight": state_weight, "state_mean": state_mean, "state_std": state_std,
            "state_readout": state_readout, "state_names": state_names,
        })  # fmt: skip
        encoder = MultimodalEncoder.from_config(encoder_config)
        self.model = M2CURL(encoder, settings)
        if channels_last:
            self.model.to(memory_format=torch.channels_last)
        sizes = {m: enc.image_size for m, enc in encoder.encoders.items()}
        padding = modality_shifts(sizes, visual=shift_padding, tactile=tactile_shift_padding)
        self.augment = RandomCrop(encoder.modalities, padding=padding)
        self.state_head: StateHead | None = None
        if state_weight > 0:
            if state_mean is None or state_std is None:
                raise ValueError("M2CURLModule: state_weight > 0 needs the training frames' state_mean and state_std")
            width = sum(enc.features_dim for enc in encoder.encoders.values())
            self.state_head = StateHead(width, state_mean, state_std)
        elif state_readout:
            raise ValueError("M2CURLModule: state_readout needs state_weight > 0 (the readout is the state head)")

    def trained_encoder(self) -> MultimodalEncoder:
        """The online encoder, followed by the state head's readout when the module was made with
        ``state_readout`` (:func:`m2r.checkpoint.readout_from_state_head`)."""
        if not self.hparams.get("state_readout"):
            return self.model.encoder
        return readout_from_state_head(self.model.encoder, self.state_dict(), self.hparams.state_names)

    # -- augmentation randomness: a function of (seed, rank, step, batch), so resume and DDP are exact
    def _generator(self, *parts: int) -> torch.Generator:
        return torch.Generator().manual_seed(mixed_seed(self.hparams.seed, self.global_rank, *parts))

    def _views(self, batch: dict[str, torch.Tensor], g: torch.Generator) -> tuple[dict, dict]:
        return self.augment(batch, g), self.augment(batch, g)  # two independent draws

    def _state_loss(self, views: dict[str, torch.Tensor], state: torch.Tensor) -> tuple[dict, torch.Tensor]:
        """The online features of ``views`` (``{modality: f}``) and the state head's loss on them."""
        encoder = self.model.encoder
        z = {m: encoder.encode(m, views[m]) for m in encoder.modalities}
        return z, self.state_head.loss(torch.cat([z[m] for m in encoder.modalities], dim=1), state)

    def training_step(self, batch: dict[str, torch.Tensor], batch_idx: int) -> torch.Tensor:
        v1, v2 = self._views(batch, self._generator(0, self.global_step, batch_idx))
        bs = next(iter(v1.values())).shape[0]
        if self.state_head is None:
            out = self.model.loss(v1, v2)
            total = out["total"]
        else:  # view 1 encoded once, for L_MM's queries and the state head
            z, state_loss = self._state_loss(v1, batch["state"])
            out = self.model.loss(None, v2, online_features=z)
            total = out["total"] + self.hparams.state_weight * state_loss
            self.log("train/loss_state", state_loss, batch_size=bs)
        self.log("train/loss", total, prog_bar=True, batch_size=bs)
        self.log_dict({f"train/loss_{t}": out[t] for t in self.model.active_terms}, batch_size=bs)
        return total

    def validation_step(self, batch: dict[str, torch.Tensor], batch_idx: int) -> None:
        # Fixed draws per validation batch: the validation loss is comparable across evaluations.
        v1, v2 = self._views(batch, self._generator(1, batch_idx))
        out = self.model.loss(v1, v2)
        bs = next(iter(v1.values())).shape[0]
        # val/loss is L_MM alone, comparable with runs without the state head
        logs = {"val/loss": out["total"], **{f"val/loss_{t}": out[t] for t in self.model.active_terms}}
        center = self.augment.center(batch)
        z = None  # the center views' online features, encoded once for the state head and retrieval
        if self.state_head is not None:
            z, logs["val/loss_state"] = self._state_loss(center, batch["state"])
        acc = self.model.retrieval(center, center, online_features=z)
        logs.update({f"val/retrieval_{k}": v for k, v in acc.items()})
        if acc:
            logs["val/retrieval"] = sum(acc.values()) / len(acc)
        self.log_dict(logs, batch_size=bs, sync_dist=True)
        self.log("val/retrieval_chance", 1.0 / bs, batch_size=bs, sync_dist=True)

    def configure_callbacks(self) -> list[L.Callback]:
        if any(isinstance(c, MomentumUpdate) for c in self.trainer.callbacks):
            return []  # already there (a later fit / validate with the same trainer)
        return [MomentumUpdate()]

    def configure_optimizers(self) -> dict[str, Any]:
        hp = self.hparams
        params = [*self.model.online_parameters(), *(self.state_head.parameters() if self.state_head else ())]
        opt = torch.optim.AdamW(params, lr=hp.lr, weight_decay=hp.weight_decay)
        if hp.lr_schedule == "constant" and hp.warmup_steps == 0:
            return {"optimizer": opt}
        total = max(1, int(self.trainer.estimated_stepping_batches))
        warmup = int(hp.warmup_steps)
        cosine = hp.lr_schedule == "cosine"

        def factor(step: int) -> float:
            if step < warmup:
                return (step + 1) / warmup
            if not cosine:
                return 1.0
            progress = min(1.0, (step - warmup) / max(1, total - warmup))
            return 0.5 * (1.0 + math.cos(math.pi * progress))

        sched = torch.optim.lr_scheduler.LambdaLR(opt, factor)
        return {"optimizer": opt, "lr_scheduler": {"scheduler": sched, "interval": "step"}}
