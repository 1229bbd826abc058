"""OPR ranks -> pixel likelihood-of-change in box space (docs/architecture.md §6.5), pooled (§6.6)."""

from lcdicd_zoo.fusion.pooling import (
    MeanPooling,
    MinPooling,
    ScoreWeightedPooling,
    Top1Pooling,
    fuse_and_pool,
)
from lcdicd_zoo.fusion.rank_fusion import (
    ArithmeticFusion,
    BordaFusion,
    BoxFusion,
    CombMNZFusion,
    CombSUMFusion,
    GeometricFusion,
    HarmonicFusion,
    ISRFusion,
    MaxFusion,
    MedianFusion,
    MinFusion,
    RRFFusion,
    arithmetic_fusion,
    box_space_sum,
    harmonic_fusion,
)

__all__ = [
    "ArithmeticFusion",
    "BordaFusion",
    "BoxFusion",
    "CombMNZFusion",
    "CombSUMFusion",
    "GeometricFusion",
    "HarmonicFusion",
    "ISRFusion",
    "MaxFusion",
    "MeanPooling",
    "MedianFusion",
    "MinFusion",
    "MinPooling",
    "RRFFusion",
    "ScoreWeightedPooling",
    "Top1Pooling",
    "arithmetic_fusion",
    "box_space_sum",
    "fuse_and_pool",
    "harmonic_fusion",
]
