"""The map database, the one distance matrix per query, NBNN scoring and per-part rank lists."""

from lcdicd_zoo.retrieval.database import (
    FeatureDatabase,
    LCDICDResult,
    LCDSearch,
    icd_ranks,
    lcd_icd_scores,
    lcd_icd_scores_for,
    lcd_search,
)
from lcdicd_zoo.retrieval.nbnn import nbnn_scores, part_distances, top_hypotheses
from lcdicd_zoo.retrieval.ranks import entry_ranks, part_ranks

__all__ = [
    "FeatureDatabase",
    "LCDICDResult",
    "LCDSearch",
    "entry_ranks",
    "icd_ranks",
    "lcd_icd_scores",
    "lcd_icd_scores_for",
    "lcd_search",
    "nbnn_scores",
    "part_distances",
    "part_ranks",
    "top_hypotheses",
]
