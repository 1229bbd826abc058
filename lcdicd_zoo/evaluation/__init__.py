"""The evaluation: top-X,Y accuracy, LCD metrics, pixel metrics, per-query candidate sets.

Three rooms (docs/architecture.md §7): :mod:`.protocol` (what is asked of a method and how it is
run: candidates, the engine, the swapped pass, cells and the top-X cut), :mod:`.metrics` (what its
answers score: LCD, pixel, the field's metrics) and :mod:`.reports` (what is written);
:mod:`.inputs` holds the input checks all three share. Pure functions and small dataclasses on
torch tensors; they know nothing of how a method works. Exact definitions are in each module's
docstring: :mod:`.protocol.cells` (grid), :mod:`.protocol.boxes` (pixel membership, coverage, IoU),
:mod:`.protocol.topx` (K, tie-breaking, accuracy), :mod:`.metrics.lcd_metrics`,
:mod:`.metrics.pixel_metrics` (labels, normalisation), :mod:`.protocol.sampling` (sampling rule).
"""

from lcdicd_zoo.evaluation.inputs import (
    ProtocolInputError,
    as_boxes,
    as_loc_map,
    benchmark_annotation_ids,
    benchmark_boxes,
    benchmark_sizes,
)
from lcdicd_zoo.evaluation.metrics.lcd_metrics import LCDResult, gt_rank, lcd_metrics
from lcdicd_zoo.evaluation.metrics.pixel_metrics import (
    PixelHistogram,
    PixelMetrics,
    box_mask,
    evaluate_pixels,
    histogram_metrics,
    score_range,
)
from lcdicd_zoo.evaluation.protocol.boxes import (
    box_areas,
    box_coverage,
    box_iou,
    box_pixel_ranges,
    selected_pixels_in_boxes,
)
from lcdicd_zoo.evaluation.protocol.cells import cell_extents, cell_scores, cells_to_pixels, grid_shape
from lcdicd_zoo.evaluation.protocol.sampling import CandidateSampler, sample_candidate_sets, sample_candidates
from lcdicd_zoo.evaluation.protocol.topx import (
    FRACTIONS,
    MODES,
    THRESHOLDS,
    CellRanking,
    TopXAccumulator,
    TopXResult,
    evaluate_topx,
    num_selected,
    rank_cells,
    select_top_cells,
)

__all__ = [
    "FRACTIONS",
    "MODES",
    "THRESHOLDS",
    "CandidateSampler",
    "CellRanking",
    "LCDResult",
    "PixelHistogram",
    "PixelMetrics",
    "ProtocolInputError",
    "TopXAccumulator",
    "TopXResult",
    "as_boxes",
    "as_loc_map",
    "benchmark_annotation_ids",
    "benchmark_boxes",
    "benchmark_sizes",
    "box_areas",
    "box_coverage",
    "box_iou",
    "box_mask",
    "box_pixel_ranges",
    "cell_extents",
    "cell_scores",
    "cells_to_pixels",
    "evaluate_pixels",
    "evaluate_topx",
    "grid_shape",
    "gt_rank",
    "histogram_metrics",
    "lcd_metrics",
    "num_selected",
    "rank_cells",
    "sample_candidate_sets",
    "sample_candidates",
    "score_range",
    "select_top_cells",
    "selected_pixels_in_boxes",
]
