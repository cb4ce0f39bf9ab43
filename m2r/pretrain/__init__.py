"""Offline M2CURL pretraining with Lightning (``m2r pretrain``)."""

from m2r.pretrain.datamodule import RolloutDataModule
from m2r.pretrain.module import LastCheckpoint, M2CURLModule, MomentumUpdate

__all__ = ["LastCheckpoint", "M2CURLModule", "MomentumUpdate", "RolloutDataModule"]
