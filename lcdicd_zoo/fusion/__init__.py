"""OPR ranks -> pixel likelihood-of-change in box space (docs/architecture.md §6.5), pooled (§6.6)."""

from lcdicd_zoo.fusion.pooling import MeanPooling, MinPooling
from lcdicd_zoo.fusion.rank_fusion import (
    ArithmeticFusion,
    HarmonicFusion,
    arithmetic_fusion,
    box_space_sum,
    harmonic_fusion,
)

__all__ = [
    "ArithmeticFusion",
    "HarmonicFusion",
    "MeanPooling",
    "MinPooling",
    "arithmetic_fusion",
    "box_space_sum",
    "harmonic_fusion",
]
