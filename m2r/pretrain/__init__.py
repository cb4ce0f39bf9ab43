"""Offline M2CURL pretraining with Lightning (``m2r pretrain``)."""

from m2r.pretrain.datamodule import RolloutDataModule
from m2r.pretrain.module import M2CURLModule

__all__ = ["M2CURLModule", "RolloutDataModule"]
