"""The map database, the one distance matrix per query, NBNN scoring and per-part rank lists."""

from lcdicd_zoo.retrieval.database import FeatureDatabase, LCDICDResult, lcd_icd_scores, lcd_icd_scores_for
from lcdicd_zoo.retrieval.nbnn import nbnn_scores, part_distances, top_hypotheses
from lcdicd_zoo.retrieval.ranks import entry_ranks, part_ranks

__all__ = [
    "FeatureDatabase",
    "LCDICDResult",
    "entry_ranks",
    "lcd_icd_scores",
    "lcd_icd_scores_for",
    "nbnn_scores",
    "part_distances",
    "part_ranks",
    "top_hypotheses",
]
