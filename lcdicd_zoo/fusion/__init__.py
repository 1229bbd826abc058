"""OPR ranks -> pixel likelihood-of-change in box space (DESIGN §3.5), pooled over hypotheses (§3.6)."""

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
