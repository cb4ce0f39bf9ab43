"""Models: per-modality image encoders, projection heads and the M2CURL momentum model."""

from m2r.nn.encoders import ARCHITECTURES, ImageEncoder, MultimodalEncoder, to_float_chw
from m2r.nn.heads import ProjectionHead
from m2r.nn.m2curl import M2CURL

__all__ = ["ARCHITECTURES", "M2CURL", "ImageEncoder", "MultimodalEncoder", "ProjectionHead", "to_float_chw"]
