"""One pass over a method's validated LoC maps: pixel AUROC / AP and the field's metrics together.

The engine (:mod:`lcdicd_zoo.evaluation.protocol.engine`) hands over the maps once every query is
predicted, with the run's score range ``[lo, hi]``; each map is read once, against its query's
ground truth (:func:`.regions.query_truth`), and feeds both accumulators.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

from torch import Tensor

from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.evaluation.metrics.field_metrics import FieldAccumulator, FieldMetrics, FieldSettings
from lcdicd_zoo.evaluation.metrics.pixel_metrics import PixelHistogram, PixelMetrics
from lcdicd_zoo.evaluation.metrics.regions import query_truth, uses_segmentation


def score_maps(
    bench: Benchmark,
    queries: Sequence[int],
    maps: Iterable[tuple[int, Tensor]],
    lo: float,
    hi: float,
    boxes: Mapping[int, Tensor],
    *,
    pixel_metrics: bool,
    field: FieldSettings,
) -> tuple[PixelMetrics | None, FieldMetrics | None]:
    """Pixel AUROC / AP (``pixel_metrics``) and the field's metrics (``field.enabled``) of the maps
    ``(query id, float32 LoC)`` of ``queries``, whose scores span ``[lo, hi]``; None for each not
    asked for. ``boxes``: each query's boxes (:func:`..inputs.benchmark_boxes`)."""
    hist = PixelHistogram(lo, hi) if pixel_metrics else None
    regions = uses_segmentation(bench, queries)
    fields = None
    if field.enabled:
        fields = FieldAccumulator(field, lo, hi, regions=regions)
    for qid, loc in maps:
        truth = query_truth(bench, qid)
        if hist is not None:
            hist.add(qid, loc, boxes[qid], mask=truth.union)
        if fields is not None:
            fields.add(loc, truth)
    pixels = hist.result() if hist is not None else None
    field_metrics = fields.result() if fields is not None else None
    return pixels, field_metrics
